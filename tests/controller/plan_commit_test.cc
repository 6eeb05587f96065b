// The commit protocol over a radio (docs/robust_design.md §8, controller/plan_commit.cc):
// - Clear(P, Q) (neighbours.h plans_clear) against an independent dense sampling of both regions,
//   and its symmetry;
// - the invariant of §8.4 on the linear model: over random loss and delay patterns (per packet),
//   two update sequences (round robin and one with a group entry) and kicks inside W (every second
//   pattern at W's vertices, the worst case of the convex set), the
//   committed plans (with their margins) stay pairwise clear at every tick, every vehicle is
//   inside its committed tube at its updates (A1), and no solve is infeasible (§8.5); the negative
//   control (the plans used as received, today's rule) loses feasibility;
// - every vehicle falling back at once stays clear;
// - a perfect channel commits every plan at once.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "controller/neighbours.h"
#include "controller/plan_mailbox.h"
#include "controller/tightening.h"
#include "tests/controller/plan_commit_support.h"
#include "tests/controller/scripted_harness.h"

namespace skein::controller {
namespace {

using testing::Crossing;
using testing::fly;
using testing::Outcome;

// the lanes' spacing (∞-norm) in the paper's configuration: hovering vehicles find each other
// relevant up to 4.5-5 m by their states and beyond 6 m by the speed bound (measured with this
// test at 3-7 m)
constexpr double kLaneGap = 5.5;

// A leader and its wingman (a line, 2 m) to `target`, robust against 0.02 m kicks, connectivity
// limit d_com.
ControllerConfig robust_pair(const Eigen::VectorXd& target, double d_com) {
  ControllerConfig k = testing::paper_config(2);
  k.groups = {testing::line_group("g", {0, 1}, target, 2.0)};
  k.robust = true;
  k.disturbance = position_disturbance(2, 0.02);
  k.stale_plan_margin = false;
  k.d_com_m = d_com;
  return k;
}

// A plan flying straight from p0 at velocity v for n steps of `step` ticks, then boxed.
Plan straight_plan(const Eigen::Vector2d& p0, const Eigen::Vector2d& v, int64_t start, int n,
                   int64_t step, double box) {
  Plan p;
  p.vehicle = 0;
  p.start_tick = start;
  p.tick_s = 0.1;
  for (int k = 0; k <= n; ++k) {
    p.t_ticks.push_back(k * step);
    Eigen::VectorXd x(4);
    x << p0 + v * (0.1 * static_cast<double>(k * step)), v;
    p.x.push_back(x);
    if (k < n) p.u.push_back(x.head(2));
  }
  p.terminal_point_m = p.x.back().head(2);
  p.hold_box_m = box;
  return p;
}

// The independent reference: both regions sampled every 0.05 tick from `from` to well after both
// horizons; at each sample some axis must separate them by d_safe plus both margins (position and
// margin linear between grid points, A11; the box beyond the horizon).
bool dense_clear(const Plan& a, const std::vector<double>& ma, const Plan& b,
                 const std::vector<double>& mb, double d_safe, int64_t from) {
  auto region = [](const Plan& p, const std::vector<double>& m, double tk, Eigen::Vector2d* c,
                   double* r) {
    if (tk > static_cast<double>(p.end_tick())) {
      *c = p.terminal_point_m;
      *r = p.hold_box_m;
      return;
    }
    const double rel = std::max(0.0, tk - static_cast<double>(p.start_tick));
    size_t k = 0;
    while (k + 1 < p.t_ticks.size() && static_cast<double>(p.t_ticks[k + 1]) < rel) ++k;
    const double t0 = static_cast<double>(p.t_ticks[k]);
    const double t1 = static_cast<double>(p.t_ticks[std::min(k + 1, p.t_ticks.size() - 1)]);
    const double w = t1 > t0 ? std::clamp((rel - t0) / (t1 - t0), 0.0, 1.0) : 0.0;
    *c = (1 - w) * p.x[k].head(2) + w * p.x[std::min(k + 1, p.x.size() - 1)].head(2);
    *r = (1 - w) * m[std::min(k, m.size() - 1)] + w * m[std::min(k + 1, m.size() - 1)];
  };
  const double end = static_cast<double>(std::max(a.end_tick(), b.end_tick())) + 2.0;
  for (double tk = static_cast<double>(from); tk <= end; tk += 0.05) {
    Eigen::Vector2d ca, cb;
    double ra = 0, rb = 0;
    region(a, ma, tk, &ca, &ra);
    region(b, mb, tk, &cb, &rb);
    if ((ca - cb).cwiseAbs().maxCoeff() < d_safe + ra + rb - 1e-6) return false;
  }
  return true;
}

TEST(PlansClear, ImpliesTheDenselySampledRegionsAreApartAndIsSymmetric) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int clear = 0, not_clear = 0;
  for (int k = 0; k < 2000; ++k) {
    const Plan a =
        straight_plan(Eigen::Vector2d(4 * U(rng), 4 * U(rng)),
                      Eigen::Vector2d(3 * U(rng), 3 * U(rng)), 0, 3, 5, 0.3 + 0.3 * U(rng) + 0.3);
    const Plan b =
        straight_plan(Eigen::Vector2d(4 * U(rng), 4 * U(rng)),
                      Eigen::Vector2d(3 * U(rng), 3 * U(rng)), 2, 3, 5, 0.3 + 0.3 * U(rng) + 0.3);
    const std::vector<double> ma{0.0, 0.05, 0.1, 0.15}, mb{0.0, 0.04, 0.08, 0.12};
    const int64_t from = 2 + static_cast<int64_t>(3 * (U(rng) + 1));
    const bool c = plans_clear(a, ma, b, mb, 0.5, from);
    ASSERT_EQ(c, plans_clear(b, mb, a, ma, 0.5, from)) << "instance " << k;
    if (c) {
      ++clear;
      EXPECT_TRUE(dense_clear(a, ma, b, mb, 0.5, from)) << "instance " << k;
    } else {
      ++not_clear;
    }
  }
  // both outcomes occur, so the test can fail either way
  EXPECT_GT(clear, 200);
  EXPECT_GT(not_clear, 200);
  // no box, or another dimension: nothing is promised beyond the horizon
  Plan nobox = straight_plan(Eigen::Vector2d(0, 0), Eigen::Vector2d(0, 0), 0, 3, 5, -1.0);
  const Plan far = straight_plan(Eigen::Vector2d(50, 50), Eigen::Vector2d(0, 0), 0, 3, 5, 0.5);
  EXPECT_FALSE(plans_clear(nobox, {}, far, {}, 0.5, 0));
  EXPECT_TRUE(plans_in_range_from(far, {}, far, {}, 10.0, 0));
  EXPECT_FALSE(plans_in_range_from(far, {}, nobox, {}, 10.0, 0));
}

TEST(RadioCommit, CommittedPlansStayClearOverRandomLossAndDelayAndTodaysRuleDoesNot) {
  int control_failures = 0;
  int64_t aborts = 0, commits = 0;
  double min_gap = 1e9, control_gap = 1e9;
  for (bool group_entry : {false, true})
    for (double loss : {0.2, 0.5, 0.9})
      for (uint64_t pattern = 1; pattern <= 6; ++pattern) {
        const int delay = static_cast<int>(pattern % 4) * 2;  // 0, 2, 4, 6 ticks at most
        const std::string what = "group entry " + std::to_string(group_entry) + " loss " +
                                 std::to_string(loss) + " delay ≤ " + std::to_string(delay) +
                                 " pattern " + std::to_string(pattern);
        const bool vertices = pattern % 2 == 0;  // every second pattern: kicks at W's vertices
        const Outcome o = fly(true, group_entry, loss, delay, pattern, vertices);
        EXPECT_EQ(o.infeasible, 0) << what << "\n" << o.reasons;
        EXPECT_EQ(o.unclear_ticks, 0) << what;
        EXPECT_LE(o.max_excess, 1e-9) << what;
        min_gap = std::min(min_gap, o.min_gap);
        aborts += o.aborts;
        commits += o.commits;
        const Outcome ctl = fly(false, group_entry, loss, delay, pattern, vertices);
        if (ctl.infeasible > 0) ++control_failures;
        control_gap = std::min(control_gap, ctl.min_gap);
      }
  // (any tick, also between grid instants, where the rows' linear interpolation is not the path:
  // A11; without a radio this crossing came within 0.105 m on one pattern)
  std::printf("[commit] %lld commits, %lld aborts; closest two vehicles came (any tick): %.3f m\n",
              static_cast<long long>(commits), static_cast<long long>(aborts), min_gap);
  EXPECT_GT(commits, 0);
  EXPECT_GT(aborts, 0);  // the patterns did make the check refuse plans
  // the plans used as received (today's rule without the margin): solves become infeasible on some
  // patterns (measured: 13 of the 36 runs), and the vehicles come much closer
  EXPECT_GT(control_failures, 0);
  std::printf("[control] %d of 36 runs with an infeasible solve; closest (any tick): %.3f m\n",
              control_failures, control_gap);
}

// Relevance (robust_design.md §8.3): with no radio at all (every packet lost) a vehicle may only
// commit plans that no plan of any other vehicle can come near — the others' plans bounded by
// their current positions and one horizon of motion, its own by the plan's box. Four vehicles at
// the corners of a 20 m square (by its formula the first bound, d_safe + ρ_i + ρ_j ≈ 26 m here,
// counted every one of them relevant: no message, so no commit) fly towards the centre,
// committing while they are far apart, and stop, in their
// committed plans, where they could meet: the committed plans stay clear at every tick, no solve
// is infeasible, and every vehicle got somewhere. (A relevance bound without the horizon's motion
// lets them commit into each other: the invariant check below fails.)
TEST(RadioCommit, WithoutAnyRadioFarVehiclesStillMoveAndNeverMeet) {
  for (bool group_entry : {false, true})
    for (uint64_t pattern = 1; pattern <= 3; ++pattern) {
      const std::string what =
          "group entry " + std::to_string(group_entry) + " pattern " + std::to_string(pattern);
      const Outcome o = fly(true, group_entry, /*loss=*/1.0, /*max_delay=*/0, pattern,
                            /*vertex_kicks=*/pattern % 2 == 0, /*side=*/20.0, /*ticks=*/150);
      EXPECT_EQ(o.infeasible, 0) << what << "\n" << o.reasons;
      EXPECT_EQ(o.unclear_ticks, 0) << what;
      EXPECT_LE(o.max_excess, 1e-9) << what;
      EXPECT_GT(o.commits, 0) << what;
      EXPECT_GT(o.aborts, 0) << what;  // and they did stop where the others could be
      EXPECT_GE(o.least_moved_m, 2.0) << what;
      EXPECT_GE(o.min_gap, 0.5) << what;
      std::printf("[no radio] %s: %lld commits, %lld aborts, least moved %.2f m, closest %.2f m\n",
                  what.c_str(), static_cast<long long>(o.commits), static_cast<long long>(o.aborts),
                  o.least_moved_m, o.min_gap);
    }
}

// Relevance from the neighbours' states (robust_design.md §8.8): two vehicles hovering `gap`
// apart in parallel lanes, each its own group with a target 12 m ahead in its lane, every packet
// between them lost (a partition). By the speed bound each finds the other relevant — its plans
// could be anywhere within v_max-speed travel — so every check aborts and both wait for ever; by
// their states (at rest) neither can reach the other's plans within a horizon, so both fly. Either
// way the committed plans stay clear at every tick and no solve is infeasible.
Outcome fly_lanes(bool velocities, double gap, uint64_t pattern) {
  ControllerConfig k = testing::paper_config(2);
  k.groups = {testing::line_group("a", {0}, testing::vec2(12, 0), 2.0),
              testing::line_group("b", {1}, testing::vec2(12, gap), 2.0)};
  k.robust = true;
  k.disturbance = position_disturbance(2, 0.02);
  k.stale_plan_margin = false;
  k.plan_velocities = velocities;
  k.limits.workspace_lo_m = testing::vec2(-6, -6);
  k.limits.workspace_hi_m = testing::vec2(20, gap + 6);
  const std::vector<VehicleSpec> veh = testing::paper_vehicles(2);
  FormationController c(k, veh, {}, nullptr);
  testing::LinearFleet fleet(veh[0].model, k.tick_s,
                             {testing::state2(0, 0), testing::state2(0, gap)});
  fleet.w_bar = 0.02;
  fleet.vertex_kicks = pattern % 2 == 0;
  fleet.rng.seed(31 * pattern + 5);
  c.set_plan_channel([](int, int, int64_t) { return PlanDelivery{false, 0}; });
  return testing::run_commit(c, fleet, k, 120);
}

TEST(RadioCommit, TwoHoveringGroupsOutOfRangeMoveWithTheStatesAndWaitWithout) {
  const double gap = kLaneGap;
  for (uint64_t pattern = 1; pattern <= 4; ++pattern) {
    for (bool velocities : {true, false}) {
      const std::string what = std::string(velocities ? "states" : "speed bound") + " pattern " +
                               std::to_string(pattern);
      const Outcome o = fly_lanes(velocities, gap, pattern);
      EXPECT_EQ(o.infeasible, 0) << what << "\n" << o.reasons;
      EXPECT_EQ(o.unclear_ticks, 0) << what;
      EXPECT_LE(o.max_excess, 1e-9) << what;
      std::printf(
          "[lanes %.1f m] %s: %lld commits, %lld aborts, least moved %.2f m, closest %.2f m\n", gap,
          what.c_str(), static_cast<long long>(o.commits), static_cast<long long>(o.aborts),
          o.least_moved_m, o.min_gap);
      if (velocities) {
        EXPECT_GE(o.least_moved_m, 6.0) << what;  // both fly most of their 12 m
      } else {
        EXPECT_LE(o.least_moved_m, 0.5) << what;  // both wait in their boxes
        // (one commit: the first plan of the vehicle updating first, checked against the tick-0
        // plans known to all, acts at once)
        EXPECT_LE(o.commits, 1) << what;
      }
    }
  }
}

// An engaged pair's plans must stay within d_com of each other (A7), and a commit of either side
// is checked for range against the other's latest message. Two holes this closes, each measured
// on case 2 before it was: relevance by distance skipped that check for a wingman too far to
// matter for safety, and the leader's shifted plan broke the connectivity rows (loss 0.9, seed
// 33; 355 infeasible solves here without the rule); and a wingman engaged from an old message of
// its parent, whose current plan had never been checked for range against it, so the parent's
// candidate broke the rows it then switched on (d_com 4.2 m with a 6 m radio range; 461
// infeasible solves here without the rule). A leader and its wingman (a line, 2 m) fly 20 m,
// d_com 6 m, over heavy random loss; every second pattern the wingman starts out of range.
TEST(RadioCommit, AnEngagedPairIsCheckedForRangeAndEngagesOnTheParentsLatestPlan) {
  int infeasible = 0;
  std::string why;
  for (uint64_t pattern = 1; pattern <= 24; ++pattern) {
    const ControllerConfig k = robust_pair(testing::vec2(20, 0), 6.0);
    const std::vector<VehicleSpec> veh = testing::paper_vehicles(2);
    FormationController c(k, veh, {}, nullptr);
    // every second pattern the wingman starts out of range (9 m behind), so that the pair
    // engages during the lossy flight
    const double behind = pattern % 2 == 0 ? 2.0 : 9.0;
    testing::LinearFleet fleet(veh[0].model, k.tick_s,
                               {testing::state2(0, 0), testing::state2(-behind, 0)});
    fleet.w_bar = 0.02;
    fleet.vertex_kicks = pattern % 4 < 2;
    fleet.rng.seed(97 * pattern);
    std::mt19937_64 rng(pattern);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    const double loss = 0.5 + 0.02 * static_cast<double>(pattern);  // 0.52 … 0.98
    c.set_plan_channel([&](int, int, int64_t) {
      return PlanDelivery{U(rng) >= loss, static_cast<int64_t>(pattern % 3)};
    });
    const Outcome o = testing::run_commit(c, fleet, k, 200);
    infeasible += o.infeasible;
    if (why.empty() && !o.reasons.empty())
      why = "pattern " + std::to_string(pattern) + ": " + o.reasons;
    EXPECT_EQ(o.unclear_ticks, 0) << "pattern " << pattern;
    EXPECT_LE(o.max_excess, 1e-9) << "pattern " << pattern;
  }
  EXPECT_EQ(infeasible, 0) << why;
}

TEST(RadioCommit, EveryVehicleFallingBackAtOnceStaysClear) {
  Crossing s(true, false);
  s.c.set_plan_channel([](int, int, int64_t) { return PlanDelivery{true, 2}; });
  int fallbacks = 0;
  double min_gap = 1e9;
  for (int64_t k = 0; k < 120; ++k) {
    std::vector<VehicleMeasurement> meas = s.fleet.measure();
    // from tick 30 on every measurement is unusable: every vehicle falls back at its updates
    if (k >= 30)
      for (auto& mm : meas) mm.x(0) = std::nan("");
    const TickOutput out = s.c.on_tick(k, meas);
    fallbacks += testing::count_events(out.events, ControllerEventKind::fallback);
    for (const auto& [i, u] : out.new_commands) s.fleet.command[static_cast<size_t>(i)] = u;
    for (size_t i = 0; i < s.fleet.x.size(); ++i)
      s.fleet.x[i] =
          s.fleet.tick_model.A * s.fleet.x[i] + s.fleet.tick_model.B * s.fleet.command[i];
    for (size_t i = 0; i < 4; ++i)
      for (size_t j = i + 1; j < 4; ++j)
        min_gap =
            std::min(min_gap, (s.fleet.x[i].head(2) - s.fleet.x[j].head(2)).cwiseAbs().maxCoeff());
  }
  EXPECT_GE(fallbacks, 4 * 10);
  EXPECT_GE(min_gap, 0.5);
}

// Connectivity over a radio (robust_design.md A7, §8.2): a wingman starting out of range of its
// hovering leader (8 m, d_com 5 m) switches the pair on once it holds the leader's plans within
// range; the leader then holds only the wingman's message of tick 2 (every packet wingman ->
// leader is lost from tick 3 to 60), from when it was still far. Rows against that message make
// the leader's own shifted plan — the candidate — infeasible at every update (before the leader
// waited for a message the wingman sent since switching the pair on: 24 infeasible solves here,
// and in case 2 group 2's pair after the split at loss 0.5).
TEST(RadioCommit, APairComesIntoRangeWhileTheParentHoldsAnOldMessageOfTheWingman) {
  const ControllerConfig k = robust_pair(testing::vec2(0, 0), 5.0);  // the leader holds
  const std::vector<VehicleSpec> veh = testing::paper_vehicles(2);
  FormationController c(k, veh, {}, nullptr);
  testing::LinearFleet fleet(veh[0].model, k.tick_s,
                             {testing::state2(0, 0), testing::state2(0, -8)});
  c.set_plan_channel([](int sender, int, int64_t t) {
    return PlanDelivery{sender != 1 || t < 3 || t >= 60, 0};
  });
  int infeasible = 0;
  std::string why;
  double closest = 1e9;
  for (int64_t t = 0; t < 150; ++t) {
    const TickOutput out = fleet.step(c, t, k.update_sequence.updating_at(t, k.scheme));
    for (const auto& e : out.events)
      if (e.kind == ControllerEventKind::infeasible) {
        ++infeasible;
        if (why.empty()) why = "tick " + std::to_string(t) + ": " + e.detail;
      }
    closest = std::min(closest, (fleet.x[0].head(2) - fleet.x[1].head(2)).cwiseAbs().maxCoeff());
  }
  EXPECT_EQ(infeasible, 0) << why;
  EXPECT_LE(closest, 2.5);  // the wingman came within range (the pair was switched on)
  EXPECT_GE(closest, k.d_safe_m);
}

TEST(RadioCommit, APerfectChannelCommitsEveryPlanAtOnce) {
  Crossing s(true, false);
  s.c.set_plan_channel([](int, int, int64_t) { return PlanDelivery{true, 0}; });
  int solves = 0;
  for (int64_t k = 0; k < 60; ++k) {
    const TickOutput out = s.fleet.step(s.c, k, s.cfg.update_sequence.updating_at(k, s.cfg.scheme));
    solves += static_cast<int>(out.solves.size());
    for (const auto& e : out.events)
      EXPECT_NE(e.kind, ControllerEventKind::plan_aborted) << "tick " << k << ": " << e.detail;
  }
  EXPECT_EQ(s.c.radio_stats().commits, solves);
}

}  // namespace
}  // namespace skein::controller
