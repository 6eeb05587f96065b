// When a solve fails (controller.md §8): the fallback every vehicle flies, and the diagnosis that
// names which constraint group made a solve infeasible.
#include <exception>
#include <utility>

#include "controller/formation_controller_impl.h"

namespace skein::controller {

void FormationControllerImpl::fallback(int i, int64_t tick, const std::string& reason,
                                       TickOutput& out) {
  // keep flying the previous plan's remaining inputs, then hold its terminal point (§8)
  Plan& p = plans[static_cast<size_t>(i)];
  Eigen::VectorXd u = command_at(p, tick);
  if (u.size() != d || !u.allFinite()) u = commands[static_cast<size_t>(i)];
  if (commit) {
    // the commit protocol: the committed plan is what every neighbour accounts for, and it is
    // what the vehicle flies anyway; nothing new is pending (robust_design.md §8.5)
    pending[static_cast<size_t>(i)] = Plan{};
    commands[static_cast<size_t>(i)] = u;
    out.new_commands.emplace_back(i, u);
    out.events.push_back(event(tick, ControllerEventKind::fallback, i, reason));
    return;
  }
  if (!p.from_fallback && p.terminal_point_m.size() == d) {
    // what neighbours should expect from now on: hold the terminal point beyond the horizon
    p.from_fallback = true;
    const auto& v = vehicles[static_cast<size_t>(i)];
    const int64_t step = p.terminal_step_ticks > 0 ? p.terminal_step_ticks : 1;
    LinearModel M = discretize(v.model, static_cast<double>(step) * cfg.tick_s);
    p.terminal_A_cl = M.A;
    p.terminal_c = M.B * p.terminal_point_m;
    p.terminal_step_ticks = step;
  }
  commands[static_cast<size_t>(i)] = u;
  out.new_commands.emplace_back(i, u);
  out.events.push_back(event(tick, ControllerEventKind::fallback, i, reason));
}

// Which constraint group makes an infeasible solve infeasible: the same instance re-solved with
// one group removed at a time (cold start). Only runs on an infeasible solve; its result is
// appended to the `infeasible` event's reason ("feasible without: ..."), nothing else changes.
std::string FormationControllerImpl::diagnose_infeasible(const VehicleMpcInput& in) {
  auto feasible = [&](const VehicleMpcInput& v) {
    try {
      return solver::has_solution(solve_vehicle_mpc(v, *solver, cfg.solver, {}, 1).status);
    } catch (const std::exception&) {
      return false;
    }
  };
  std::vector<std::pair<std::string, VehicleMpcInput>> variants;
  auto add = [&](const std::string& name, auto&& edit) {
    VehicleMpcInput v = in;
    edit(v);
    variants.emplace_back(name, std::move(v));
  };
  add("neighbours", [](VehicleMpcInput& v) { v.neighbours.clear(); });
  add("obstacles", [](VehicleMpcInput& v) {
    v.obstacles.clear();
    v.spatial_horizon_m = -1.0;
    // the cost-to-go's node choices name the obstacles' faces: they go with them (a cost, and
    // its disjunction only restricts)
    v.cost_to_go = CostToGoTerm{};
  });
  add("inter_sample", [](VehicleMpcInput& v) { v.inter_sample = false; });
  add("terminal", [](VehicleMpcInput& v) {
    v.terminal_set = nullptr;
    v.hold_set = nullptr;
  });
  const int d = in.model.dims;
  auto drop_rows = [d](VehicleMpcInput& v, bool velocity, bool accel) {
    // stage rows by kind: velocity rows involve only v, acceleration rows involve u
    for (int r = 0; r < v.stage.h.size(); ++r) {
      const bool has_u = v.stage.Gu.row(r).cwiseAbs().maxCoeff() > 0.0;
      const bool has_v = v.stage.Gx.row(r).segment(d, d).cwiseAbs().maxCoeff() > 0.0;
      if ((accel && has_u) || (velocity && !has_u && has_v)) v.stage.h(r) = 1e6;
    }
  };
  add("accel_rows", [&](VehicleMpcInput& v) { drop_rows(v, false, true); });
  add("velocity_rows", [&](VehicleMpcInput& v) { drop_rows(v, true, false); });
  add("tightening", [](VehicleMpcInput& v) {
    v.tightening = nullptr;
    for (auto& n : v.neighbours) {
      n.margin_m.clear();
      n.commit_margin_m.clear();
    }
  });
  std::string yes, no;
  for (const auto& [name, v] : variants) {
    std::string& list = feasible(v) ? yes : no;
    list += (list.empty() ? "" : ",") + name;
  }
  return "feasible without: [" + yes + "]; still infeasible without: [" + no + "]";
}

}  // namespace skein::controller
