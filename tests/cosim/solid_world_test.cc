// The solid world end to end (issue 13, part 1): obstacles, the ground and the vehicles are Bullet
// bodies; a contact is a crash (events.jsonl, summary.json), the vehicle's motors stop, it falls
// and the controller drops it; the run goes on and writes everything. And: where nothing touches,
// solid flies bit for bit what ghost (the world before issue 13) flies.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "cosim/cosim.h"
#include "cosim/run.h"
#include "cosim/scenario.h"
#include "tests/cosim/scenario_test_support.h"

namespace fs = std::filesystem;
using namespace skein::cosim;

namespace {

const fs::path kRepo = SKEIN_SOURCE_DIR;

Scenario load(const std::string& file, const std::string& variant, const std::string& mode,
              std::vector<std::string> sets = {}) {
  sets.push_back("physics.obstacles=" + mode);
  return skein::cosim::testing::load_repo_scenario(file, variant, std::move(sets));
}

fs::path temp_dir(const std::string& name) {
  std::random_device rd;
  fs::path d = fs::temp_directory_path() / ("skein_solid_" + name + "_" + std::to_string(rd()));
  fs::create_directories(d);
  return d;
}

std::string load_error(const fs::path& file, std::vector<std::string> sets = {}) {
  LoadOptions lo;
  lo.overrides = std::move(sets);
  try {
    load_scenario(file, lo);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

bool same_bytes(const skein::sim::VehicleState& a, const skein::sim::VehicleState& b) {
  return std::memcmp(a.position_W_m.data(), b.position_W_m.data(), 3 * sizeof(double)) == 0 &&
         std::memcmp(a.q_WB.coeffs().data(), b.q_WB.coeffs().data(), 4 * sizeof(double)) == 0 &&
         std::memcmp(a.velocity_W_mps.data(), b.velocity_W_mps.data(), 3 * sizeof(double)) == 0;
}

// Case 3 nominal, seeds 1..kScanSeeds under ghost: the first seed on which FCL reports a vehicle
// flying into an obstacle. No seed is favoured: the scan picks it (seed 4 with today's code;
// 27 of seeds 1-1000 collide, docs/results.md), and the claim below must hold for whichever it is.
constexpr int kScanSeeds = 30;
std::optional<int> first_colliding_nominal_seed() {
  static const std::optional<int> seed = []() -> std::optional<int> {
    for (int s = 1; s <= kScanSeeds; ++s) {
      CoSimulation sim(
          load("case3.yaml", "nominal", "ghost", {"disturbances.seed=" + std::to_string(s)}));
      if (sim.run().vehicle_obstacle_collisions > 0) return s;
    }
    return std::nullopt;
  }();
  return seed;
}

}  // namespace

// Cases 1, 2 and 5 (both schemes) never touch anything: their trajectories under `solid` are
// those under `ghost`, bit for bit (the hash covers every physics step). The other cases too,
// whenever the solid run has no crash; with a crash, every state before it is the same.
TEST(SolidWorld, EqualsGhostBitForBitWhileNothingTouches) {
  struct Run {
    std::string file, variant;
    bool must_not_crash;
  };
  const std::vector<Run> runs = {{"case1.yaml", "", true},
                                 {"case2.yaml", "", true},
                                 {"case5.yaml", "multiplexed", true},
                                 {"case5.yaml", "simultaneous", true},
                                 {"case3.yaml", "robust", false},
                                 {"case3.yaml", "nominal", false},
                                 {"case4.yaml", "with_constraint", false},
                                 {"case4.yaml", "without_constraint", false},
                                 {"case6.yaml", "", false},
                                 {"fleet10.yaml", "", false}};
  int compared_whole = 0, compared_until_crash = 0;
  for (const auto& r : runs) {
    SCOPED_TRACE(r.file + " " + r.variant);
    CoSimulation ghost(load(r.file, r.variant, "ghost"));
    CoSimulation solid(load(r.file, r.variant, "solid"));
    const RunMetrics g = ghost.run();
    const RunMetrics s = solid.run();
    EXPECT_TRUE(g.crashes.empty()) << "ghost has no crashes";
    if (r.must_not_crash) {
      EXPECT_TRUE(s.crashes.empty());
    }
    if (s.crashes.empty()) {
      EXPECT_EQ(g.trajectory_hash, s.trajectory_hash);
      ++compared_whole;
      continue;
    }
    // a crash at step n: Bullet answered the contact in step n; every state before is the same
    const int64_t n = s.crashes.front().physics_step;
    ASSERT_EQ(ghost.trajectory().size(), solid.trajectory().size());
    int samples = 0;
    for (std::size_t k = 0; k < ghost.trajectory().size(); ++k) {
      const auto& a = ghost.trajectory()[k];
      const auto& b = solid.trajectory()[k];
      if (a.physics_step >= n) break;
      for (std::size_t i = 0; i < a.states.size(); ++i)
        ASSERT_TRUE(same_bytes(a.states[i], b.states[i])) << "step " << a.physics_step;
      ++samples;
    }
    EXPECT_GT(samples, 10);
    EXPECT_NE(g.trajectory_hash, s.trajectory_hash);
    ++compared_until_crash;
  }
  std::printf("solid = ghost: %d runs bit-identical throughout, %d until their crash\n",
              compared_whole, compared_until_crash);
  EXPECT_GE(compared_whole, 4);
}

// The issue's example: the paper's nominal MPC on a kick sequence that pushes the leader into
// wall 1. Under ghost FCL reports the collision and the leader flies on through the wall to its
// targets; under solid it crashes there, falls and misses them. The robust MPC on the same
// kicks does not crash.
TEST(Case3, NominalCrashesIntoWall1OnACollidingSeedRobustDoesNot) {
  const std::optional<int> seed = first_colliding_nominal_seed();
  ASSERT_TRUE(seed) << "no seed in 1.." << kScanSeeds << " where case 3 nominal collides";
  std::printf("case3 nominal: first seed with an FCL vehicle-obstacle collision: %d\n", *seed);
  const std::vector<std::string> sets = {"disturbances.seed=" + std::to_string(*seed)};

  CoSimulation ghost(load("case3.yaml", "nominal", "ghost", sets));
  const RunMetrics g = ghost.run();
  EXPECT_GE(g.vehicle_obstacle_collisions, 1);

  CoSimulation solid(load("case3.yaml", "nominal", "solid", sets));
  const RunMetrics m = solid.run();
  const Scenario& sc = solid.scenario();
  ASSERT_EQ(m.crashes.size(), 1u);
  const CrashRecord& c = m.crashes[0];
  EXPECT_EQ(sc.vehicles[static_cast<std::size_t>(c.vehicle)].name, "leader");
  EXPECT_EQ(c.with_kind, CollisionWith::obstacle);
  EXPECT_EQ(sc.obstacles[static_cast<std::size_t>(c.with)].name, "wall1");
  EXPECT_GT(c.relative_speed_mps, 1.0);
  // FCL agrees: inside the wall, or less than one step's travel from it, at the contact pose
  EXPECT_LT(c.fcl_clearance_m, c.relative_speed_mps * sc.physics_step_s);
  EXPECT_GT(c.fcl_clearance_m, -0.2);
  // one crash event in the log, and the controller's answer to it
  int crash_events = 0, lost_events = 0;
  for (const auto& e : solid.events()) {
    crash_events += e.kind == RunEventKind::crash;
    lost_events += e.kind == RunEventKind::vehicle_lost;
  }
  EXPECT_EQ(crash_events, 1);
  EXPECT_EQ(lost_events, 1);
  // the leader fell: it lies on the ground at the end, below the wall it hit
  const auto& last = solid.trajectory().back().states[static_cast<std::size_t>(c.vehicle)];
  EXPECT_LT(last.position_W_m.z(), sc.vehicles[0].radius_m + 0.01);
  EXPECT_LT(last.position_W_m.x(), 13.0);
  // and missed both targets, which ghost's leader (through the wall) reached
  EXPECT_TRUE(g.all_targets_reached);
  EXPECT_FALSE(m.all_targets_reached);
  for (const auto& t : m.targets) EXPECT_FALSE(t.reached_s.has_value());
  EXPECT_FALSE(m.success);
  // the run went on to its end for the wingman
  EXPECT_EQ(solid.physics_step(), sc.total_steps);

  const RunMetrics r = CoSimulation(load("case3.yaml", "robust", "solid", sets)).run();
  EXPECT_TRUE(r.crashes.empty());
  EXPECT_EQ(r.collisions, 0);
  EXPECT_TRUE(r.all_targets_reached);
  EXPECT_TRUE(r.success);
}

// A crash ends nothing early and loses nothing: every file is written, the crash is a line of
// events.jsonl and a section of summary.json.
TEST(RunOutputs, ACrashIsInTheEventsAndTheSummaryAndEveryFileIsWritten) {
  const std::optional<int> seed = first_colliding_nominal_seed();
  ASSERT_TRUE(seed);
  const fs::path out = temp_dir("outputs");
  RunOptions ro;
  ro.out_dir = out;
  ro.render = false;
  ro.quiet = true;
  ro.overwrite = true;
  const Scenario sc =
      load("case3.yaml", "nominal", "solid", {"disturbances.seed=" + std::to_string(*seed)});
  const RunResult res = run_scenario(sc, ro);
  for (const char* f : {"trajectory.csv", "commands.csv", "solves.csv", "events.jsonl",
                        "summary.json", "disturbances.csv", "scenario.txt"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_NEAR(res.metrics.sim_time_s, sc.duration_s, 1e-9);
  std::ifstream ev(out / "events.jsonl");
  int crashes = 0;
  for (std::string line; std::getline(ev, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j["kind"] != "crash") continue;
    ++crashes;
    EXPECT_EQ(j["vehicle"], "leader");
    EXPECT_EQ(j["with"], "wall1");
    EXPECT_EQ(j["with_kind"], "obstacle");
    EXPECT_TRUE(j["relative_speed_mps"].is_number());
    EXPECT_TRUE(j["fcl_depth_m"].is_number());
    EXPECT_TRUE(j["time_s"].is_number());
  }
  EXPECT_EQ(crashes, 1);
  std::ifstream su(out / "summary.json");
  const auto j = nlohmann::json::parse(su);
  EXPECT_EQ(j["physics_obstacles"], "solid");
  EXPECT_EQ(j["crashes"]["count"], 1);
  EXPECT_EQ(j["crashes"]["list"][0]["vehicle"], "leader");
  EXPECT_EQ(j["crashes"]["list"][0]["with"], "wall1");
  EXPECT_FALSE(j["success"].get<bool>());
  bool failure_says_crash = false;
  for (const auto& f : j["failures"])
    failure_says_crash |=
        f.get<std::string>().find("leader crashed into obstacle 'wall1'") != std::string::npos;
  EXPECT_TRUE(failure_says_crash) << j["failures"].dump();
  EXPECT_TRUE(j.contains("collisions"));  // the FCL fields stay
  EXPECT_TRUE(j.contains("trajectory_hash"));
  fs::remove_all(out);
}

// Two vehicles flown head on (the direct scheme has no avoidance) crash into each other, both; a
// vehicle flown into the ground crashes into the ground. The runs go on to their end.
TEST(SolidWorld, VehicleVehicleAndGroundCrashes) {
  const fs::path dir = temp_dir("crashes");
  {
    std::ofstream(dir / "headon.yaml") << R"(name: headon
dims: 2
altitude_m: 1.0
workspace: {min_m: [-5, -5, 0], max_m: [15, 5, 5]}
duration_s: 5
vehicles:
  - {name: a, position_m: [0, 0]}
  - {name: b, position_m: [8, 0]}
controller: {scheme: direct, tick_s: 0.1}
groups:
  - {name: ga, leader: a, target_m: [8, 0]}
  - {name: gb, leader: b, target_m: [0, 0]}
success: {expect_crashes: true, expect_collisions: true, expect_targets_reached: false}
)";
    CoSimulation sim(load_scenario(dir / "headon.yaml"));
    const RunMetrics m = sim.run();
    ASSERT_EQ(m.crashes.size(), 2u);
    EXPECT_EQ(m.crashes[0].with_kind, CollisionWith::vehicle);
    EXPECT_EQ(m.crashes[0].vehicle, 0);
    EXPECT_EQ(m.crashes[0].with, 1);
    EXPECT_EQ(m.crashes[1].vehicle, 1);
    EXPECT_EQ(m.crashes[1].with, 0);
    EXPECT_EQ(m.crashes[0].physics_step, m.crashes[1].physics_step);
    EXPECT_GT(m.crashes[0].relative_speed_mps, 5.0);  // closing at ~2 v_max
    EXPECT_GE(m.vehicle_vehicle_collisions, 1);       // FCL saw it too
    EXPECT_TRUE(m.success) << "the file expects the crashes";
    EXPECT_EQ(sim.physics_step(), sim.scenario().total_steps);
    for (const auto& s : sim.trajectory().back().states) EXPECT_LT(s.position_W_m.z(), 0.1);
  }
  {
    std::ofstream(dir / "dive.yaml") << R"(name: dive
dims: 3
workspace: {min_m: [-5, -5, -2], max_m: [15, 5, 5]}
duration_s: 4
vehicles:
  - {name: a, position_m: [0, 0, 1]}
controller: {scheme: direct, tick_s: 0.1}
groups:
  - {name: ga, leader: a, target_m: [3, 0, -1]}
success:
  targets: [{vehicle: a, position_m: [3, 0, -1], tolerance_m: 0.5, deadline_s: 4}]
)";
    CoSimulation sim(load_scenario(dir / "dive.yaml"));
    const RunMetrics m = sim.run();
    ASSERT_EQ(m.crashes.size(), 1u);
    EXPECT_EQ(m.crashes[0].with_kind, CollisionWith::ground);
    EXPECT_EQ(m.crashes[0].with, -1);
    // z − r at the contact pose: inside, or less than one step's travel above (Bullet answers a
    // contact found just before the surface, and stops the vehicle on it)
    const double dt = sim.scenario().physics_step_s;
    EXPECT_LT(m.crashes[0].fcl_clearance_m, m.crashes[0].relative_speed_mps * dt);
    EXPECT_GT(m.crashes[0].impulse_Ns, 0.0);
    EXPECT_FALSE(m.success);
    EXPECT_FALSE(m.all_targets_reached);  // the target under the ground is not reached through it
    EXPECT_EQ(sim.physics_step(), sim.scenario().total_steps);
    // ghost: nothing to crash into, it flies through z = 0 to the target
    LoadOptions lo;
    lo.overrides = {"physics.obstacles=ghost"};
    const RunMetrics g = CoSimulation(load_scenario(dir / "dive.yaml", lo)).run();
    EXPECT_TRUE(g.crashes.empty());
    EXPECT_TRUE(g.all_targets_reached);
  }
  fs::remove_all(dir);
}

TEST(ScenarioValidation, PhysicsObstaclesAndAStartOnTheGround) {
  const fs::path case1 = kRepo / "scenarios/case1.yaml";
  EXPECT_EQ(load_error(case1, {"physics.obstacles=ghost"}), "");
  EXPECT_EQ(load_error(case1, {"physics.obstacles=solid"}), "");
  const std::string bad = load_error(case1, {"physics.obstacles=soild"});
  EXPECT_NE(bad.find("physics.obstacles"), std::string::npos) << bad;
  EXPECT_NE(bad.find("soild"), std::string::npos) << bad;
  EXPECT_NE(bad.find("solid"), std::string::npos) << bad;  // the choices are listed
  // planar, flown at 5 cm: the vehicles (radius 0.063 m) would start in the ground
  const std::string low = load_error(case1, {"altitude_m=0.05"});
  EXPECT_NE(low.find("altitude_m"), std::string::npos) << low;
  EXPECT_NE(low.find("touching the ground"), std::string::npos) << low;
  EXPECT_NE(low.find("0.05"), std::string::npos) << low;
  EXPECT_EQ(load_error(case1, {"altitude_m=0.05", "physics.obstacles=ghost"}), "")
      << "ghost has no ground";
  // 3D: the vehicle's own position is named
  const fs::path case6 = kRepo / "scenarios/case6.yaml";
  const std::string on = load_error(
      case6, {"workspace.min_m=[-5, -10, 0]", "vehicles.leader.position_m=[0, 0, 0.05]"});
  EXPECT_NE(on.find("vehicles[0].position_m"), std::string::npos) << on;
  EXPECT_NE(on.find("touching the ground"), std::string::npos) << on;
  // the default is solid
  LoadOptions lo;
  EXPECT_EQ(load_scenario(case1, lo).obstacle_mode, ObstacleMode::solid);
}
