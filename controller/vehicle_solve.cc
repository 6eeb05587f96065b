// The decentralized schemes' solves (multiplexed, simultaneous; controller.md §1, §5): one
// vehicle's MPC with its retries (no warm start, inter-sample faces instead of (27), no terminal
// set), its plan or its fallback; and the solves of one tick, serially or on the worker pool
// (worker_pool.h), merged in a fixed order so the result does not depend on the thread count.
#include <algorithm>
#include <exception>
#include <limits>
#include <string>
#include <utility>

#include "controller/formation_controller_impl.h"
#include "controller/worker_pool.h"

namespace skein::controller {

namespace {

void append(TickOutput& to, TickOutput&& from) {
  for (auto& c : from.new_commands) to.new_commands.push_back(std::move(c));
  for (const auto& r : from.solves) to.solves.push_back(r);
  for (auto& e : from.events) to.events.push_back(std::move(e));
}

}  // namespace

bool FormationControllerImpl::prefill_ingredients(int i, int64_t tick) {
  // the same key as make_input's (problem_assembly.cc)
  try {
    const FormationTree& tree = tasks.tree_of(i);
    const int Li =
        cfg.scheme == Scheme::multiplexed ? static_cast<int>(schedule.gaps(i).size()) : 1;
    const std::vector<int64_t> period = schedule.step_ticks(i, tick, std::max(Li, 1), cfg.scheme);
    ingredients(i, tree.leader == i, period, tree.target_m);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

void FormationControllerImpl::solve_group(const std::vector<int>& who,
                                          const std::vector<bool>& usable, int64_t tick,
                                          const std::vector<VehicleMeasurement>& meas,
                                          const std::vector<Eigen::VectorXd>& positions,
                                          TickOutput& out) {
  // everyone solving at this tick uses the plans broadcast before it (a group entry, Scheme 1)
  const std::vector<Plan> snapshot = plans;
  const std::vector<std::vector<double>> snap_margin = plan_margin;
  // over a radio: each solver's own view (its mailbox), made here serially before any solve
  std::vector<std::vector<Plan>> views(mailbox.has_channel() ? who.size() : 0);
  std::vector<std::vector<std::vector<double>>> view_margins(views.size());
  // the commit protocol: also the neighbours' pending plans (robust_design.md §8.2 step 3)
  std::vector<PendingViews> pend(commit ? who.size() : 0);
  for (size_t k = 0; k < views.size(); ++k) {
    if (commit)
      commit_view(who[k], tick, &views[k], &view_margins[k], &pend[k]);
    else
      mailbox.receiver_view(who[k], snapshot, snap_margin, lost, cfg.stale_plan_margin, &views[k],
                            &view_margins[k]);
  }
  auto one = [&](int i, TickOutput& o) {
    if (!usable[static_cast<size_t>(i)]) {
      fallback(i, tick, "measurement missing, wrong size or not finite", o);
      return;
    }
    if (mailbox.has_channel()) {
      const size_t k = static_cast<size_t>(std::find(who.begin(), who.end(), i) - who.begin());
      solve_vehicle(i, tick, views[k], view_margins[k], meas, positions, o,
                    commit ? &pend[k] : nullptr);
      return;
    }
    solve_vehicle(i, tick, snapshot, snap_margin, meas, positions, o);
  };
  const int workers = std::max(cfg.threads, 1);
  bool parallel = workers > 1 && who.size() > 1;
  // the terminal-ingredient cache is a std::map filled lazily: every entry this tick needs is
  // made here, serially, so the parallel solves only read it. If one cannot be made, the tick
  // runs serially (its solve throws again and reports the error, and nothing is inserted).
  if (parallel)
    for (int i : who)
      if (usable[static_cast<size_t>(i)] && !prefill_ingredients(i, tick)) parallel = false;
  if (!parallel) {
    for (int i : who) one(i, out);
    return;
  }
  // each vehicle writes its own output and its own elements of the per-vehicle state (plans,
  // commands, choices, known pop-ups, neighbour sets); merged in the order of `who`
  std::vector<TickOutput> part(who.size());
  run_parallel(static_cast<int>(who.size()), workers, solver,
               [&](int k) { one(who[static_cast<size_t>(k)], part[static_cast<size_t>(k)]); });
  for (auto& p : part) append(out, std::move(p));
}

void FormationControllerImpl::solve_vehicle(int i, int64_t tick, const std::vector<Plan>& snapshot,
                                            const std::vector<std::vector<double>>& snap_margin,
                                            const std::vector<VehicleMeasurement>& meas,
                                            const std::vector<Eigen::VectorXd>& positions,
                                            TickOutput& out, const PendingViews* pending_views) {
  SolveRecord rec;
  rec.vehicle = i;
  rec.tick = tick;
  try {
    const Ingredients* ing = nullptr;
    std::vector<int64_t> grid;
    const double t0 = now_s();
    VehicleMpcInput in = make_input(i, tick, snapshot, snap_margin, meas, positions, out, &ing,
                                    &grid, pending_views);
    const double t_build = now_s() - t0;
    // the shifted previous plan (robust_design.md §1.2, A9), when this update is the step after
    // the one that planned it: returned if the search ends without a point
    const Plan& prev = plans[static_cast<size_t>(i)];
    Eigen::VectorXd candidate;
    if (commit) {
      // the commit protocol (§8.2 step 2): the first input is the committed plan's, and the
      // candidate is that plan from now on, then its hover point (§8.5)
      // (not when the plan can be checked at once: it acts at once, §8.2)
      if (!commit_now[static_cast<size_t>(i)]) {
        const Eigen::VectorXd u0 = command_at(prev, tick);
        in.u_lb.head(d) = u0;
        in.u_ub.head(d) = u0;
      }
      if (in.hold_set != nullptr) {
        candidate.resize(static_cast<Eigen::Index>(d) * cfg.horizon);
        for (int t = 0; t < cfg.horizon; ++t)
          candidate.segment(static_cast<Eigen::Index>(t) * d, d) =
              command_at(prev, tick + grid[static_cast<size_t>(t)]);
      }
    } else if (in.hold_set != nullptr && !prev.from_fallback && !prev.u.empty() &&
               prev.horizon() == cfg.horizon && prev.t_ticks.size() > 1 &&
               prev.start_tick + prev.t_ticks[1] == tick) {
      candidate = shifted_candidate(prev.u);
    }
    const Eigen::VectorXd* cand = candidate.size() ? &candidate : nullptr;
    MpcSolution s =
        solve_vehicle_mpc(in, *solver, cfg.solver, choices[static_cast<size_t>(i)], 1, cand);
    // what broke the argument, if the candidate was refused (the retries below have none)
    const std::string candidate_violation = s.candidate_violation;
    if (s.status == solver::MiqpStatus::error) {
      // a node QP failure of the backend: once more from scratch, without the warm start
      MpcSolution s2 = solve_vehicle_mpc(in, *solver, cfg.solver, {}, 1);
      s2.nodes += s.nodes;
      s2.solve_time_s += s.solve_time_s;
      s = std::move(s2);
    }
    if (s.status == solver::MiqpStatus::infeasible && in.spatial_horizon_m >= 0.0) {
      // (27) cannot be met (H* shrank below the shortest step the vehicle can brake to): keep
      // the small obstacle out of the step by the inter-sample face constraints instead
      VehicleMpcInput relaxed = in;
      relaxed.spatial_horizon_m = -1.0;
      relaxed.inter_sample = true;
      MpcSolution s2 = solve_vehicle_mpc(relaxed, *solver, cfg.solver, {}, 1);
      s2.nodes += s.nodes;
      s2.solve_time_s += s.solve_time_s;
      if (solver::has_solution(s2.status))
        out.events.push_back(event(tick, ControllerEventKind::popup_relaxed, i,
                                   "spatial horizon H* = " + num_text(in.spatial_horizon_m) +
                                       " m infeasible; solved with inter-sample face constraints"));
      s = std::move(s2);
    }
    if (!solver::has_solution(s.status) && in.terminal_set != nullptr) {
      // the terminal set is not reachable from here: drop it, keep the terminal cost
      in.terminal_set = nullptr;
      MpcSolution s2 =
          solve_vehicle_mpc(in, *solver, cfg.solver, choices[static_cast<size_t>(i)], 1);
      s2.nodes += s.nodes;
      s2.solve_time_s += s.solve_time_s;
      s = std::move(s2);
    }
    copy_solve_figures(s, t_build, &rec);
    if (s.from_candidate)
      out.events.push_back(event(tick, ControllerEventKind::candidate_used, i, s.message));
    bool ok = solver::has_solution(s.status) && !s.u.empty() && s.u.front().allFinite();
    for (const auto& x : s.x) ok = ok && x.allFinite();
    if (!ok) {
      std::string reason =
          std::string(to_string(s.status)) + (s.message.empty() ? "" : ": " + s.message);
      if (s.status == solver::MiqpStatus::infeasible) reason += "; " + diagnose_infeasible(in);
      if (!candidate_violation.empty())
        reason += "; " + candidate_violation;
      else if (in.hold_set != nullptr && cand == nullptr)
        reason += "; no shifted candidate (the previous plan is not from the update before)";
      out.events.push_back(event(tick, ControllerEventKind::infeasible, i, reason));
      out.solves.push_back(rec);
      fallback(i, tick, reason, out);
      return;
    }
    if (commit) {
      // pending until the check at the next update; the vehicle flies its committed plan
      pending[static_cast<size_t>(i)] = make_plan(i, tick, s, grid, *ing, in.x_e);
      pending_margin[static_cast<size_t>(i)] = ing->inf_margin;
      reach_of[static_cast<size_t>(i)] = widest(reach_of[static_cast<size_t>(i)], ing->reach);
      pending_stamp[static_cast<size_t>(i)] = tick;
      choices[static_cast<size_t>(i)] = s.choices;
      commands[static_cast<size_t>(i)] = s.u.front();
      out.new_commands.emplace_back(i, s.u.front());
      out.solves.push_back(rec);
      return;
    }
    plans[static_cast<size_t>(i)] = make_plan(i, tick, s, grid, *ing, in.x_e);
    plan_margin[static_cast<size_t>(i)] = cfg.robust ? ing->inf_margin : std::vector<double>();
    choices[static_cast<size_t>(i)] = s.choices;
    commands[static_cast<size_t>(i)] = s.u.front();
    out.new_commands.emplace_back(i, s.u.front());
    out.solves.push_back(rec);
  } catch (const std::exception& e) {
    rec.status = solver::MiqpStatus::error;
    rec.cost = std::numeric_limits<double>::infinity();
    out.solves.push_back(rec);
    out.events.push_back(
        event(tick, ControllerEventKind::infeasible, i, std::string("error: ") + e.what()));
    fallback(i, tick, std::string("error: ") + e.what(), out);
  }
}

}  // namespace skein::controller
