// What the summary reports (cosim.h RunMetrics): trajectory samples, formation error against the
// controller's own formation trees, targets, and the scenario's success criteria at the end; the
// running sums are a MetricsAccumulator (cosim_metrics.h), the trajectory hash among them.
#include "cosim/cosim_metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>

#include "cosim/cosim_impl.h"

namespace skein::cosim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, v.size() - 1);
  const double f = pos - static_cast<double>(lo);
  return v[lo] * (1 - f) + v[hi] * f;
}

std::string vec_text(const Eigen::VectorXd& p) {
  std::string s;
  for (Eigen::Index a = 0; a < p.size(); ++a) {
    char b[32];
    std::snprintf(b, sizeof(b), "%s%g", a ? ", " : "", p(a));
    s += b;
  }
  return s;
}

// FCL's collision episodes and minimum clearances of the run
void collision_metrics(const Scenario& sc, const geometry::GroundTruth& gt, RunMetrics& m) {
  for (const auto& c : gt.events()) {
    ++m.collisions;
    if (c.pair.kind == geometry::PairKind::vehicle_obstacle)
      ++m.vehicle_obstacle_collisions;
    else
      ++m.vehicle_vehicle_collisions;
    m.max_penetration_m = std::max(m.max_penetration_m, c.max_penetration_depth_m);
  }
  // min clearances (FCL); pairs never narrowphased are lower bounds
  m.min_clearance_vehicle_vehicle_m = kInf;
  m.min_clearance_vehicle_obstacle_m = kInf;
  for (const auto& p : gt.min_clearances()) {
    PairMinimum pm;
    pm.a = sc.vehicles[p.pair.vehicle].name;
    pm.b = p.pair.kind == geometry::PairKind::vehicle_obstacle ? sc.obstacles[p.pair.other].name
                                                               : sc.vehicles[p.pair.other].name;
    pm.min_clearance_m = p.min_clearance_m;
    pm.exact = p.exact;
    pm.time_s = p.time_s;
    m.pair_minima.push_back(pm);
    // the minimum over pairs; it is exact if the minimising pair was narrowphased
    if (p.pair.kind == geometry::PairKind::vehicle_obstacle) {
      if (p.min_clearance_m < m.min_clearance_vehicle_obstacle_m) {
        m.min_clearance_vehicle_obstacle_m = p.min_clearance_m;
        m.min_clearance_vehicle_obstacle_exact = p.exact;
      }
    } else if (p.min_clearance_m < m.min_clearance_vehicle_vehicle_m) {
      m.min_clearance_vehicle_vehicle_m = p.min_clearance_m;
      m.min_clearance_vehicle_vehicle_exact = p.exact;
    }
  }
}

void solve_metrics(const std::vector<SolveLogRow>& solves, RunMetrics& m) {
  std::vector<double> times;
  for (const auto& s : solves) {
    ++m.solves;
    if (s.status == solver::MiqpStatus::node_limit) ++m.node_limit_solves;
    if (!solver::has_solution(s.status)) ++m.infeasible_solves;
    times.push_back(s.solve_time_s);
  }
  m.solve_time_median_s = percentile(times, 0.5);
  m.solve_time_p99_s = percentile(times, 0.99);
  m.solve_time_max_s = times.empty() ? 0.0 : *std::max_element(times.begin(), times.end());
}

// the scenario's success criteria that the metrics `m` fail (crashed: per vehicle, a wreck)
std::vector<std::string> failed_criteria(const Scenario& sc, const RunMetrics& m,
                                         const std::vector<bool>& crashed) {
  std::vector<std::string> failures;
  if (!sc.success.expect_collisions && m.collisions > 0)
    failures.push_back(std::to_string(m.collisions) + " FCL collision(s), none expected");
  if (sc.success.expect_collisions && m.collisions == 0)
    failures.push_back("a collision was expected, FCL reports none");
  for (const auto& c : m.crashes)
    if (!sc.success.expect_crashes) {
      const std::string with =
          c.with_kind == CollisionWith::obstacle
              ? "obstacle '" + sc.obstacles[static_cast<std::size_t>(c.with)].name + "'"
          : c.with_kind == CollisionWith::vehicle
              ? "vehicle '" + sc.vehicles[static_cast<std::size_t>(c.with)].name + "'"
              : std::string("the ground");
      char buf[240];
      std::snprintf(buf, sizeof(buf), "%s crashed into %s at %.2f s (%.2f m/s)",
                    sc.vehicles[static_cast<std::size_t>(c.vehicle)].name.c_str(), with.c_str(),
                    c.time_s, c.relative_speed_mps);
      failures.push_back(buf);
    }
  if (sc.success.expect_crashes && m.crashes.empty())
    failures.push_back("a crash was expected, none happened");
  if (!sc.success.expect_targets_reached && !m.targets.empty() && m.all_targets_reached)
    failures.push_back("the targets were expected NOT to be reached, but all were");
  for (const auto& t : m.targets)
    if (sc.success.expect_targets_reached && !t.reached_in_time) {
      char buf[200];
      const int vi = sc.vehicle_index(t.vehicle);
      const bool wreck = vi >= 0 && crashed[static_cast<std::size_t>(vi)];
      if (t.reached_s)
        std::snprintf(buf, sizeof(buf),
                      "%s reached its target at %.2f s, after the deadline %.2f s",
                      t.vehicle.c_str(), *t.reached_s, t.deadline_s);
      else if (wreck)
        std::snprintf(buf, sizeof(buf),
                      "%s never came within %.3g m of its target (closest %.3f m): it crashed",
                      t.vehicle.c_str(), t.tolerance_m, t.min_distance_m);
      else
        std::snprintf(buf, sizeof(buf),
                      "%s never came within %.3g m of its target (closest %.3f m)",
                      t.vehicle.c_str(), t.tolerance_m, t.min_distance_m);
      failures.push_back(buf);
    }
  if (sc.success.expect_infeasible && m.infeasible_solves == 0)
    failures.push_back("infeasible solves were expected, none reported");
  if (!sc.success.expect_infeasible && m.infeasible_solves > 0)
    failures.push_back(std::to_string(m.infeasible_solves) + " infeasible solve(s), none expected");
  return failures;
}

}  // namespace

void TrajectoryHasher::add(const sim::VehicleState& s) {
  double v[10] = {s.position_W_m.x(),  s.position_W_m.y(),   s.position_W_m.z(),
                  s.q_WB.w(),          s.q_WB.x(),           s.q_WB.y(),
                  s.q_WB.z(),          s.velocity_W_mps.x(), s.velocity_W_mps.y(),
                  s.velocity_W_mps.z()};
  unsigned char bytes[sizeof(v)];
  std::memcpy(bytes, v, sizeof(v));
  for (unsigned char b : bytes) {
    h ^= b;
    h *= 1099511628211ULL;
  }
}

std::string TrajectoryHasher::hex() const {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

void MetricsAccumulator::init_targets(const SuccessCriteria& success) {
  for (const auto& c : success.targets) {
    TargetResult r;
    r.vehicle = c.vehicle;
    r.position_m = c.position_m;
    r.tolerance_m = c.tolerance_m;
    r.deadline_s = c.deadline_s;
    r.final_distance_m = kInf;
    r.min_distance_m = kInf;
    targets.push_back(r);
  }
}

void MetricsAccumulator::add_formation_error(double e_m) {
  ferr_sum += e_m;
  ferr_sq += e_m * e_m;
  ferr_max = std::max(ferr_max, e_m);
  ++ferr_count;
}

void MetricsAccumulator::add_infeasible_solve() {
  ++infeasible_so_far;
  last_infeasible_note = "infeasible: " + std::to_string(infeasible_so_far);
}

void MetricsAccumulator::formation_error(RunMetrics& m) const {
  m.formation_error_mean_m = ferr_count ? ferr_sum / static_cast<double>(ferr_count) : 0.0;
  m.formation_error_rms_m = ferr_count ? std::sqrt(ferr_sq / static_cast<double>(ferr_count)) : 0.0;
  m.formation_error_max_m = ferr_max;
  m.formation_error_final_m = ferr_last;
}

void CoSimulation::Impl::update_targets(const std::vector<sim::VehicleState>& states) {
  for (auto& r : acc.targets) {
    const int i = sc.vehicle_index(r.vehicle);
    const double d =
        (states[static_cast<std::size_t>(i)].position_W_m.head(dims) - r.position_m).norm();
    r.final_distance_m = d;
    // a wreck reaches nothing: where it falls or slides is not the mission
    if (crashed[static_cast<std::size_t>(i)]) continue;
    r.min_distance_m = std::min(r.min_distance_m, d);
    if (!r.reached_s && d <= r.tolerance_m) {
      r.reached_s = now_s();
      char buf[200];
      std::snprintf(buf, sizeof(buf), "%s within %.3g m of target (%s)", r.vehicle.c_str(),
                    r.tolerance_m, vec_text(r.position_m).c_str());
      add_event(RunEventKind::target_reached, i, buf);
    }
  }
}

void CoSimulation::Impl::record_sample(const std::vector<sim::VehicleState>& states) {
  logs.trajectory.push_back({step, states});
  for (int i = 0; i < n; ++i)
    frames.trails[static_cast<std::size_t>(i)].push_back(
        states[static_cast<std::size_t>(i)].position_W_m);
  frames.trail_steps.push_back(step);
  // clearances.csv's rows of this sample (the formation errors are filled below)
  const std::size_t first_row = logs.clearances.size();
  const std::vector<int> nearest = nearest_vehicles(states);
  for (int i = 0; i < n; ++i)
    logs.clearances.push_back(clearance_row(states, i, nearest[static_cast<std::size_t>(i)]));
  // formation error of every wingman against its slot relative to its leader, in the groups the
  // controller flies now
  double sum_now = 0;
  int count_now = 0;
  for (const auto& tree : ctrl->formation()) {
    const auto& pL = states[static_cast<std::size_t>(tree.leader)].position_W_m;
    for (int i : tree.members) {
      if (i == tree.leader) continue;
      const Eigen::VectorXd e = states[static_cast<std::size_t>(i)].position_W_m.head(dims) -
                                pL.head(dims) - tree.offset_from_leader(i);
      const double en = e.norm();
      acc.add_formation_error(en);
      sum_now += en;
      ++count_now;
      logs.clearances[first_row + static_cast<std::size_t>(i)].formation_error_m = en;
    }
  }
  acc.ferr_last = count_now ? sum_now / count_now : 0.0;
}

// FCL's signed clearances of vehicle i at a sample (identity attitudes: the ground truth's
// spheres): to every obstacle, and to the closest other vehicle (chosen by the spheres' gap, then
// measured by FCL). Read-only queries: the run does not depend on them.
ClearanceLogRow CoSimulation::Impl::clearance_row(const std::vector<sim::VehicleState>& states,
                                                  int i, int nearest) const {
  const auto iu = static_cast<std::size_t>(i);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d& p = states[iu].position_W_m;
  ClearanceLogRow r;
  r.physics_step = step;
  r.vehicle = i;
  for (int o = 0; o < static_cast<int>(obstacles_W.size()); ++o) {
    const auto& [lo, hi] = obstacle_boxes_W[static_cast<std::size_t>(o)];
    const double box_gap = (p - p.cwiseMax(lo).cwiseMin(hi)).norm() - sc.vehicles[iu].radius_m;
    r.obstacle_clearance_m.push_back(
        box_gap > kClearanceLogRange_m ? kInf : gt->vehicle_obstacle_clearance(i, p, I, o));
  }
  r.nearest_vehicle = nearest;
  if (r.nearest_vehicle >= 0)
    r.nearest_vehicle_clearance_m = gt->vehicle_vehicle_clearance(
        i, p, I, r.nearest_vehicle,
        states[static_cast<std::size_t>(r.nearest_vehicle)].position_W_m, I);
  return r;
}

std::vector<int> CoSimulation::Impl::nearest_vehicles(
    const std::vector<sim::VehicleState>& states) const {
  std::vector<int> nearest(static_cast<std::size_t>(n), -1);
  auto gap = [&](int i, int j) {
    const auto iu = static_cast<std::size_t>(i), ju = static_cast<std::size_t>(j);
    return (states[ju].position_W_m - states[iu].position_W_m).norm() - sc.vehicles[iu].radius_m -
           sc.vehicles[ju].radius_m;
  };
  double r_max = 0.0;
  bool finite = true;
  for (int i = 0; i < n; ++i) {
    r_max = std::max(r_max, sc.vehicles[static_cast<std::size_t>(i)].radius_m);
    finite = finite && states[static_cast<std::size_t>(i)].position_W_m.allFinite();
  }
  if (!finite || n < 2) {
    // every pair (a NaN gap never wins; a NaN cannot be sorted by)
    for (int i = 0; i < n; ++i) {
      double best = kInf;
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        const double g = gap(i, j);
        if (g < best) {
          best = g;
          nearest[static_cast<std::size_t>(i)] = j;
        }
      }
    }
    return nearest;
  }
  // sweep outwards along the axis the vehicles spread most along (a fleet's lanes side by side: y)
  // from each vehicle, stopping where even the distance along it alone leaves a gap above the
  // best one (|Δx| − r_i − r_max > best); the same pairs' gaps, so the same vehicle as the loop
  // over all pairs, ties to the lowest index
  Eigen::Vector3d lo = states.front().position_W_m, hi = lo;
  for (const auto& st : states) {
    lo = lo.cwiseMin(st.position_W_m);
    hi = hi.cwiseMax(st.position_W_m);
  }
  Eigen::Index axis = 0;
  (hi - lo).maxCoeff(&axis);
  std::vector<int> by_x(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) by_x[static_cast<std::size_t>(i)] = i;
  auto x = [&](int i) { return states[static_cast<std::size_t>(i)].position_W_m(axis); };
  std::sort(by_x.begin(), by_x.end(),
            [&](int a, int b) { return x(a) < x(b) || (x(a) == x(b) && a < b); });
  for (int k = 0; k < n; ++k) {
    const int i = by_x[static_cast<std::size_t>(k)];
    const double ri = sc.vehicles[static_cast<std::size_t>(i)].radius_m;
    double best = kInf;
    int best_j = -1;
    auto consider = [&](int j) {
      const double g = gap(i, j);
      if (g < best || (g == best && j < best_j)) {
        best = g;
        best_j = j;
      }
    };
    for (int l = k - 1, h = k + 1; l >= 0 || h < n;) {
      const double dl = l >= 0 ? x(i) - x(by_x[static_cast<std::size_t>(l)]) : kInf;
      const double dh = h < n ? x(by_x[static_cast<std::size_t>(h)]) - x(i) : kInf;
      const double d = std::min(dl, dh);
      // (a nanometre of slack: |Δx| and the norm are rounded separately)
      if (d - ri - r_max > best + 1e-9) break;
      if (dl <= dh)
        consider(by_x[static_cast<std::size_t>(l--)]);
      else
        consider(by_x[static_cast<std::size_t>(h++)]);
    }
    nearest[static_cast<std::size_t>(i)] = best_j;
  }
  return nearest;
}

void CoSimulation::Impl::finish() {
  if (finished) return;
  finished = true;
  RunMetrics& m = metrics;
  m.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - acc.wall_start).count();
  m.sim_time_s = now_s();
  m.real_time_factor = m.wall_time_s > 0 ? m.sim_time_s / m.wall_time_s : 0.0;
  m.cpu_time_s = static_cast<double>(std::clock() - acc.cpu_start) / CLOCKS_PER_SEC;
  m.real_time_factor_cpu = m.cpu_time_s > 0 ? m.sim_time_s / m.cpu_time_s : 0.0;
  m.trajectory_hash = acc.hasher.hex();
  m.faults = faults.metrics();
  if (ctrl) {
    const controller::RadioStats& r = ctrl->radio_stats();
    m.faults.broadcasts = r.broadcasts;
    m.faults.stale_views = r.stale_views;
    m.faults.max_stale_ticks = r.max_stale_ticks;
    m.faults.commits = r.commits;
    m.faults.aborts_missing = r.aborts_missing;
    m.faults.aborts_conflict = r.aborts_conflict;
  }
  collision_metrics(sc, *gt, m);
  acc.formation_error(m);
  m.crashes = crashes;
  m.targets = acc.targets;
  m.all_targets_reached = true;
  for (auto& t : m.targets) {
    t.reached_in_time = t.reached_s && *t.reached_s <= t.deadline_s + 1e-12;
    m.all_targets_reached = m.all_targets_reached && t.reached_in_time;
  }
  solve_metrics(logs.solves, m);
  m.ground_truth_uncertified_steps = acc.uncertified_steps;
  for (int i = 0; i < n; ++i) m.autopilot_refused_steps += world.refused_steps(i);
  m.failures = failed_criteria(sc, m, crashed);
  m.success = m.failures.empty();
  report_progress(true);
}

std::vector<TighteningFigures> CoSimulation::tightening() {
  std::vector<TighteningFigures> out;
  for (const auto& r : impl_->ctrl->robustness()) {
    TighteningFigures f;
    f.vehicle = impl_->sc.vehicles[static_cast<std::size_t>(r.vehicle)].name;
    for (auto t : r.step_ticks)
      f.step_s.push_back(static_cast<double>(t) * impl_->sc.controller.tick_s);
    f.position_margin_m = r.position_margin_m;
    f.d_safe_tightened_m = r.d_safe_tightened_m;
    out.push_back(f);
  }
  return out;
}

std::vector<std::string> CoSimulation::robustness_lines() {
  std::vector<std::string> out;
  for (const auto& r : impl_->ctrl->robustness()) {
    std::ostringstream o;
    o << impl_->sc.vehicles[static_cast<std::size_t>(r.vehicle)].name << ": steps";
    for (auto t : r.step_ticks)
      o << " " << static_cast<double>(t) * impl_->sc.controller.tick_s << " s";
    o << "; position margins m_t (t = 0..N)";
    for (double m : r.position_margin_m) o << " " << m;
    o << " m; tightened d_safe " << r.d_safe_tightened_m << " m; spectral radius A+BK "
      << r.nominal_spectral_radius << ", worst over the uncertainty " << r.worst_spectral_radius
      << (r.schur_all_vertices ? " (Schur)" : " (NOT Schur)") << "; hold terminal set "
      << (r.terminal_set_nonempty ? "non-empty" : "EMPTY") << ", hover box b "
      << r.terminal_hold_radius_m << " m";
    if (r.terminal_hold_radius_min_m > 0)
      o << " (smallest with a set " << r.terminal_hold_radius_min_m << " m, + 0.1 m)";
    if (impl_->sc.controller.robust && r.terminal_set_nonempty &&
        std::isfinite(r.radio_reach_hover_m))
      o << "; over a radio its plans, hovering, reach " << r.radio_reach_hover_m
        << " m (robust_design.md §8.8)";
    out.push_back(o.str());
  }
  return out;
}

}  // namespace skein::cosim
