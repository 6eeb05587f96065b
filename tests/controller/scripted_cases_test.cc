// Scripted runs shaped like the paper's cases 2, 4 and 6 (linear model, no physics).
#include <gtest/gtest.h>

#include <cstdio>

#include "tests/controller/scripted_harness.h"

namespace skein::controller {
namespace {

using testing::count_events;
using testing::line_group;
using testing::LinearFleet;
using testing::paper_config;
using testing::paper_vehicles;
using testing::polygon_signed_distance;
using testing::square;
using testing::state2;
using testing::vec2;

// Case-4-like, through the whole controller: a small pop-up square (diagonal 1.13 m) on the
// leader's straight path at 5 m/s, detection range 5 m. Detected once; with the spatial-horizon
// constraint no point of the flown trajectory (sampled 10× per tick) comes inside. (Whether the
// run *without* it goes through depends on where the 1.5 m samples fall: here the point
// disjunctions already push the samples round it; the step-crossing itself is shown at the MPC
// level, Mpc.SpatialHorizonStopsShortOfASmallObstacle.)
struct PopupRun {
  double min_clearance = 1e9;
  int detected = 0, infeasible = 0, relaxed = 0;
  Eigen::VectorXd final_p;
};
PopupRun run_popup(bool constraint) {
  ControllerConfig cfg = paper_config(1);
  cfg.popup_constraint = constraint;
  cfg.limits.a_max_mps2 = 20.0;
  GroupSpec g;
  g.name = "solo";
  g.members = {0};
  g.target_m = vec2(20, 0.0);
  cfg.groups = {g};
  auto veh = paper_vehicles(1, 0.25);
  veh[0].detection_range_m = 5.0;
  const auto sq = square({8.0, 0.0}, 0.8);
  FormationController c(cfg, veh, {testing::polygon_obstacle("small", sq, /*known=*/false)},
                        nullptr);
  LinearFleet fleet(veh[0].model, cfg.tick_s, {state2(0, 0, 5, 0)});
  PopupRun r;
  for (int64_t k = 0; k < 100; ++k) {
    TickOutput out = fleet.step(c, k, {});
    r.detected += count_events(out.events, ControllerEventKind::popup_detected);
    r.infeasible += count_events(out.events, ControllerEventKind::infeasible);
    r.relaxed += count_events(out.events, ControllerEventKind::popup_relaxed);
  }
  // the flown path, densely: every tick plus 10 sub-steps (the linear model between ticks)
  for (size_t k = 0; k + 1 < fleet.trajectory.size(); ++k)
    for (int s = 0; s <= 10; ++s) {
      const Eigen::Vector2d p =
          fleet.trajectory[k][0].head<2>() +
          (fleet.trajectory[k + 1][0].head<2>() - fleet.trajectory[k][0].head<2>()) * (s / 10.0);
      r.min_clearance = std::min(r.min_clearance, polygon_signed_distance(sq, p));
    }
  r.final_p = fleet.trajectory.back()[0];
  return r;
}

TEST(ScriptedCases, PopupObstacleSpatialHorizon) {
  PopupRun without = run_popup(false);
  PopupRun with = run_popup(true);
  std::printf(
      "pop-up square: min clearance %.3f m without the spatial horizon, %.3f m with (detected "
      "%d/%d, "
      "infeasible %d/%d)\n",
      without.min_clearance, with.min_clearance, without.detected, with.detected,
      without.infeasible, with.infeasible);
  EXPECT_EQ(with.detected, 1);
  EXPECT_EQ(without.detected, 1);
  EXPECT_GT(with.min_clearance, 0.0);  // never inside
  EXPECT_LE(with.infeasible, 2);  // braking to H* can fail once near the obstacle (docs/mpc.md)
  std::printf("  (spatial horizon relaxed to inter-sample in %d solves)\n", with.relaxed);
  EXPECT_LT((with.final_p - vec2(20, 0.0)).norm(), 0.5);
}

// Case-2-like: five vehicles in a V to (15, 0), then split into {0,1,2} → (40, 0) and {3,4} → (40,
// −12).
TEST(ScriptedCases, SplitIntoTwoGroups) {
  ControllerConfig cfg = paper_config(5);
  cfg.inter_sample = true;
  GroupSpec all;
  all.name = "all";
  all.members = {0, 1, 2, 3, 4};
  all.target_m = vec2(15, 0);
  all.formation.shape = FormationShape::v;
  all.formation.spacing_m = 1.5;
  cfg.groups = {all};
  TaskEvent split;
  split.tick = 60;
  split.kind = TaskKind::split;
  split.group = "all";
  // after the split each group keeps its side (no wingman crosses another's path: see docs/mpc.md
  // on crossing wingmen): g1 = leader + the left arm, g2 = the right arm
  GroupSpec g1 = all, g2 = all;
  g1.name = "g1";
  g1.members = {0, 1, 3};
  g1.formation.shape = FormationShape::custom;
  g1.formation.parents = {0, 1};
  g1.formation.separations_m = {vec2(0, 1.5), vec2(0, 1.5)};
  g1.target_m = vec2(35, 0);
  g2.name = "g2";
  g2.members = {2, 4};
  g2.target_m = vec2(35, -12);
  g2.formation.shape = FormationShape::line;
  split.new_groups = {g1, g2};
  cfg.timeline = {split};
  auto veh = paper_vehicles(5);
  FormationController c(cfg, veh, {testing::polygon_obstacle("block", square({24, -6}, 3.0))},
                        nullptr);
  LinearFleet fleet(veh[0].model, cfg.tick_s,
                    {state2(0, 0), state2(0, 1.5), state2(0, -1.5), state2(0, 3), state2(0, -3)});
  int infeasible = 0, tasks = 0;
  double min_pair = 1e9;
  for (int64_t k = 0; k < 400; ++k) {
    TickOutput out = fleet.step(c, k, {});
    infeasible += count_events(out.events, ControllerEventKind::infeasible);
    tasks += count_events(out.events, ControllerEventKind::task);
    const auto& pos = fleet.trajectory.back();
    for (int i = 0; i < 5; ++i)
      for (int j = i + 1; j < 5; ++j)
        min_pair = std::min(
            min_pair,
            (pos[static_cast<size_t>(i)] - pos[static_cast<size_t>(j)]).cwiseAbs().maxCoeff());
  }
  const auto& last = fleet.trajectory.back();
  std::printf(
      "split: %d infeasible, min pair inf-distance %.3f m, leaders at (%.2f %.2f) and (%.2f "
      "%.2f)\n",
      infeasible, min_pair, last[0](0), last[0](1), last[2](0), last[2](1));
  EXPECT_EQ(tasks, 1);
  EXPECT_EQ(c.formation().size(), 2u);
  EXPECT_EQ(infeasible, 0);
  EXPECT_GE(min_pair, cfg.d_safe_m - 0.05);
  EXPECT_LT((last[0] - vec2(35, 0)).norm(), 0.5);
  EXPECT_LT((last[2] - vec2(35, -12)).norm(), 0.5);
}

// Case-6-like: the same code in 3D, a box obstacle in the way.
TEST(ScriptedCases, ThreeDimensionalFormation) {
  ControllerConfig cfg = paper_config(3);
  cfg.dims = 3;
  cfg.limits.workspace_lo_m = Eigen::Vector3d(-10, -10, 0);
  cfg.limits.workspace_hi_m = Eigen::Vector3d(30, 10, 15);
  cfg.groups = {line_group("g", {0, 1, 2}, Eigen::Vector3d(20, 0, 8), 1.5)};
  auto veh = paper_vehicles(3);
  for (auto& v : veh) v.model.dims = 3;
  ObstacleSpec box;
  box.name = "box";
  box.A.resize(6, 3);
  box.A << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  box.b.resize(6);
  box.b << 12, -8, 2, 2, 9, -3;  // x ∈ [8, 12], y ∈ [−2, 2], z ∈ [3, 9]
  FormationController c(cfg, veh, {box}, nullptr);
  auto s3 = [](double x, double y, double z) {
    Eigen::VectorXd s = Eigen::VectorXd::Zero(6);
    s.head(3) = Eigen::Vector3d(x, y, z);
    return s;
  };
  LinearFleet fleet(veh[0].model, cfg.tick_s, {s3(0, 0, 5), s3(0, -1.5, 5), s3(0, -3, 5)});
  int infeasible = 0;
  double min_clear = 1e9;
  for (int64_t k = 0; k < 300; ++k) {
    TickOutput out = fleet.step(c, k, {});
    infeasible += count_events(out.events, ControllerEventKind::infeasible);
    for (const auto& p : fleet.trajectory.back())
      min_clear = std::min(min_clear, (box.A * p - box.b).maxCoeff());
  }
  const auto& last = fleet.trajectory.back();
  std::printf(
      "3D: %d infeasible, min face distance to the box %.3f m, leader at (%.2f %.2f %.2f)\n",
      infeasible, min_clear, last[0](0), last[0](1), last[0](2));
  EXPECT_EQ(infeasible, 0);
  EXPECT_GT(min_clear, 0.0);
  EXPECT_LT((last[0] - Eigen::Vector3d(20, 0, 8)).norm(), 0.5);
}

}  // namespace
}  // namespace skein::controller
