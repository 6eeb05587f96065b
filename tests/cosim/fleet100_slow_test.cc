// scenarios/fleet100.yaml end to end, headless (the slow label: about a minute of wall time on
// this machine with the MPC on one thread): zero FCL collisions over the whole mission, every
// group's leader on its target by the deadline, with disturbances on (kicks and wind).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "cosim/cosim.h"
#include "cosim/scenario.h"

namespace fs = std::filesystem;
using namespace skein::cosim;

namespace {

const fs::path kRepo = SKEIN_SOURCE_DIR;

void run_and_check(const std::string& seed) {
  LoadOptions lo;
  if (!seed.empty()) lo.overrides = {"disturbances.seed=" + seed};
  Scenario s = load_scenario(kRepo / "scenarios" / "fleet100.yaml", lo);
  s.controller.threads = 2;  // the same trajectory as one thread (tests/controller/parallel_test.cc)
  CoSimulation sim(s);
  const RunMetrics& m = sim.run();
  std::string f;
  for (const auto& x : m.failures) f += "\n  - " + x;
  EXPECT_EQ(m.collisions, 0) << "FCL collisions" << f;
  EXPECT_TRUE(m.all_targets_reached) << f;
  EXPECT_TRUE(m.success) << f;
  EXPECT_EQ(m.autopilot_refused_steps, 0);
  std::printf("  seed %s: %lld solves, %lld infeasible, min clearance v-o %.3f m v-v %.3f m, rtf %.1f\n",
              seed.empty() ? "(file)" : seed.c_str(), static_cast<long long>(m.solves),
              static_cast<long long>(m.infeasible_solves), m.min_clearance_vehicle_obstacle_m,
              m.min_clearance_vehicle_vehicle_m, m.real_time_factor);
}

TEST(Fleet100Slow, WholeMissionZeroCollisionsTargetsReached) { run_and_check(""); }

TEST(Fleet100Slow, AnotherSeedZeroCollisionsTargetsReached) { run_and_check("2"); }

}  // namespace
