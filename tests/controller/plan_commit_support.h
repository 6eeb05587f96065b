// The commit protocol's test harness (docs/robust_design.md §8; plan_commit_test.cc and its slow
// sweep): four vehicles crossing through a square's centre on the linear model, robust against
// 0.02 m kicks drawn inside W, over a random loss/delay channel; what a flight showed.
#pragma once

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "controller/neighbours.h"
#include "controller/plan_mailbox.h"
#include "controller/tightening.h"
#include "tests/controller/scripted_harness.h"

namespace skein::controller::testing {

// Four vehicles crossing through the middle of a square of side `side` (each its own group,
// swapping corners), robust against position kicks of 0.02 m, the linear model disturbed inside W.
struct Crossing {
  ControllerConfig cfg;
  std::vector<VehicleSpec> veh;
  FormationController c;
  LinearFleet fleet;
  static ControllerConfig config(bool commit, bool group_entry, double side, bool velocities) {
    ControllerConfig k = paper_config(4);
    k.groups = {line_group("a", {0}, vec2(side, side), 2.0),
                line_group("b", {1}, vec2(0, side), 2.0), line_group("c", {2}, vec2(side, 0), 2.0),
                line_group("d", {3}, vec2(0, 0), 2.0)};
    if (group_entry) k.update_sequence = UpdateSequence({{0, 1}, {2}, {3}}, 4);
    k.robust = true;
    k.disturbance = position_disturbance(2, 0.02);
    k.plan_commit = commit;
    k.plan_velocities = velocities;
    k.stale_plan_margin = false;
    k.limits.workspace_lo_m = vec2(-6, -6);
    k.limits.workspace_hi_m = vec2(side + 6, side + 6);
    return k;
  }
  Crossing(bool commit, bool group_entry, double side = 8.0, bool velocities = true)
      : cfg(config(commit, group_entry, side, velocities)),
        veh(paper_vehicles(4)),
        c(cfg, veh, {}, nullptr),
        fleet(veh[0].model, cfg.tick_s,
              {state2(0, 0), state2(side, 0), state2(0, side), state2(side, side)}) {
    fleet.w_bar = 0.02;
  }
};

struct Outcome {
  int infeasible = 0;
  int unclear_ticks = 0;     // ticks at which two committed plans were not clear
  double min_gap = 1e9;      // smallest ∞-distance between two vehicles, any tick (reported)
  double max_excess = -1e9;  // largest distance outside its committed tube at its own updates
  int64_t aborts = 0, commits = 0;
  double least_moved_m = 0.0;  // the smallest ∞-distance a vehicle ended from its start
  std::string reasons;
};

// Flies `ticks` ticks of a controller on the linear fleet (its channel already set) and checks
// (I) at every tick and A1 at every update.
inline Outcome run_commit(FormationController& c, LinearFleet& fleet, const ControllerConfig& cfg,
                          int64_t ticks) {
  // each vehicle's robust margins per grid point (one period: every update has the same gaps)
  std::vector<std::vector<double>> margin;
  for (const auto& r : c.robustness()) margin.push_back(r.position_margin_m);
  Outcome o;
  std::vector<Eigen::VectorXd> start;
  for (const auto& x : fleet.x) start.emplace_back(x.head(2));
  for (int64_t k = 0; k < ticks; ++k) {
    const std::vector<int> upd = cfg.update_sequence.updating_at(k, cfg.scheme);
    const TickOutput out = fleet.step(c, k, upd);
    o.infeasible += testing::count_events(out.events, ControllerEventKind::infeasible);
    for (const auto& e : out.events)
      if (e.kind == ControllerEventKind::infeasible)
        o.reasons += "tick " + std::to_string(k) + " vehicle " + std::to_string(e.vehicle) + ": " +
                     e.detail + "\n";
    const auto& P = c.plans();
    bool all_clear = true;
    for (size_t i = 0; i < P.size(); ++i)
      for (size_t j = i + 1; j < P.size(); ++j) {
        // (I): the committed plans, with their margins, from the next tick on (the hold plans
        // of tick 0 carry none)
        const auto& mi = P[i].start_tick > 0 ? margin[i] : std::vector<double>{};
        const auto& mj = P[j].start_tick > 0 ? margin[j] : std::vector<double>{};
        all_clear = all_clear && plans_clear(P[i], mi, P[j], mj, cfg.d_safe_m - 1e-6, k + 1);
      }
    // A1 on the linear model: at its own update (a grid instant of its committed plan) every
    // vehicle is inside its plan's tube (with (I) this is the argument's conclusion; between grid
    // instants the path is not the linear interpolation the rows assume, A11, outside it)
    for (int v : cfg.update_sequence.updating_at(k + 1, cfg.scheme)) {
      const size_t sv = static_cast<size_t>(v);
      const Plan& pv = P[sv];
      const double rel = static_cast<double>(k + 1 - pv.start_tick);
      size_t step = 0;
      while (step < pv.t_ticks.size() && static_cast<double>(pv.t_ticks[step]) < rel - 1e-9) ++step;
      const double m = step < pv.t_ticks.size() ? margin[sv][std::min(step, margin[sv].size() - 1)]
                                                : pv.hold_box_m;
      const Eigen::VectorXd ctr = step < pv.t_ticks.size()
                                      ? sample_position(pv, static_cast<double>(k + 1))
                                      : Eigen::VectorXd(pv.terminal_point_m);
      o.max_excess = std::max(o.max_excess, (fleet.x[sv].head(2) - ctr).cwiseAbs().maxCoeff() - m);
    }
    for (size_t i = 0; i < P.size(); ++i)
      for (size_t j = i + 1; j < P.size(); ++j) {
        o.min_gap =
            std::min(o.min_gap, (fleet.x[i].head(2) - fleet.x[j].head(2)).cwiseAbs().maxCoeff());
      }
    if (!all_clear) ++o.unclear_ticks;
  }
  o.least_moved_m = 1e9;
  for (size_t i = 0; i < fleet.x.size(); ++i)
    o.least_moved_m =
        std::min(o.least_moved_m, (fleet.x[i].head(2) - start[i]).cwiseAbs().maxCoeff());
  o.aborts = c.radio_stats().aborts_missing + c.radio_stats().aborts_conflict;
  o.commits = c.radio_stats().commits;
  return o;
}

inline Outcome fly(bool commit, bool group_entry, double loss, int max_delay, uint64_t pattern,
                   bool vertex_kicks = false, double side = 8.0, int64_t ticks = 120,
                   bool velocities = true) {
  Crossing s(commit, group_entry, side, velocities);
  s.fleet.vertex_kicks = vertex_kicks;
  s.fleet.rng.seed(7919 * pattern + 1);  // the kicks vary with the pattern too
  std::mt19937_64 rng(pattern);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::uniform_int_distribution<int> D(0, max_delay);
  s.c.set_plan_channel([&](int, int, int64_t) {
    return PlanDelivery{U(rng) >= loss, static_cast<int64_t>(D(rng))};
  });
  return run_commit(s.c, s.fleet, s.cfg, ticks);
}

}  // namespace skein::controller::testing
