// scenarios/fleet100.yaml (ten 10-vehicle formations, 10 solves per tick), short smoke runs in the
// fast label: the scenario loads and analyses, a few seconds of flight stay collision free (FCL),
// and the run's trajectory does not depend on the number of solve threads. The whole mission
// (targets reached) is in fleet100_slow_test.cc.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "cosim/cosim.h"
#include "cosim/monodromy.h"
#include "cosim/scenario.h"

namespace fs = std::filesystem;
using namespace skein::cosim;

namespace {

const fs::path kRepo = SKEIN_SOURCE_DIR;

Scenario load_fleet100(double duration_s, int threads) {
  LoadOptions lo;
  lo.overrides = {"duration_s=" + std::to_string(duration_s)};
  Scenario s = load_scenario(kRepo / "scenarios" / "fleet100.yaml", lo);
  s.controller.threads = threads;
  return s;
}

TEST(Fleet100, LoadsWithTenSolvesPerTickAndAStableSequence) {
  const auto t0 = std::chrono::steady_clock::now();
  const Scenario s = load_fleet100(30, 1);
  ASSERT_EQ(s.vehicles.size(), 100u);
  ASSERT_EQ(s.controller.update_sequence.period(), 10);
  for (const auto& e : s.controller.update_sequence.entries()) EXPECT_EQ(e.size(), 10u);
  EXPECT_EQ(s.controller.groups.size(), 10u);
  // the per-vehicle monodromy (600-dimensional formation state): well under a second
  const MonodromySummary m = monodromy_report(s);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(m.stable) << m.text;
  EXPECT_LT(m.spectral_radius, 1.0);
  EXPECT_NE(m.text.find("block diagonal: 100 blocks"), std::string::npos) << m.text;
  std::printf("  load + monodromy: %.3f s, spectral radius %.6f\n", wall, m.spectral_radius);
  EXPECT_LT(wall, 5.0);  // measured ~0.1-0.2 s (docs/benchmarks/scale.md); generous for a loaded machine
}

TEST(Fleet100, FewSecondsOfFlightZeroCollisionsSameWithTwoThreads) {
  // 4 s: the formations move off, the kicks and the wind act, the first obstacles are not reached
  RunMetrics m1, m2;
  {
    CoSimulation sim(load_fleet100(4, 1));
    m1 = sim.run();
  }
  {
    CoSimulation sim(load_fleet100(4, 2));
    m2 = sim.run();
  }
  EXPECT_EQ(m1.collisions, 0);
  EXPECT_EQ(m1.autopilot_refused_steps, 0);
  EXPECT_GT(m1.solves, 10 * 35);
  EXPECT_EQ(m1.trajectory_hash, m2.trajectory_hash) << "threads must not change the trajectory";
  EXPECT_EQ(m1.solves, m2.solves);
  EXPECT_EQ(m1.infeasible_solves, m2.infeasible_solves);
  std::printf("  4 s: %lld solves (%lld infeasible), rtf %.1f (1 thread) / %.1f (2 threads)\n",
              static_cast<long long>(m1.solves), static_cast<long long>(m1.infeasible_solves), m1.real_time_factor,
              m2.real_time_factor);
}

}  // namespace
