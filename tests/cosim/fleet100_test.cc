// scenarios/fleet100.yaml (ten 10-vehicle formations, 10 solves per tick): the scenario loads and
// analyses; a few seconds of flight stay collision free (FCL) and do not depend on the number of
// solve threads; the whole mission, headless, on two seeds: zero FCL collisions, every leader on
// its target by the deadline. A whole run takes ~3 s on this machine (docs/benchmarks/scale.md),
// so it stays in the fast label (no *_slow_test.cc). Also 1000 vehicles: load, analyse, start.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cosim/cosim.h"
#include "cosim/generate.h"
#include "cosim/monodromy.h"
#include "cosim/scenario.h"

namespace fs = std::filesystem;
using namespace skein::cosim;

namespace {

const fs::path kRepo = SKEIN_SOURCE_DIR;

Scenario load_fleet100(double duration_s, int threads) {
  LoadOptions lo;
  lo.overrides = {"duration_s=" + std::to_string(duration_s)};
  if (duration_s < 28) lo.overrides.push_back("success.targets=[]");  // the deadlines are 28 s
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
  // the per-vehicle monodromy (600-dimensional formation state), in 100 blocks
  const MonodromySummary m = monodromy_report(s);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(m.stable) << m.text;
  EXPECT_LT(m.spectral_radius, 1.0);
  EXPECT_NE(m.text.find("block diagonal: 100 blocks"), std::string::npos) << m.text;
  // the time is printed, not asserted (a benchmark's job, docs/benchmarks/scale.md: ~0.1-0.2 s
  // in Release; 11.7 s once under ASan on a loaded machine): the block structure above is what
  // keeps it linear in the fleet
  std::printf("  load + monodromy: %.3f s, spectral radius %.6f\n", wall, m.spectral_radius);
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
              static_cast<long long>(m1.solves), static_cast<long long>(m1.infeasible_solves),
              m1.real_time_factor, m2.real_time_factor);
}

void run_and_check(const std::string& seed) {
  LoadOptions lo;
  if (!seed.empty()) lo.overrides = {"disturbances.seed=" + seed};
  Scenario s = load_scenario(kRepo / "scenarios" / "fleet100.yaml", lo);
  s.controller.threads =
      2;  // the same trajectory as one thread (tests/controller/parallel_test.cc)
  CoSimulation sim(s);
  const RunMetrics& m = sim.run();
  std::string f;
  for (const auto& x : m.failures) f += "\n  - " + x;
  EXPECT_EQ(m.collisions, 0) << "FCL collisions" << f;
  EXPECT_TRUE(m.all_targets_reached) << f;
  EXPECT_TRUE(m.success) << f;
  EXPECT_EQ(m.autopilot_refused_steps, 0);
  std::printf(
      "  seed %s: %lld solves, %lld infeasible, min clearance v-o %.3f m v-v %.3f m, rtf %.1f\n",
      seed.empty() ? "(file)" : seed.c_str(), static_cast<long long>(m.solves),
      static_cast<long long>(m.infeasible_solves), m.min_clearance_vehicle_obstacle_m,
      m.min_clearance_vehicle_vehicle_m, m.real_time_factor);
}

TEST(Fleet100, WholeMissionZeroCollisionsTargetsReached) { run_and_check(""); }

TEST(Fleet100, AnotherSeedZeroCollisionsTargetsReached) { run_and_check("2"); }

// 1000 vehicles (`skein generate fleet --vehicles 1000 --obstacles-per-lane 0`: 100 groups of 10
// in lanes, 10 entries of 100): the file loads with --allow-long, the per-vehicle analysis runs,
// and the co-simulation builds and flies its first ticks.
TEST(Fleet1000, LoadsAnalysesAndStarts) {
  FleetGenSpec spec;
  spec.vehicles = 1000;
  spec.obstacles_per_lane = 0;
  std::ostringstream y;
  y << generate_fleet(spec);
  const fs::path dir =
      fs::temp_directory_path() / ("skein_fleet1000_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "fleet1000.yaml";
  std::ofstream(file) << y.str();

  LoadOptions lo;
  lo.allow_long = true;
  const auto t0 = std::chrono::steady_clock::now();
  const Scenario s = load_scenario(file, lo);
  ASSERT_EQ(s.vehicles.size(), 1000u);
  const MonodromySummary m = monodromy_report(s);
  const double t_analyse =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(m.stable) << m.text;
  EXPECT_NE(m.text.find("block diagonal: 1000 blocks"), std::string::npos);
  CoSimulation sim(s);
  int steps = 0;
  while (steps < 2 * s.steps_per_tick + 1 && sim.step()) ++steps;  // ticks 0, 1, 2: 300 solves
  const double t_start =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(sim.solves().size(), 300u);
  std::printf("  1000 vehicles: load + analysis %.2f s, + build + 3 ticks %.2f s\n", t_analyse,
              t_start);
  fs::remove_all(dir);
}

}  // namespace
