// The robust guarantee over a population (issue 10): case 3 on seeds 1-200, Bullet physics, FCL
// ground truth, the W of the file; and the same for case3_w1m.yaml, case 3 at the paper's
// w_bar = 1 m in the layout its tightening admits (0.6 s steps, a_max 10, wingman 5.5 m below).
// Robust: 0 infeasible solves, 0 FCL collisions, both targets reached on every seed. Nominal (the
// paper's, no hover ingredient): the fraction that collides, loses feasibility or misses a target
// is reported and must be > 0 (the paper's contrast). The 1000-seed campaigns are commands in
// docs/results.md. Label "slow" (a few minutes on 2 cores).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "tests/cosim/seed_sweep_support.h"

namespace fs = std::filesystem;
using skein::cosim::testing::latest_reach_s;
using skein::cosim::testing::sweep_seeds;

namespace {

// Robust clean on seeds 1..n of `file`, nominal not (the paper's contrast); prints the counts.
void expect_robust_clean_nominal_not(const fs::path& file, int n) {
  const auto robust = sweep_seeds(file, "robust", n);
  int r_bad = 0;
  for (const auto& r : robust) {
    EXPECT_EQ(r.infeasible, 0) << "robust seed " << r.seed;
    EXPECT_EQ(r.collisions, 0) << "robust seed " << r.seed;
    EXPECT_EQ(r.crashes, 0) << "robust seed " << r.seed;  // the solid world (the default)
    EXPECT_TRUE(r.targets) << "robust seed " << r.seed;
    if (r.infeasible || r.collisions || r.crashes || !r.targets) ++r_bad;
  }
  const double t1_max = latest_reach_s(robust, 0), t2_max = latest_reach_s(robust, 1);
  const auto nominal = sweep_seeds(file, "nominal", n);
  int n_bad = 0, n_coll = 0, n_inf = 0, n_crash = 0;
  for (const auto& r : nominal) {
    n_coll += r.collisions > 0;
    n_crash += r.crashes > 0;
    n_inf += r.infeasible > 0;
    n_bad += r.collisions > 0 || r.infeasible > 0 || !r.targets;
  }
  std::printf(
      "%s seeds 1-%d: robust %d not clean (latest targets %.3f s, %.3f s); nominal %d "
      "collide, %d crash, %d infeasible, %d not clean\n",
      file.filename().c_str(), n, r_bad, t1_max, t2_max, n_coll, n_crash, n_inf, n_bad);
  EXPECT_GT(n_bad, 0) << "the nominal controller was clean on every seed: no contrast";
}

TEST(Case3Sweep, RobustCleanOnSeeds1To200NominalIsNot) {
  expect_robust_clean_nominal_not(fs::path(SKEIN_SOURCE_DIR) / "scenarios" / "case3.yaml", 200);
}

TEST(Case3Sweep, PapersWBarOf1mRobustCleanOnSeeds1To200NominalIsNot) {
  expect_robust_clean_nominal_not(fs::path(SKEIN_SOURCE_DIR) / "scenarios" / "case3_w1m.yaml", 200);
}

}  // namespace
