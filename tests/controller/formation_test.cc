// Formation shapes, the formation tree, the neighbour graph and the task manager (P4, P12).
#include <gtest/gtest.h>

#include "controller/formation_tree.h"
#include "controller/neighbours.h"
#include "controller/task_manager.h"

namespace skein::controller {
namespace {

Eigen::VectorXd v2(double a, double b) { return Eigen::Vector2d(a, b); }

GroupSpec group(std::string name, std::vector<int> members, FormationShape shape, double s = 1.0) {
  GroupSpec g;
  g.name = std::move(name);
  g.members = std::move(members);
  g.target_m = v2(10, 0);
  g.formation.shape = shape;
  g.formation.spacing_m = s;
  return g;
}

TEST(Formation, NamedShapesGiveTheDocumentedSeparations) {
  FormationTree line = build_formation_tree(group("g", {0, 1, 2}, FormationShape::line, 3.0), 2, 3);
  EXPECT_EQ(line.parent, (std::vector<int>{-1, 0, 1}));
  EXPECT_TRUE(line.separation_of(1).isApprox(v2(0, -3)));  // Case 5: (0,−3), (0,−6)
  FormationTree col =
      build_formation_tree(group("g", {0, 1, 2}, FormationShape::column, 2.0), 2, 3);
  EXPECT_TRUE(col.separation_of(2).isApprox(v2(-2, 0)));
  FormationTree V = build_formation_tree(group("g", {0, 1, 2, 3, 4}, FormationShape::v, 1.0), 2, 5);
  EXPECT_EQ(V.parent, (std::vector<int>{-1, 0, 0, 1, 2}));
  EXPECT_TRUE(V.separation_of(1).isApprox(v2(-1, 1)));
  EXPECT_TRUE(V.separation_of(2).isApprox(v2(-1, -1)));
  FormationTree W =
      build_formation_tree(group("g", {0, 1, 2, 3, 4}, FormationShape::wedge, 1.0), 2, 5);
  EXPECT_EQ(W.parent, (std::vector<int>{-1, 0, 0, 0, 0}));
  EXPECT_TRUE(W.separation_of(3).isApprox(v2(-2, 2)));
  // heading rotates the shape: flying +y, "right" is +x
  GroupSpec h = group("g", {0, 1}, FormationShape::line, 1.0);
  h.formation.heading_rad = M_PI / 2;
  EXPECT_TRUE(build_formation_tree(h, 2, 2).separation_of(1).isApprox(v2(1, 0), 1e-12));
}

TEST(Formation, CutOffWingmanIsRefused) {
  GroupSpec g = group("g", {0, 1, 2}, FormationShape::custom);
  g.formation.parents = {0, 2};  // 2's parent is 2 itself
  g.formation.separations_m = {v2(0, -1), v2(0, -1)};
  EXPECT_THROW(build_formation_tree(g, 2, 3), std::invalid_argument);
  g.formation.parents = {2, 1};  // 1 ↔ 2, neither reaches 0
  try {
    build_formation_tree(g, 2, 3);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("formation.parents = wingman 1: has no path to leader 0"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(build_formation({group("a", {0, 1}, FormationShape::line)}, 2, 3),
               std::invalid_argument);  // 2 in no group
}

TEST(Neighbours, TwoClosestVisibleWithinRange) {
  std::vector<Eigen::VectorXd> p = {v2(0, 0), v2(1, 0), v2(0, 2), v2(0.5, 0.5), v2(20, 0)};
  EXPECT_EQ(closest_visible_neighbours(0, p, 10.0, 2, nullptr), (std::vector<int>{3, 1}));
  // vehicle 3 hidden behind an obstacle: the next closest takes its place
  auto los = [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return !((a - v2(0, 0)).norm() < 1e-9 && (b - v2(0.5, 0.5)).norm() < 1e-9);
  };
  EXPECT_EQ(closest_visible_neighbours(0, p, 10.0, 2, los), (std::vector<int>{1, 2}));
  EXPECT_TRUE(closest_visible_neighbours(4, p, 10.0, 2, nullptr).empty());  // out of d_com
}

TEST(TaskManager, TimelineSplitsMergesAndRetargets) {
  std::vector<GroupSpec> groups = {group("all", {0, 1, 2, 3, 4}, FormationShape::v, 1.0)};
  std::vector<TaskEvent> tl(4);
  tl[0].tick = ticks_from_seconds(1.3, 0.1, "t0");
  tl[0].kind = TaskKind::set_target;
  tl[0].group = "all";
  tl[0].target_m = v2(15, 0);
  tl[1].tick = 50;
  tl[1].kind = TaskKind::split;
  tl[1].group = "all";
  tl[1].new_groups = {group("g1", {0, 1, 2}, FormationShape::line),
                      group("g2", {3, 4}, FormationShape::line)};
  tl[1].new_groups[1].target_m = v2(50, -15);
  tl[2].tick = 80;
  tl[2].kind = TaskKind::merge;
  tl[2].merge_groups = {"g1", "g2"};
  tl[2].new_groups = {group("all2", {0, 1, 2, 3, 4}, FormationShape::column)};
  tl[3].tick = 80;
  tl[3].kind = TaskKind::set_sequence;
  tl[3].update_sequence = UpdateSequence({{0}, {1, 2}, {3, 4}}, 5);
  EXPECT_EQ(tl[0].tick, 13);
  TaskManager tm(groups, tl, 2, 5);
  bool changed = false;
  UpdateSequence seq;
  EXPECT_TRUE(tm.apply(12, &changed, &seq).empty());
  EXPECT_EQ(tm.apply(13, &changed, &seq).size(), 1u);
  EXPECT_TRUE(tm.tree_of(4).target_m.isApprox(v2(15, 0)));
  tm.apply(50, &changed, &seq);
  EXPECT_EQ(tm.formation().size(), 2u);
  EXPECT_TRUE(tm.is_leader(3));
  EXPECT_TRUE(tm.tree_of(4).target_m.isApprox(v2(50, -15)));
  EXPECT_EQ(tm.tree_of(4).parent_of(4), 3);
  tm.apply(80, &changed, &seq);
  EXPECT_TRUE(changed);
  EXPECT_EQ(seq.period(), 3);
  EXPECT_EQ(tm.formation().size(), 1u);
  EXPECT_EQ(tm.tree_of(3).parent_of(3), 2);
}

TEST(TaskManager, BadTimelineIsRefusedUpFront) {
  std::vector<GroupSpec> groups = {group("all", {0, 1, 2}, FormationShape::line)};
  TaskEvent e;
  e.tick = 5;
  e.kind = TaskKind::split;
  e.group = "all";
  e.new_groups = {group("a", {0, 1}, FormationShape::line)};  // loses vehicle 2
  try {
    TaskManager tm(groups, {e}, 2, 3);
    FAIL();
  } catch (const std::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find("timeline[0]"), std::string::npos) << ex.what();
  }
  EXPECT_THROW(ticks_from_seconds(1.25, 0.1, "time"), std::invalid_argument);
}

}  // namespace
}  // namespace skein::controller
