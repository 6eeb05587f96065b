// The fleet's coordination layer: schedule, neighbour graph, formation tree, broadcast plans,
// task manager, fallback (controller.md §1, §5, §7-§9). One MIQP per updating vehicle per tick
// (multiplexed, simultaneous) or one over the fleet (centralized), built by controller/mpc.h.
#include "controller/formation_controller.h"

#include "controller/mpc.h"
#include "controller/neighbours.h"
#include "controller/terminal_ingredients.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace skein::controller {

namespace {

// The figures every solve record carries, from a per-vehicle or a centralized solution.
template <class Solution>
void copy_solve_figures(const Solution& s, double t_build_s, SolveRecord* rec) {
  rec->status = s.status;
  rec->nodes = s.nodes;
  rec->solve_time_s = s.solve_time_s;
  rec->build_time_s = t_build_s + s.build_time_s;
  rec->cost = s.cost;
  rec->disjunctions = s.disjunctions;
}

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument(what); }

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// Per vehicle, role and prediction period: models, constraints, terminal cost, tightening and
// (leaders) the terminal set about the target.
struct Ingredients {
  std::vector<int64_t> period_ticks;
  VehicleTerminalIngredients t;
  std::vector<double> inf_margin;  // t = 0..N, robust ∞ position margin (zeros when nominal)
  bool have_set = false;
  Polyhedron set;
  bool have_hold = false;
  Polyhedron hold;                 // hold-law invariant set about the origin (dx)
  double hold_radius_m = 0.0;      // ρ it was computed with
};

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

class FormationControllerImpl {
 public:
  ControllerConfig cfg;
  std::vector<VehicleSpec> vehicles;
  std::vector<ObstacleSpec> cfg_obstacles_;
  std::vector<ControllerObstacle> obstacles;
  LineOfSight los;
  UpdateSchedule schedule;
  TaskManager tasks;
  std::unique_ptr<solver::MiqpSolver> solver;
  int d = 2;
  int m = 0;
  BoxDisturbance W;
  Eigen::MatrixXd Qt, Ql, R;

  bool started = false;
  std::vector<Plan> plans;
  std::vector<std::vector<double>> plan_margin;   // per plan grid point, ∞ margin
  std::vector<Eigen::VectorXd> commands;
  std::vector<std::vector<DisjunctionChoice>> choices;
  std::vector<std::vector<bool>> known;            // vehicle × obstacle (pop-ups)
  std::vector<std::vector<int>> neighbour_sets;
  std::map<std::tuple<int, int, std::vector<int64_t>, std::vector<double>>, Ingredients> cache;

  void validate_and_setup();
  const Ingredients& ingredients(int i, bool leader, const std::vector<int64_t>& period,
                                 const Eigen::VectorXd& target);
  VehicleMpcInput make_input(int i, int64_t tick, const std::vector<Plan>& snapshot,
                             const std::vector<std::vector<double>>& snap_margin,
                             const std::vector<VehicleMeasurement>& meas,
                             const std::vector<Eigen::VectorXd>& positions, TickOutput& out,
                             const Ingredients** ing_out, std::vector<int64_t>* grid);
  void solve_vehicle(int i, int64_t tick, const std::vector<Plan>& snapshot,
                     const std::vector<std::vector<double>>& snap_margin,
                     const std::vector<VehicleMeasurement>& meas, const std::vector<Eigen::VectorXd>& positions,
                     TickOutput& out);
  void solve_centralized(int64_t tick, const std::vector<VehicleMeasurement>& meas,
                         const std::vector<Eigen::VectorXd>& positions, TickOutput& out);
  void fallback(int i, int64_t tick, const std::string& reason, TickOutput& out);
  std::string diagnose_infeasible(const VehicleMpcInput& in);
  Plan make_plan(int i, int64_t tick, const MpcSolution& s, const std::vector<int64_t>& grid,
                 const Ingredients& ing, const Eigen::VectorXd& x_e);
  std::vector<double> neighbour_margin(int j, const std::vector<Plan>& snapshot,
                                       const std::vector<std::vector<double>>& snap_margin,
                                       const std::vector<double>& times) const;
  ControllerEvent event(int64_t tick, const std::string& kind, int v, const std::string& detail) const {
    return {tick, static_cast<double>(tick) * cfg.tick_s, kind, v, detail};
  }
};

void FormationControllerImpl::validate_and_setup() {
  d = cfg.dims;
  m = static_cast<int>(vehicles.size());
  if (d != 2 && d != 3) bad("config.dims = " + std::to_string(d) + " (must be 2 or 3)");
  if (!(cfg.tick_s > 0.0) || !std::isfinite(cfg.tick_s)) bad("config.tick_s = " + num(cfg.tick_s) + " (must be > 0)");
  if (cfg.horizon < 1) bad("config.horizon = " + std::to_string(cfg.horizon) + " (must be ≥ 1)");
  if (m == 0) bad("vehicles is empty");
  for (int i = 0; i < m; ++i) {
    const auto& v = vehicles[static_cast<size_t>(i)];
    const std::string w = "vehicles[" + std::to_string(i) + "] ('" + v.name + "')";
    if (v.model.dims != d) bad(w + ".model.dims = " + std::to_string(v.model.dims) + " but config.dims = " + std::to_string(d));
    if (!(v.model.kp_per_s2 > 0.0)) bad(w + ".model.kp_per_s2 = " + num(v.model.kp_per_s2) + " (must be > 0)");
    if (!(v.model.kd_per_s >= 0.0)) bad(w + ".model.kd_per_s = " + num(v.model.kd_per_s) + " (must be ≥ 0)");
    if (!(v.radius_m >= 0.0) || !std::isfinite(v.radius_m)) bad(w + ".radius_m = " + num(v.radius_m) + " (must be ≥ 0)");
    if (!(v.detection_range_m > 0.0)) bad(w + ".detection_range_m = " + num(v.detection_range_m) + " (must be > 0)");
  }
  const auto& L = cfg.limits;
  if (!(L.v_max_mps > 0.0)) bad("config.limits.v_max_mps = " + num(L.v_max_mps) + " (must be > 0)");
  if (!(L.a_max_mps2 > 0.0)) bad("config.limits.a_max_mps2 = " + num(L.a_max_mps2) + " (must be > 0)");
  if (L.workspace_lo_m.size() != d || L.workspace_hi_m.size() != d)
    bad("config.limits.workspace_lo_m/hi_m must have " + std::to_string(d) + " entries (a workspace is required)");
  for (int a = 0; a < d; ++a)
    if (!(L.workspace_lo_m(a) < L.workspace_hi_m(a)))
      bad("config.limits.workspace: lo[" + std::to_string(a) + "] = " + num(L.workspace_lo_m(a)) + " ≥ hi = " +
          num(L.workspace_hi_m(a)));
  if (!(cfg.d_safe_m > 0.0)) bad("config.d_safe_m = " + num(cfg.d_safe_m) + " (must be > 0)");
  if (!(cfg.d_com_m > cfg.d_safe_m)) bad("config.d_com_m = " + num(cfg.d_com_m) + " (must exceed d_safe_m)");
  if (cfg.neighbour_count < 0) bad("config.neighbour_count = " + std::to_string(cfg.neighbour_count));
  if (cfg.popup_polygon_sides < 3) bad("config.popup_polygon_sides = " + std::to_string(cfg.popup_polygon_sides) + " (must be ≥ 3)");
  if (cfg.tightening_feedback != "lq" && cfg.tightening_feedback != "hold")
    bad("config.tightening_feedback = '" + cfg.tightening_feedback + "' (lq or hold)");
  if (!(cfg.terminal_hold_radius_m > 0.0)) bad("config.terminal_hold_radius_m = " + num(cfg.terminal_hold_radius_m) + " (must be > 0)");
  if (!(cfg.model_uncertainty_eps >= 0.0)) bad("config.model_uncertainty_eps = " + num(cfg.model_uncertainty_eps));
  try {
    validate(cfg.solver);
  } catch (const std::invalid_argument& e) {
    bad(std::string("config.solver: ") + e.what());
  }
  auto weight = [&](const Eigen::MatrixXd& M, double dflt, const char* name) {
    if (M.size() == 0) return Eigen::MatrixXd(dflt * Eigen::MatrixXd::Identity(d, d));
    if (M.rows() != d || M.cols() != d || !M.allFinite())
      bad(std::string("config.") + name + " must be " + std::to_string(d) + "×" + std::to_string(d));
    return M;
  };
  Qt = weight(cfg.Q_target, 1.0, "Q_target");
  Ql = weight(cfg.Q_formation, 1.0, "Q_formation");
  R = weight(cfg.R, 0.1, "R");
  // disturbance set (nominal: W = {0})
  if (cfg.robust) {
    W.D = cfg.D.size() ? cfg.D : Eigen::MatrixXd();
    if (W.D.size() == 0) {
      W.D = Eigen::MatrixXd::Zero(2 * d, d);
      W.D.topRows(d).setIdentity();
    }
    if (W.D.rows() != 2 * d) bad("config.D has " + std::to_string(W.D.rows()) + " rows (must be 2·dims)");
    W.w_bar = cfg.w_bar_m.size() ? cfg.w_bar_m : Eigen::VectorXd::Zero(W.D.cols());
    if (W.w_bar.size() != W.D.cols()) bad("config.w_bar_m has " + std::to_string(W.w_bar.size()) + " entries, D has " +
                                          std::to_string(W.D.cols()) + " columns");
    for (int l = 0; l < W.w_bar.size(); ++l)
      if (!(W.w_bar(l) >= 0.0) || !std::isfinite(W.w_bar(l)))
        bad("config.w_bar_m[" + std::to_string(l) + "] = " + num(W.w_bar(l)) + " (must be ≥ 0)");
  } else {
    W.D = Eigen::MatrixXd::Zero(2 * d, 0);
    W.w_bar = Eigen::VectorXd::Zero(0);
  }
  for (size_t o = 0; o < cfg_obstacles_.size(); ++o) obstacles.push_back(to_controller_obstacle(cfg_obstacles_[o], d, cfg.planar_altitude_m, o));
  schedule = UpdateSchedule(cfg.update_sequence, m);
  // targets inside the workspace (initial groups and every timeline target)
  auto check_target = [&](const Eigen::VectorXd& t, const std::string& where) {
    if (t.size() != d) return;  // the task manager names the size error
    for (int a = 0; a < d; ++a)
      if (!(t(a) >= L.workspace_lo_m(a) && t(a) <= L.workspace_hi_m(a)))
        bad(where + " = " + num(t(a)) + " on axis " + std::to_string(a) + " is outside the workspace [" +
            num(L.workspace_lo_m(a)) + ", " + num(L.workspace_hi_m(a)) + "]");
  };
  for (size_t g = 0; g < cfg.groups.size(); ++g)
    check_target(cfg.groups[g].target_m, "groups[" + std::to_string(g) + "] ('" + cfg.groups[g].name + "').target_m");
  for (size_t e = 0; e < cfg.timeline.size(); ++e) {
    const auto& ev = cfg.timeline[e];
    if (ev.kind == TaskKind::set_target) check_target(ev.target_m, "timeline[" + std::to_string(e) + "].target_m");
    for (size_t g = 0; g < ev.new_groups.size(); ++g)
      check_target(ev.new_groups[g].target_m,
                   "timeline[" + std::to_string(e) + "].new_groups[" + std::to_string(g) + "].target_m");
  }
  tasks = TaskManager(cfg.groups, cfg.timeline, d, m);
  solver = solver::make_branch_and_bound_solver();
  plans.resize(static_cast<size_t>(m));
  plan_margin.assign(static_cast<size_t>(m), {});
  commands.assign(static_cast<size_t>(m), Eigen::VectorXd::Zero(d));
  choices.assign(static_cast<size_t>(m), {});
  known.assign(static_cast<size_t>(m), std::vector<bool>(obstacles.size(), false));
  neighbour_sets.assign(static_cast<size_t>(m), {});
}

const Ingredients& FormationControllerImpl::ingredients(int i, bool leader, const std::vector<int64_t>& period,
                                                        const Eigen::VectorXd& target) {
  std::vector<double> tkey;
  if (leader) tkey.assign(target.data(), target.data() + target.size());
  auto key = std::make_tuple(i, leader ? 1 : 0, period, tkey);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const auto& v = vehicles[static_cast<size_t>(i)];
  VehicleTerminalProblem p;
  p.model = v.model;
  p.limits = cfg.limits;
  p.prediction_steps_s.clear();
  for (int64_t g : period) p.prediction_steps_s.push_back(static_cast<double>(g) * cfg.tick_s);
  p.Q = Eigen::MatrixXd::Zero(2 * d, 2 * d);
  p.Q.topLeftCorner(d, d) = leader ? Qt : Ql;
  p.R = R;
  p.target_m = leader ? target : Eigen::VectorXd(Eigen::VectorXd::Zero(d));
  p.disturbance = W;
  p.model_uncertainty = cfg.robust ? cfg.model_uncertainty_eps : 0.0;
  p.horizon = cfg.horizon;
  Ingredients ing;
  ing.period_ticks = period;
  ing.t = build_vehicle_terminal(p);
  if (cfg.tightening_feedback == "hold") {
    std::vector<Eigen::MatrixXd> zero(ing.t.models.size(), Eigen::MatrixXd::Zero(d, 2 * d));
    ing.t.tightening = tighten_periodic(ing.t.models, zero, ing.t.disturbance, ing.t.constraints, cfg.horizon);
  }
  ing.inf_margin.assign(static_cast<size_t>(cfg.horizon + 1), 0.0);
  for (int t = 0; t <= cfg.horizon && t < static_cast<int>(ing.t.tightening.position_margin_inf_m.size()); ++t)
    ing.inf_margin[static_cast<size_t>(t)] = ing.t.tightening.position_margin_inf_m[static_cast<size_t>(t)];
  if (leader && ing.t.terminal_set.status == InvariantSetStatus::converged && ing.t.terminal_set.set.A.rows() > 0) {
    ing.have_set = true;
    ing.set = ing.t.terminal_set.set;
  }
  if (cfg.terminal_hold_set) {
    // maximal (robust) invariant set of the hold law u = p_e in dx = x − [p_e; 0], inside the
    // velocity and acceleration rows and |dp_a| ≤ ρ (the hold trajectory stays within ρ of p_e,
    // so a box on p_e — the workspace shrunk by ρ — keeps it inside the workspace after the
    // horizon too). A robust set needs ρ above the accumulated disturbance: if it is empty at the
    // configured ρ, ρ is doubled (up to 8×) and the radius used is reported (robustness()).
    VehicleLimits nows = cfg.limits;
    nows.workspace_lo_m.resize(0);
    nows.workspace_hi_m.resize(0);
    const size_t ph = static_cast<size_t>(cfg.horizon) % ing.t.models.size();
    for (double rho = cfg.terminal_hold_radius_m; rho <= 8.0 * cfg.terminal_hold_radius_m + 1e-12 && !ing.have_hold;
         rho *= 2.0) {
      try {
        StageConstraints sc = stage_constraints(v.model, nows);
        const int r0 = static_cast<int>(sc.h.size());
        sc.Gx.conservativeResize(r0 + 2 * d, Eigen::NoChange);
        sc.Gu.conservativeResize(r0 + 2 * d, Eigen::NoChange);
        sc.h.conservativeResize(r0 + 2 * d);
        sc.Gx.bottomRows(2 * d).setZero();
        sc.Gu.bottomRows(2 * d).setZero();
        for (int a = 0; a < d; ++a) {
          sc.Gx(r0 + 2 * a, a) = 1.0;
          sc.Gx(r0 + 2 * a + 1, a) = -1.0;
          sc.h(r0 + 2 * a) = rho;
          sc.h(r0 + 2 * a + 1) = rho;
        }
        InvariantSetResult r = terminal_set(ing.t.models[ph], Eigen::MatrixXd::Zero(d, 2 * d), sc,
                                            Eigen::VectorXd::Zero(2 * d), Eigen::VectorXd::Zero(d),
                                            ing.t.disturbance, cfg.horizon);
        if (r.status == InvariantSetStatus::converged && r.set.A.rows() > 0 && !is_empty(r.set)) {
          ing.have_hold = true;
          ing.hold = r.set;
          ing.hold_radius_m = rho;
        }
      } catch (const std::exception&) {
        // no set at this radius; try the next
      }
    }
  }
  return cache.emplace(key, std::move(ing)).first->second;
}

std::vector<double> FormationControllerImpl::neighbour_margin(int j, const std::vector<Plan>& snapshot,
                                                              const std::vector<std::vector<double>>& snap_margin,
                                                              const std::vector<double>& times) const {
  // j's actual position lies within its plan ± R_s, s = the j-steps elapsed since its plan began
  const Plan& pj = snapshot[static_cast<size_t>(j)];
  const auto& mj = snap_margin[static_cast<size_t>(j)];
  std::vector<double> out;
  for (double tk : times) {
    if (mj.empty()) {
      out.push_back(0.0);
      continue;
    }
    const double rel = tk - static_cast<double>(pj.start_tick);
    size_t s = 0;
    while (s + 1 < pj.t_ticks.size() && static_cast<double>(pj.t_ticks[s]) < rel - 1e-9) ++s;
    out.push_back(mj[std::min(s, mj.size() - 1)]);
  }
  return out;
}

VehicleMpcInput FormationControllerImpl::make_input(int i, int64_t tick, const std::vector<Plan>& snapshot,
                                                    const std::vector<std::vector<double>>& snap_margin,
                                                    const std::vector<VehicleMeasurement>& meas,
                                                    const std::vector<Eigen::VectorXd>& positions, TickOutput& out,
                                                    const Ingredients** ing_out, std::vector<int64_t>* grid) {
  const auto& v = vehicles[static_cast<size_t>(i)];
  const int N = cfg.horizon;
  const FormationTree& tree = tasks.tree_of(i);
  const bool leader = tree.leader == i;
  // prediction steps: the gaps to i's next updates (controller.md §1)
  std::vector<int64_t> steps = schedule.step_ticks(i, tick, N, cfg.scheme);
  const int Li = cfg.scheme == Scheme::multiplexed ? static_cast<int>(schedule.gaps(i).size()) : 1;
  std::vector<int64_t> period = schedule.step_ticks(i, tick, std::max(Li, 1), cfg.scheme);
  const Ingredients& ing = ingredients(i, leader, period, tree.target_m);
  *ing_out = &ing;
  grid->assign(1, 0);
  for (int64_t s : steps) grid->push_back(grid->back() + s);
  std::vector<double> times;
  for (int64_t g : *grid) times.push_back(static_cast<double>(tick + g));

  VehicleMpcInput in;
  in.vehicle = i;
  in.model = v.model;
  for (int t = 0; t < N; ++t) in.steps.push_back(ing.t.models[static_cast<size_t>(t) % ing.t.models.size()]);
  in.stage = ing.t.constraints;
  in.tightening = cfg.robust ? &ing.t.tightening : nullptr;
  in.x0 = meas[static_cast<size_t>(i)].x;
  in.R = R;
  in.P = ing.t.cost.P[static_cast<size_t>(N) % ing.t.cost.P.size()];
  in.d_safe_m = cfg.d_safe_m;
  in.d_com_m = cfg.d_com_m;
  in.radius_m = v.radius_m;
  in.polygon_sides = cfg.popup_polygon_sides;
  in.inter_sample = cfg.inter_sample;
  // references (15): leader to its target, wingman to the parent's re-sampled plan + L
  const int parent = leader ? -1 : tree.parent_of(i);
  in.x_e = Eigen::VectorXd::Zero(2 * d);
  if (leader) {
    in.Q = Qt;
    for (int t = 0; t < N; ++t) {
      in.p_ref.push_back(tree.target_m);
      in.u_ref.push_back(tree.target_m);
    }
    in.x_e.head(d) = tree.target_m;
  } else {
    in.Q = Ql;
    const Eigen::VectorXd L = tree.separation_of(i);
    const Plan& pj = snapshot[static_cast<size_t>(parent)];
    for (int t = 0; t < N; ++t) {
      Eigen::VectorXd r = sample_position(pj, times[static_cast<size_t>(t)]) + L;
      in.p_ref.push_back(r);
      in.u_ref.push_back(r);
    }
    in.x_e.head(d) = sample_position(pj, times[static_cast<size_t>(N)]) + L;
  }
  // neighbour graph (P4): two closest visible within d_com, plus the formation parent
  std::vector<int> nb = closest_visible_neighbours(i, positions, cfg.d_com_m, cfg.neighbour_count, los);
  if (parent >= 0 && std::find(nb.begin(), nb.end(), parent) == nb.end()) nb.push_back(parent);
  neighbour_sets[static_cast<size_t>(i)] = nb;
  const Eigen::VectorXd p0 = in.x0.head(d);
  for (int j : nb) {
    MpcNeighbour n;
    n.vehicle = j;
    for (double tk : times) n.p_m.push_back(sample_position(snapshot[static_cast<size_t>(j)], tk));
    n.margin_m = neighbour_margin(j, snapshot, snap_margin, times);
    n.avoid = true;
    // connectivity with the parent, if the pair is within (tightened) range now; else the cost
    // term brings the wingman back and the constraint would only make the problem infeasible
    const double gap = (positions[static_cast<size_t>(j)] - p0).cwiseAbs().maxCoeff();
    n.connect = (j == parent) && gap <= cfg.d_com_m - ing.inf_margin.back() - n.margin_m.back();
    in.neighbours.push_back(std::move(n));
  }
  // obstacles (25), only those reachable within the horizon; pop-ups once detected (27)
  double horizon_s = 0.0;
  for (int64_t s : steps) horizon_s += static_cast<double>(s) * cfg.tick_s;
  const double speed = std::max(cfg.limits.v_max_mps, in.x0.tail(d).cwiseAbs().maxCoeff()) +
                       cfg.limits.a_max_mps2 * horizon_s;
  const double reach = speed * horizon_s * std::sqrt(static_cast<double>(d)) + v.radius_m +
                       ing.inf_margin.back() * std::sqrt(static_cast<double>(d)) + 1e-6;
  double H_star = -1.0;
  for (size_t o = 0; o < obstacles.size(); ++o) {
    const ControllerObstacle& ob = obstacles[o];
    if (!ob.present) continue;
    const double dist = face_distance(ob.A, ob.b, p0);
    if (!ob.known_in_advance && !known[static_cast<size_t>(i)][o] && dist <= v.detection_range_m) {
      known[static_cast<size_t>(i)][o] = true;
      out.events.push_back(event(tick, "popup_detected", i, "obstacle '" + ob.name + "' at " + num(dist) + " m"));
    }
    const bool is_known = ob.known_in_advance || known[static_cast<size_t>(i)][o];
    if (!is_known) continue;
    if (!ob.known_in_advance && cfg.popup_constraint && dist <= v.detection_range_m) {
      // H* = clearance to the obstacle less r_v (face distance: a lower bound, conservative),
      // less the first-step robust margin (2-norm radius of the ∞-box)
      double h = dist - v.radius_m - ing.inf_margin[1] * std::sqrt(static_cast<double>(d));
      h = std::max(0.0, h);
      H_star = H_star < 0.0 ? h : std::min(H_star, h);
    }
    if (dist > reach) continue;
    in.obstacles.push_back({static_cast<int>(o), ob.A, ob.b});
  }
  in.spatial_horizon_m = H_star;
  // box on the commanded positions: |u − p| ≤ (a_max + kd v_max)/kp around the workspace
  const double slack = (cfg.limits.a_max_mps2 + v.model.kd_per_s * cfg.limits.v_max_mps) / v.model.kp_per_s2 + 1.0;
  in.u_lb.resize(d * N);
  in.u_ub.resize(d * N);
  for (int t = 0; t < N; ++t) {
    in.u_lb.segment(t * d, d) = cfg.limits.workspace_lo_m.array() - slack;
    in.u_ub.segment(t * d, d) = cfg.limits.workspace_hi_m.array() + slack;
  }
  if (ing.have_hold) {
    in.hold_set = &ing.hold;
    const int N1 = std::min<int>(N, static_cast<int>(ing.t.tightening.margins.size()) - 1);
    in.hold_lo_m = cfg.limits.workspace_lo_m;
    in.hold_hi_m = cfg.limits.workspace_hi_m;
    if (cfg.robust)
      for (int a = 0; a < d; ++a) {
        Eigen::VectorXd e = Eigen::VectorXd::Zero(d);
        e(a) = 1.0;
        const double mg = position_row_margin(ing.t.tightening, e, N1);
        in.hold_lo_m(a) += mg;
        in.hold_hi_m(a) -= mg;
      }
    in.hold_lo_m.array() += ing.hold_radius_m;
    in.hold_hi_m.array() -= ing.hold_radius_m;
    // a workspace too small for the box: drop the hold constraint rather than make every solve
    // infeasible (the robustness() report shows it)
    if ((in.hold_lo_m.array() > in.hold_hi_m.array()).any()) in.hold_set = nullptr;
  }
  // leader's terminal set about the target, when the target is within reach (docs/mpc.md)
  if (leader && cfg.leader_terminal_set && ing.have_set) {
    const double dist_inf = (p0 - tree.target_m).cwiseAbs().maxCoeff();
    if (dist_inf <= cfg.limits.v_max_mps * horizon_s) in.terminal_set = &ing.set;
  }
  return in;
}

Plan FormationControllerImpl::make_plan(int i, int64_t tick, const MpcSolution& s, const std::vector<int64_t>& grid,
                                        const Ingredients& ing, const Eigen::VectorXd& x_e) {
  Plan p;
  p.vehicle = i;
  p.start_tick = tick;
  p.tick_s = cfg.tick_s;
  p.t_ticks = grid;
  p.x = s.x;
  p.u = s.u;
  p.cost = s.cost;
  p.terminal_point_m = s.x.back().head(d);
  // terminal law (19) u = K (x − x_e) + u_e at the phase after the horizon
  const size_t ph = static_cast<size_t>(cfg.horizon) % ing.t.models.size();
  const LinearModel& M = ing.t.models[ph];
  const Eigen::MatrixXd& K = ing.t.cost.K[ph % ing.t.cost.K.size()];
  const Eigen::VectorXd u_e = x_e.head(d);
  p.terminal_A_cl = M.A + M.B * K;
  p.terminal_c = M.B * (u_e - K * x_e);
  p.terminal_step_ticks = ing.period_ticks[ph % ing.period_ticks.size()];
  if (ing.have_hold) {
    // with the hold terminal set the tail is the hold law about u_{N−1}: the vehicle comes to
    // rest there, which is also what the fallback flies (§8)
    p.terminal_point_m = s.u.back();
    p.terminal_A_cl = M.A;
    p.terminal_c = M.B * s.u.back();
  }
  return p;
}

void FormationControllerImpl::fallback(int i, int64_t tick, const std::string& reason, TickOutput& out) {
  // keep flying the previous plan's remaining inputs, then hold its terminal point (§8)
  Plan& p = plans[static_cast<size_t>(i)];
  Eigen::VectorXd u = command_at(p, tick);
  if (u.size() != d || !u.allFinite()) u = commands[static_cast<size_t>(i)];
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
  out.events.push_back(event(tick, "fallback", i, reason));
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
  add("obstacles", [](VehicleMpcInput& v) { v.obstacles.clear(); v.spatial_horizon_m = -1.0; });
  add("inter_sample", [](VehicleMpcInput& v) { v.inter_sample = false; });
  add("terminal", [](VehicleMpcInput& v) { v.terminal_set = nullptr; v.hold_set = nullptr; });
  const int d = in.model.dims;
  auto drop_rows = [d](VehicleMpcInput& v, bool velocity, bool accel) {
    // stage rows by kind: velocity rows involve only v, acceleration rows involve u
    for (int r = 0; r < v.stage.h.size(); ++r) {
      const bool has_u = v.stage.Gu.row(r).cwiseAbs().maxCoeff() > 0.0;
      const bool has_v = v.stage.Gx.row(r).tail(d).cwiseAbs().maxCoeff() > 0.0;
      if ((accel && has_u) || (velocity && !has_u && has_v)) v.stage.h(r) = 1e6;
    }
  };
  add("accel_rows", [&](VehicleMpcInput& v) { drop_rows(v, false, true); });
  add("velocity_rows", [&](VehicleMpcInput& v) { drop_rows(v, true, false); });
  add("tightening", [](VehicleMpcInput& v) {
    v.tightening = nullptr;
    for (auto& n : v.neighbours) n.margin_m.clear();
  });
  std::string yes, no;
  for (const auto& [name, v] : variants) {
    std::string& list = feasible(v) ? yes : no;
    list += (list.empty() ? "" : ",") + name;
  }
  return "feasible without: [" + yes + "]; still infeasible without: [" + no + "]";
}

void FormationControllerImpl::solve_vehicle(int i, int64_t tick, const std::vector<Plan>& snapshot,
                                            const std::vector<std::vector<double>>& snap_margin,
                                            const std::vector<VehicleMeasurement>& meas,
                                            const std::vector<Eigen::VectorXd>& positions, TickOutput& out) {
  SolveRecord rec;
  rec.vehicle = i;
  rec.tick = tick;
  try {
    const Ingredients* ing = nullptr;
    std::vector<int64_t> grid;
    const double t0 = now_s();
    VehicleMpcInput in = make_input(i, tick, snapshot, snap_margin, meas, positions, out, &ing, &grid);
    const double t_build = now_s() - t0;
    MpcSolution s = solve_vehicle_mpc(in, *solver, cfg.solver, choices[static_cast<size_t>(i)], 1);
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
        out.events.push_back(event(tick, "popup_relaxed", i,
                                   "spatial horizon H* = " + num(in.spatial_horizon_m) +
                                       " m infeasible; solved with inter-sample face constraints"));
      s = std::move(s2);
    }
    if (!solver::has_solution(s.status) && in.terminal_set != nullptr) {
      // the terminal set is not reachable from here: drop it, keep the terminal cost
      in.terminal_set = nullptr;
      MpcSolution s2 = solve_vehicle_mpc(in, *solver, cfg.solver, choices[static_cast<size_t>(i)], 1);
      s2.nodes += s.nodes;
      s2.solve_time_s += s.solve_time_s;
      s = std::move(s2);
    }
    copy_solve_figures(s, t_build, &rec);
    bool ok = solver::has_solution(s.status) && !s.u.empty() && s.u.front().allFinite();
    for (const auto& x : s.x) ok = ok && x.allFinite();
    if (!ok) {
      std::string reason = std::string(to_string(s.status)) + (s.message.empty() ? "" : ": " + s.message);
      if (s.status == solver::MiqpStatus::infeasible) reason += "; " + diagnose_infeasible(in);
      out.events.push_back(event(tick, "infeasible", i, reason));
      out.solves.push_back(rec);
      fallback(i, tick, reason, out);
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
    out.events.push_back(event(tick, "infeasible", i, std::string("error: ") + e.what()));
    fallback(i, tick, std::string("error: ") + e.what(), out);
  }
}

void FormationControllerImpl::solve_centralized(int64_t tick, const std::vector<VehicleMeasurement>& meas,
                                                const std::vector<Eigen::VectorXd>& positions, TickOutput& out) {
  SolveRecord rec;
  rec.vehicle = -1;
  rec.tick = tick;
  try {
    const double t0 = now_s();
    CentralizedInput ci;
    std::vector<const Ingredients*> ings(static_cast<size_t>(m));
    std::vector<std::vector<int64_t>> grids(static_cast<size_t>(m));
    std::vector<Eigen::VectorXd> xes(static_cast<size_t>(m));
    const std::vector<Plan> snapshot = plans;
    const std::vector<std::vector<double>> snap_margin = plan_margin;
    for (int i = 0; i < m; ++i) {
      CentralizedVehicle cv;
      cv.mpc = make_input(i, tick, snapshot, snap_margin, meas, positions, out, &ings[static_cast<size_t>(i)],
                          &grids[static_cast<size_t>(i)]);
      cv.mpc.neighbours.clear();
      const FormationTree& tree = tasks.tree_of(i);
      cv.parent = tree.leader == i ? -1 : tree.parent_of(i);
      cv.separation_m = tree.separation_of(i);
      cv.margin_m = cfg.robust ? ings[static_cast<size_t>(i)]->inf_margin : std::vector<double>();
      xes[static_cast<size_t>(i)] = cv.mpc.x_e;
      ci.vehicles.push_back(std::move(cv));
    }
    const double reach = 2.0 * cfg.limits.v_max_mps * static_cast<double>(cfg.horizon * schedule.period()) * cfg.tick_s;
    for (int i = 0; i < m; ++i)
      for (int j = i + 1; j < m; ++j) {
        const double gap = (positions[static_cast<size_t>(i)] - positions[static_cast<size_t>(j)]).cwiseAbs().maxCoeff();
        if (gap <= cfg.d_com_m + reach) ci.avoid_pairs.emplace_back(i, j);
      }
    for (int i = 0; i < m; ++i) {
      const int p = ci.vehicles[static_cast<size_t>(i)].parent;
      if (p < 0) continue;
      const double gap = (positions[static_cast<size_t>(i)] - positions[static_cast<size_t>(p)]).cwiseAbs().maxCoeff();
      if (gap <= cfg.d_com_m - 2.0 * ings[static_cast<size_t>(i)]->inf_margin.back()) ci.connect_pairs.emplace_back(i, p);
    }
    const double t_build = now_s() - t0;
    CentralizedSolution s = solve_centralized_mpc(ci, *solver, cfg.solver);
    copy_solve_figures(s, t_build, &rec);
    out.solves.push_back(rec);
    if (!solver::has_solution(s.status) || static_cast<int>(s.vehicles.size()) != m) {
      const std::string reason = std::string("centralized: ") + to_string(s.status) + (s.message.empty() ? "" : ": " + s.message);
      for (int i = 0; i < m; ++i) {
        out.events.push_back(event(tick, "infeasible", i, reason));
        fallback(i, tick, reason, out);
      }
      return;
    }
    for (int i = 0; i < m; ++i) {
      const MpcSolution& vs = s.vehicles[static_cast<size_t>(i)];
      plans[static_cast<size_t>(i)] = make_plan(i, tick, vs, grids[static_cast<size_t>(i)], *ings[static_cast<size_t>(i)],
                                                xes[static_cast<size_t>(i)]);
      plan_margin[static_cast<size_t>(i)] = cfg.robust ? ings[static_cast<size_t>(i)]->inf_margin : std::vector<double>();
      commands[static_cast<size_t>(i)] = vs.u.front();
      out.new_commands.emplace_back(i, vs.u.front());
    }
  } catch (const std::exception& e) {
    rec.status = solver::MiqpStatus::error;
    out.solves.push_back(rec);
    for (int i = 0; i < m; ++i) {
      out.events.push_back(event(tick, "infeasible", i, std::string("error: ") + e.what()));
      fallback(i, tick, std::string("error: ") + e.what(), out);
    }
  }
}

// ---- public

FormationController::FormationController(ControllerConfig config, std::vector<VehicleSpec> vehicles,
                                         std::vector<ObstacleSpec> obstacles, LineOfSight line_of_sight)
    : impl_(std::make_unique<FormationControllerImpl>()) {
  impl_->cfg = std::move(config);
  impl_->vehicles = std::move(vehicles);
  impl_->cfg_obstacles_ = std::move(obstacles);
  impl_->los = std::move(line_of_sight);
  impl_->validate_and_setup();
}

FormationController::~FormationController() = default;
FormationController::FormationController(FormationController&&) noexcept = default;
FormationController& FormationController::operator=(FormationController&&) noexcept = default;

void FormationController::check_initial_state(const std::vector<VehicleMeasurement>& measured) const {
  const auto& I = *impl_;
  if (static_cast<int>(measured.size()) != I.m)
    bad("initial state: " + std::to_string(measured.size()) + " measurements for " + std::to_string(I.m) + " vehicles");
  for (int i = 0; i < I.m; ++i) {
    const Eigen::VectorXd& x = measured[static_cast<size_t>(i)].x;
    const std::string w = "vehicle " + std::to_string(i) + " ('" + I.vehicles[static_cast<size_t>(i)].name + "')";
    if (x.size() != 2 * I.d || !x.allFinite())
      bad(w + ": initial state must have " + std::to_string(2 * I.d) + " finite entries (has " + std::to_string(x.size()) + ")");
    for (int a = 0; a < I.d; ++a)
      if (x(a) < I.cfg.limits.workspace_lo_m(a) || x(a) > I.cfg.limits.workspace_hi_m(a))
        bad(w + ": initial position " + num(x(a)) + " on axis " + std::to_string(a) + " is outside the workspace");
    const double r = I.vehicles[static_cast<size_t>(i)].radius_m;
    for (const auto& o : I.obstacles) {
      if (!o.present) continue;
      const double dist = face_distance(o.A, o.b, x.head(I.d));
      if (dist < r)
        bad(w + ": initial position is inside obstacle '" + o.name + "' inflated by r_v = " + num(r) +
            " (face distance " + num(dist) + " m)");
    }
  }
}

TickOutput FormationController::on_tick(int64_t tick, const std::vector<VehicleMeasurement>& measured) {
  auto& I = *impl_;
  TickOutput out;
  const int d = I.d, m = I.m;
  // usable measurements; an unusable one makes that vehicle fall back instead of solving
  std::vector<bool> usable(static_cast<size_t>(m), false);
  std::vector<Eigen::VectorXd> positions(static_cast<size_t>(m));
  for (int i = 0; i < m; ++i) {
    const bool ok = i < static_cast<int>(measured.size()) && measured[static_cast<size_t>(i)].x.size() == 2 * d &&
                    measured[static_cast<size_t>(i)].x.allFinite();
    usable[static_cast<size_t>(i)] = ok;
    positions[static_cast<size_t>(i)] =
        ok ? Eigen::VectorXd(measured[static_cast<size_t>(i)].x.head(d))
           : (I.plans[static_cast<size_t>(i)].empty() ? Eigen::VectorXd(Eigen::VectorXd::Constant(d, std::nan("")))
                                                      : sample_position(I.plans[static_cast<size_t>(i)], static_cast<double>(tick)));
  }
  if (!I.started) {
    // before its first solve each vehicle holds its initial position
    for (int i = 0; i < m; ++i) {
      Eigen::VectorXd x = usable[static_cast<size_t>(i)] ? measured[static_cast<size_t>(i)].x : Eigen::VectorXd(Eigen::VectorXd::Zero(2 * d));
      I.plans[static_cast<size_t>(i)] = hold_plan(i, tick, I.cfg.tick_s, x);
      I.commands[static_cast<size_t>(i)] = x.head(d);
      if (!usable[static_cast<size_t>(i)]) positions[static_cast<size_t>(i)] = x.head(d);
    }
    I.started = true;
  }
  for (int i = 0; i < m; ++i)
    if (!positions[static_cast<size_t>(i)].allFinite()) positions[static_cast<size_t>(i)] = I.commands[static_cast<size_t>(i)];
  // task manager: events at this tick; vehicles see them at their next update
  bool seq_changed = false;
  std::vector<std::vector<int>> seq;
  for (const auto& s : I.tasks.apply(tick, &seq_changed, &seq)) out.events.push_back(I.event(tick, "task", -1, s));
  if (seq_changed) {
    try {
      I.schedule = UpdateSchedule(seq, m);
    } catch (const std::invalid_argument& e) {
      out.events.push_back(I.event(tick, "task", -1, std::string("rejected sequence: ") + e.what()));
    }
  }
  std::vector<int> who = I.schedule.updating_at(tick, I.cfg.scheme);
  if (who.empty()) return out;
  std::vector<VehicleMeasurement> meas(static_cast<size_t>(m));
  for (int i = 0; i < m; ++i)
    meas[static_cast<size_t>(i)].x = usable[static_cast<size_t>(i)] ? measured[static_cast<size_t>(i)].x
                                                                    : sample_state(I.plans[static_cast<size_t>(i)], static_cast<double>(tick));
  if (I.cfg.scheme == Scheme::centralized) {
    bool all = true;
    for (int i = 0; i < m; ++i) all = all && usable[static_cast<size_t>(i)];
    if (!all) {
      for (int i = 0; i < m; ++i) I.fallback(i, tick, "unusable measurement in the fleet", out);
      return out;
    }
    I.solve_centralized(tick, meas, positions, out);
    return out;
  }
  // everyone solving at this tick uses the plans broadcast before it (a group entry, Scheme 1)
  const std::vector<Plan> snapshot = I.plans;
  const std::vector<std::vector<double>> snap_margin = I.plan_margin;
  for (int i : who) {
    if (!usable[static_cast<size_t>(i)]) {
      I.fallback(i, tick, "measurement missing, wrong size or not finite", out);
      continue;
    }
    I.solve_vehicle(i, tick, snapshot, snap_margin, meas, positions, out);
  }
  return out;
}

const std::vector<Plan>& FormationController::plans() const { return impl_->plans; }
const std::vector<Eigen::VectorXd>& FormationController::commands() const { return impl_->commands; }
const std::vector<FormationTree>& FormationController::formation() const { return impl_->tasks.formation(); }
const std::vector<std::vector<int>>& FormationController::neighbours() const { return impl_->neighbour_sets; }
const ControllerConfig& FormationController::config() const { return impl_->cfg; }

std::vector<VehicleRobustness> FormationController::robustness() {
  auto& I = *impl_;
  std::vector<VehicleRobustness> out;
  for (int i = 0; i < I.m; ++i) {
    VehicleRobustness r;
    r.vehicle = i;
    const int L = I.cfg.scheme == Scheme::multiplexed ? static_cast<int>(I.schedule.gaps(i).size()) : 1;
    int64_t first = 0;
    while (first < I.schedule.period()) {
      const auto who = I.schedule.updating_at(first, Scheme::multiplexed);
      if (std::find(who.begin(), who.end(), i) != who.end()) break;
      ++first;
    }
    r.step_ticks = I.schedule.step_ticks(i, first, std::max(L, 1), I.cfg.scheme);
    const FormationTree& tree = I.tasks.tree_of(i);
    try {
      const Ingredients& ing = I.ingredients(i, tree.leader == i, r.step_ticks, tree.target_m);
      r.position_margin_m = I.cfg.robust ? ing.inf_margin : std::vector<double>(ing.inf_margin.size(), 0.0);
      r.d_safe_tightened_m = I.cfg.d_safe_m + 2.0 * (r.position_margin_m.empty() ? 0.0 : r.position_margin_m.back());
      r.nominal_spectral_radius = ing.t.uncertainty.nominal_spectral_radius;
      r.worst_spectral_radius = ing.t.uncertainty.worst_spectral_radius;
      r.schur_all_vertices = ing.t.uncertainty.schur_all_vertices;
      r.terminal_set_nonempty = ing.have_hold;
      r.terminal_hold_radius_m = ing.hold_radius_m;
    } catch (const std::exception&) {
      r.schur_all_vertices = false;
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace skein::controller
