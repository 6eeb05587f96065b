// The robust guarantee over a population (issue 10): case 3 on seeds 1-200, Bullet physics, FCL
// ground truth, the W of the file. Robust: 0 infeasible solves, 0 FCL collisions, both targets
// reached on every seed. Nominal (the paper's, no hover ingredient): the fraction that collides,
// loses feasibility or misses a target is reported and must be > 0 (the paper's contrast). The
// 1000-seed campaigns are commands in docs/results.md. Label "slow" (a few minutes on 2 cores).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "cosim/cosim.h"
#include "cosim/scenario.h"

namespace fs = std::filesystem;
using namespace skein::cosim;

namespace {

const fs::path kRepo = SKEIN_SOURCE_DIR;

struct SeedResult {
  int seed = 0;
  long long infeasible = 0, collisions = 0, crashes = 0;
  bool targets = false;
  double t1 = -1.0, t2 = -1.0;
};

// Runs seeds [1, n] of one variant on up to 2 threads (independent simulations; the result of
// each does not depend on the threads).
std::vector<SeedResult> sweep(const std::string& variant, int n) {
  std::vector<SeedResult> out(static_cast<size_t>(n));
  std::atomic<int> next{1};
  auto work = [&] {
    for (int seed = next++; seed <= n; seed = next++) {
      LoadOptions lo;
      lo.variant = variant;
      lo.seed = static_cast<uint64_t>(seed);
      Scenario s = load_scenario(kRepo / "scenarios" / "case3.yaml", lo);
      CoSimulation sim(s);
      RunMetrics m = sim.run();
      SeedResult r;
      r.seed = seed;
      r.infeasible = m.infeasible_solves;
      r.collisions = m.collisions;
      r.crashes = static_cast<long long>(m.crashes.size());
      r.targets = m.all_targets_reached;
      if (m.targets.size() == 2) {
        r.t1 = m.targets[0].reached_s.value_or(-1.0);
        r.t2 = m.targets[1].reached_s.value_or(-1.0);
      }
      out[static_cast<size_t>(seed - 1)] = r;
    }
  };
  const unsigned threads = std::max(1u, std::min(2u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (unsigned k = 0; k < threads; ++k) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  return out;
}

TEST(Case3Sweep, RobustCleanOnSeeds1To200NominalIsNot) {
  constexpr int kSeeds = 200;
  const auto robust = sweep("robust", kSeeds);
  int r_bad = 0;
  double t1_max = 0.0, t2_max = 0.0;
  for (const auto& r : robust) {
    EXPECT_EQ(r.infeasible, 0) << "robust seed " << r.seed;
    EXPECT_EQ(r.collisions, 0) << "robust seed " << r.seed;
    EXPECT_EQ(r.crashes, 0) << "robust seed " << r.seed;  // the solid world (the default)
    EXPECT_TRUE(r.targets) << "robust seed " << r.seed;
    if (r.infeasible || r.collisions || !r.targets) ++r_bad;
    t1_max = std::max(t1_max, r.t1);
    t2_max = std::max(t2_max, r.t2);
  }
  const auto nominal = sweep("nominal", kSeeds);
  int n_bad = 0, n_coll = 0, n_inf = 0, n_crash = 0;
  for (const auto& r : nominal) {
    n_coll += r.collisions > 0;
    n_crash += r.crashes > 0;
    n_inf += r.infeasible > 0;
    n_bad += r.collisions > 0 || r.infeasible > 0 || !r.targets;
  }
  std::printf(
      "case3 seeds 1-%d: robust %d not clean (latest targets %.3f s, %.3f s); nominal %d "
      "collide, %d crash, %d infeasible, %d not clean\n",
      kSeeds, r_bad, t1_max, t2_max, n_coll, n_crash, n_inf, n_bad);
  EXPECT_GT(n_bad, 0) << "the nominal controller was clean on every seed: no contrast";
}

}  // namespace
