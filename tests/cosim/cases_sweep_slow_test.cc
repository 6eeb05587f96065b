// Cases 1, 2, 4, 5 and 6 over a population of disturbance sequences (issue 10, "the robust
// guarantee"): seeds 1-200 of every file as committed, with the disturbances each file's header
// states (position kicks whose sequence the seed draws), Bullet physics and FCL ground truth.
// Every run of every variant tested here must have 0 FCL collisions, 0 infeasible solves and
// every success target reached. Case 4: its main variant (with_constraint, the spatial-horizon
// constraint (27)); its without_constraint variant is expected to collide and is only checked to
// still do so on some seeds (the contrast). Cases 2, 4 (with_constraint) and 5 run the robust
// controller; cases 1 and 6 the nominal one with the hover ingredient (their spacing admits no
// robust box): for those two the result is empirical, not a guarantee (docs/results.md, "Cases 1,
// 2, 4, 5, 6 over seeds"); case 6 also has a robust variant since 2026-12-24 (below). Label
// "slow"; 0.5-2 minutes per case on 2 (shared) threads.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/cosim/seed_sweep_support.h"

namespace fs = std::filesystem;
using skein::cosim::testing::latest_reach_s;
using skein::cosim::testing::SeedResult;
using skein::cosim::testing::sweep_seeds;

namespace {

constexpr int kSeeds = 200;

fs::path scenario(const char* name) { return fs::path(SKEIN_SOURCE_DIR) / "scenarios" / name; }

// 0 collisions, 0 infeasible solves, every target on every seed; prints the latest reach times.
void expect_clean(const char* file, const std::string& variant, int seeds = kSeeds) {
  const std::vector<SeedResult> runs = sweep_seeds(scenario(file), variant, seeds);
  int bad = 0;
  for (const auto& r : runs) {
    EXPECT_EQ(r.collisions, 0) << file << " " << variant << " seed " << r.seed;
    EXPECT_EQ(r.infeasible, 0) << file << " " << variant << " seed " << r.seed;
    EXPECT_TRUE(r.targets) << file << " " << variant << " seed " << r.seed;
    bad += r.collisions > 0 || r.infeasible > 0 || !r.targets;
  }
  std::printf("%s%s%s seeds 1-%d: %d not clean; latest reach", file, variant.empty() ? "" : " ",
              variant.c_str(), seeds, bad);
  const size_t targets = runs.empty() ? 0 : runs.front().reached_s.size();
  for (size_t k = 0; k < targets; ++k) std::printf(" %.3f s", latest_reach_s(runs, k));
  std::printf("\n");
}

TEST(CasesSweep, Case1CleanOnSeeds1To200) { expect_clean("case1.yaml", ""); }

TEST(CasesSweep, Case2CleanOnSeeds1To200) { expect_clean("case2.yaml", ""); }

TEST(CasesSweep, Case4WithSpatialHorizonCleanOnSeeds1To200) {
  expect_clean("case4.yaml", "with_constraint");
  // the contrast: the paper's controller without (27) flies through the pillar
  const auto without = sweep_seeds(scenario("case4.yaml"), "without_constraint", kSeeds);
  int collided = 0;
  for (const auto& r : without) collided += r.collisions > 0;
  std::printf("case4.yaml without_constraint seeds 1-%d: %d collide\n", kSeeds, collided);
  EXPECT_GT(collided, 0) << "without (27) no seed collided: no contrast";
}

TEST(CasesSweep, Case5BothSchemesCleanOnSeeds1To200) {
  expect_clean("case5.yaml", "multiplexed");
  expect_clean("case5.yaml", "simultaneous");
}

TEST(CasesSweep, Case6CleanOnSeeds1To200) { expect_clean("case6.yaml", ""); }

// Case 6 robust in 3D at its 1.5 m V (variant robust_tube: the lag state, the tube, w̄ 0.085 m,
// robust_design.md §9.8): a guarantee, not an empirical result; seeds 1-100 here, 1-500 in
// docs/results.md "Case 6 in 3D, robust".
TEST(CasesSweep, Case6RobustInThreeDCleanOnSeeds1To100) {
  expect_clean("case6.yaml", "robust_tube", 100);
}

// The L-prism (its convex hull) in case 2's hexagon place, unrotated and turned 1.6 rad,
// seeds 1-60 each: clean and every target reached — at yaw 0 only because a wingman at rest with
// its slot hidden follows its cost-to-go (controller.cost_to_go.wingmen; without it the leader
// missed target 1 on all 60: docs/results.md "Case 2 with the L-prism").
TEST(CasesSweep, Case2WithTheLPrismCleanAndLiveOnSeeds1To60) {
  const std::string mesh =
      (fs::path(SKEIN_SOURCE_DIR) / "tools/hostile_inputs/cases/l_prism.obj").string();
  for (const char* yaw : {"[0, 0, 0]", "[0, 0, 1.6]"}) {
    const auto runs = sweep_seeds(scenario("case2.yaml"), "", 60,
                                  {"obstacles.0.mesh=" + mesh, "obstacles.0.scale=[4, 4, 1]",
                                   std::string("obstacles.0.rpy_rad=") + yaw});
    int bad = 0;
    for (const auto& r : runs) {
      EXPECT_EQ(r.collisions, 0) << "yaw " << yaw << " seed " << r.seed;
      EXPECT_EQ(r.crashes, 0) << "yaw " << yaw << " seed " << r.seed;
      EXPECT_EQ(r.infeasible, 0) << "yaw " << yaw << " seed " << r.seed;
      EXPECT_TRUE(r.targets) << "yaw " << yaw << " seed " << r.seed;
      bad += r.collisions > 0 || r.crashes > 0 || r.infeasible > 0 || !r.targets;
    }
    std::printf(
        "case2 with the L-prism, rpy %s, seeds 1-60: %d not clean; latest reach %.3f s, "
        "%.3f s\n",
        yaw, bad, latest_reach_s(runs, 0), latest_reach_s(runs, 1));
  }
}

}  // namespace
