// FormationController::mark_lost and TaskManager::remove_vehicle (issue 13: a crashed vehicle is
// out of the mission): never solved again, plan dropped, no neighbour uses it, its group flies on
// without it (slots kept, a lost leader replaced by the first remaining member).
#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>

#include "controller/task_manager.h"
#include "tests/controller/scripted_harness.h"

namespace skein::controller {
namespace {

using testing::count_events;
using testing::line_group;
using testing::LinearFleet;
using testing::paper_config;
using testing::paper_vehicles;
using testing::state2;
using testing::vec2;

bool near(const Eigen::VectorXd& a, const Eigen::VectorXd& b, double tol = 1e-12) {
  return a.size() == b.size() && (a - b).cwiseAbs().maxCoeff() <= tol;
}

// --- the rule, on the task manager alone -----------------------------------------------------

// A line of four is a chain 0 ← 1 ← 2 ← 3 with slots (0, −3 k).
TEST(RemoveVehicle, AWingmansChildFollowsItsNearestRemainingAncestorInTheSameSlot) {
  TaskManager tm({line_group("g", {0, 1, 2, 3}, vec2(10, 0), 3.0)}, {}, 2, 4);
  ASSERT_EQ(tm.tree_of(2).parent_of(2), 1);
  EXPECT_TRUE(tm.remove_vehicle(1));
  EXPECT_TRUE(tm.is_removed(1));
  ASSERT_EQ(tm.formation().size(), 1u);
  const FormationTree& t = tm.formation()[0];
  EXPECT_EQ(t.leader, 0);
  EXPECT_EQ(t.members, (std::vector<int>{0, 2, 3}));
  EXPECT_FALSE(t.contains(1));
  EXPECT_EQ(t.parent_of(2), 0);
  EXPECT_TRUE(near(t.separation_of(2), vec2(0, -6)));
  EXPECT_EQ(t.parent_of(3), 2);
  EXPECT_TRUE(near(t.separation_of(3), vec2(0, -3)));
  // every remaining slot is where it was
  EXPECT_TRUE(near(t.offset_from_leader(2), vec2(0, -6)));
  EXPECT_TRUE(near(t.offset_from_leader(3), vec2(0, -9)));
  EXPECT_THROW(tm.tree_of(1), std::out_of_range);
  EXPECT_FALSE(tm.remove_vehicle(1));  // already removed
  EXPECT_THROW(tm.remove_vehicle(4), std::out_of_range);
}

TEST(RemoveVehicle, ALostLeaderIsReplacedByTheFirstRemainingMemberSlotsKept) {
  // a V: 1 left, 2 right of the leader, 3 behind 1, 4 behind 2 (two chained arms)
  GroupSpec g = line_group("v", {0, 1, 2, 3, 4}, vec2(20, 0), 2.0);
  g.formation.shape = FormationShape::v;
  TaskManager tm({g}, {}, 2, 5);
  const FormationTree full = tm.formation()[0];
  tm.remove_vehicle(0);
  const FormationTree& t = tm.formation()[0];
  EXPECT_EQ(t.leader, 1);
  EXPECT_TRUE(near(t.target_m, vec2(20, 0)));  // the group's target
  EXPECT_EQ(t.members.front(), 1);
  for (int v : {2, 3, 4})  // slots relative to the new leader = the old slots' differences
    EXPECT_TRUE(near(t.offset_from_leader(v),
                     full.offset_from_leader(v) - full.offset_from_leader(1), 1e-12))
        << v;
  EXPECT_EQ(t.parent_of(3), 1);  // 3 followed 1 before, still does
  EXPECT_EQ(t.parent_of(2), 1);  // 2 followed the lost leader: now the new one
  EXPECT_EQ(t.parent_of(4), 2);
  // then the new leader too: 2 (the next in member order) leads
  tm.remove_vehicle(1);
  const FormationTree& u = tm.formation()[0];
  EXPECT_EQ(u.leader, 2);
  EXPECT_TRUE(
      near(u.offset_from_leader(3), full.offset_from_leader(3) - full.offset_from_leader(2)));
  EXPECT_TRUE(
      near(u.offset_from_leader(4), full.offset_from_leader(4) - full.offset_from_leader(2)));
}

TEST(RemoveVehicle, AGroupWithNobodyLeftIsGoneAndTheTimelineStillApplies) {
  // split at tick 10 into {0, 1} and {2, 3}; 2 and then 3 lost before it
  std::vector<GroupSpec> groups = {line_group("all", {0, 1, 2, 3}, vec2(10, 0), 2.0)};
  TaskEvent e;
  e.tick = 10;
  e.kind = TaskKind::split;
  e.group = "all";
  e.new_groups = {line_group("a", {0, 1}, vec2(20, 0), 2.0),
                  line_group("b", {2, 3}, vec2(20, -10), 2.0)};
  TaskManager tm(groups, {e}, 2, 4);
  tm.remove_vehicle(2);
  bool changed = false;
  UpdateSequence seq;
  const auto done = tm.apply(10, &changed, &seq);
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].find("rejected"), std::string::npos) << done[0];
  ASSERT_EQ(tm.formation().size(), 2u);
  EXPECT_EQ(tm.tree_of(3).leader, 3);  // b's leader was lost: 3 leads b
  EXPECT_TRUE(near(tm.tree_of(3).target_m, vec2(20, -10)));
  tm.remove_vehicle(3);
  ASSERT_EQ(tm.formation().size(), 1u);
  EXPECT_EQ(tm.formation()[0].group, "a");
}

// --- the controller ----------------------------------------------------------------------------

int solves_of(const TickOutput& out, int v) {
  return static_cast<int>(std::count_if(out.solves.begin(), out.solves.end(),
                                        [v](const SolveRecord& s) { return s.vehicle == v; }));
}
bool commanded(const TickOutput& out, int v) {
  return std::any_of(out.new_commands.begin(), out.new_commands.end(),
                     [v](const auto& c) { return c.first == v; });
}

TEST(MarkLost, ALostWingmanIsNeverSolvedItsPlanIsDroppedAndNobodyUsesIt) {
  ControllerConfig cfg = paper_config(3);
  cfg.groups = {line_group("g", {0, 1, 2}, vec2(12, 0), 3.0)};
  auto veh = paper_vehicles(3);
  FormationController c(cfg, veh, {}, nullptr);
  LinearFleet fleet(veh[0].model, cfg.tick_s, {state2(0, 0), state2(0, -3), state2(0, -6)});
  for (int64_t k = 0; k < 9; ++k) fleet.step(c, k, {});
  ASSERT_FALSE(c.plans()[1].empty());
  ASSERT_FALSE(c.is_lost(1));
  c.mark_lost(1);
  EXPECT_TRUE(c.is_lost(1));
  EXPECT_TRUE(c.plans()[1].empty());
  EXPECT_TRUE(c.neighbours()[1].empty());
  int lost_events = 0;
  for (int64_t k = 9; k < 80; ++k) {
    TickOutput out = fleet.step(c, k, {});
    EXPECT_EQ(solves_of(out, 1), 0) << k;
    EXPECT_FALSE(commanded(out, 1)) << k;
    for (const auto& e : out.events)
      if (e.kind == ControllerEventKind::vehicle_lost) {
        ++lost_events;
        EXPECT_EQ(e.vehicle, 1);
        EXPECT_EQ(e.tick, 9);  // reported at the next tick
        EXPECT_NE(e.detail.find("'wingman1' lost"), std::string::npos) << e.detail;
      }
    for (int i : {0, 2}) {  // neighbours() is of each vehicle's latest solve
      if (solves_of(out, i) == 0) continue;
      const auto& nb = c.neighbours()[static_cast<size_t>(i)];
      EXPECT_EQ(std::find(nb.begin(), nb.end(), 1), nb.end()) << "vehicle " << i << " tick " << k;
      if (i == 2) {
        EXPECT_FALSE(nb.empty());  // it still has its parent, the leader
      }
    }
    EXPECT_TRUE(c.plans()[1].empty());
  }
  EXPECT_EQ(lost_events, 1);
  // the other two finish the mission, wingman 2 in its old slot 6 m right of the leader
  const auto& p = fleet.trajectory.back();
  EXPECT_LT((p[0] - vec2(12, 0)).norm(), 0.3);
  EXPECT_LT((p[2] - vec2(12, -6)).norm(), 0.3);
  ASSERT_EQ(c.formation().size(), 1u);
  EXPECT_EQ(c.formation()[0].parent_of(2), 0);
}

TEST(MarkLost, ALostLeadersGroupIsLedToItsTargetByTheNextMember) {
  ControllerConfig cfg = paper_config(3);
  cfg.groups = {line_group("g", {0, 1, 2}, vec2(12, 0), 3.0)};
  auto veh = paper_vehicles(3);
  FormationController c(cfg, veh, {}, nullptr);
  LinearFleet fleet(veh[0].model, cfg.tick_s, {state2(0, 0), state2(0, -3), state2(0, -6)});
  for (int64_t k = 0; k < 5; ++k) fleet.step(c, k, {});
  c.mark_lost(0);
  std::string detail;
  for (int64_t k = 5; k < 90; ++k) {
    TickOutput out = fleet.step(c, k, {});
    EXPECT_EQ(solves_of(out, 0), 0);
    for (const auto& e : out.events)
      if (e.kind == ControllerEventKind::vehicle_lost) detail = e.detail;
  }
  EXPECT_NE(detail.find("'wingman1' leads it"), std::string::npos) << detail;
  ASSERT_EQ(c.formation().size(), 1u);
  EXPECT_EQ(c.formation()[0].leader, 1);
  const auto& p = fleet.trajectory.back();
  EXPECT_LT((p[1] - vec2(12, 0)).norm(), 0.3);   // the new leader at the group's target
  EXPECT_LT((p[2] - vec2(12, -3)).norm(), 0.3);  // 2 keeps its slot relative to it
}

TEST(MarkLost, CentralizedAndDirectSchemesFlyWithoutTheLostVehicle) {
  for (Scheme scheme : {Scheme::centralized, Scheme::direct}) {
    SCOPED_TRACE(to_string(scheme));
    ControllerConfig cfg = paper_config(3);
    cfg.scheme = scheme;
    cfg.groups = {line_group("g", {0, 1, 2}, vec2(12, 0), 3.0)};
    auto veh = paper_vehicles(3);
    FormationController c(cfg, veh, {}, nullptr);
    LinearFleet fleet(veh[0].model, cfg.tick_s, {state2(0, 0), state2(0, -3), state2(0, -6)});
    for (int64_t k = 0; k < 6; ++k) fleet.step(c, k, {});
    c.mark_lost(2);
    for (int64_t k = 6; k < 80; ++k) {
      TickOutput out = fleet.step(c, k, {});
      EXPECT_FALSE(commanded(out, 2)) << k;
      for (const auto& s : out.solves) EXPECT_TRUE(solver::has_solution(s.status)) << k;
      EXPECT_EQ(count_events(out.events, ControllerEventKind::infeasible), 0) << k;
    }
    const auto& p = fleet.trajectory.back();
    EXPECT_LT((p[0] - vec2(12, 0)).norm(), 0.3);
    EXPECT_LT((p[1] - vec2(12, -3)).norm(), 0.3);
  }
}

TEST(MarkLost, TheLastOfAGroupLeavesTheOthersAloneAndABadIndexIsRefused) {
  ControllerConfig cfg = paper_config(3);
  cfg.groups = {line_group("pair", {0, 1}, vec2(12, 0), 3.0),
                line_group("solo", {2}, vec2(12, -10), 3.0)};
  auto veh = paper_vehicles(3);
  FormationController c(cfg, veh, {}, nullptr);
  LinearFleet fleet(veh[0].model, cfg.tick_s, {state2(0, 0), state2(0, -3), state2(0, -10)});
  fleet.step(c, 0, {});
  c.mark_lost(2);
  c.mark_lost(2);  // again: nothing more
  TickOutput out = fleet.step(c, 1, {});
  EXPECT_EQ(count_events(out.events, ControllerEventKind::vehicle_lost), 1);
  ASSERT_EQ(c.formation().size(), 1u);
  EXPECT_EQ(c.formation()[0].group, "pair");
  EXPECT_THROW(c.mark_lost(3), std::out_of_range);
  EXPECT_THROW(c.mark_lost(-1), std::out_of_range);
  EXPECT_FALSE(c.is_lost(0));
  EXPECT_FALSE(c.is_lost(7));
  // every vehicle lost: the ticks go on, with nothing to solve
  c.mark_lost(0);
  c.mark_lost(1);
  for (int64_t k = 2; k < 6; ++k) {
    TickOutput o = fleet.step(c, k, {});
    EXPECT_TRUE(o.solves.empty());
    EXPECT_TRUE(o.new_commands.empty());
  }
  EXPECT_TRUE(c.formation().empty());
  EXPECT_EQ(c.robustness().size(), 3u);  // reports, and does not throw, for lost vehicles
}

}  // namespace
}  // namespace skein::controller
