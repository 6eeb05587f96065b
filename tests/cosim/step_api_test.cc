// The step API of CoSimulation (cosim.h; what the Python binding's Simulation drives): tick by
// tick it is the run itself, bit for bit, whether the controller commands or its commands are
// forwarded from outside; external commands fly the vehicles with the ground truth still judging;
// bad calls are refused by name, before anything changes.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "cosim/cosim.h"
#include "cosim/scenario.h"
#include "tests/cosim/scenario_test_support.h"

using namespace skein::cosim;

namespace {

Scenario load(const std::string& file, const std::string& variant = "",
              std::vector<std::string> sets = {}) {
  return skein::cosim::testing::load_repo_scenario(file, variant, std::move(sets));
}

// Case 5 with seeded kicks: the run's RNG, the controller's schedule and the timeline all play.
Scenario kicked_case5() {
  return load("case5.yaml", "multiplexed",
              {"disturbances.kicks={bound_m: 0.2, every_ticks: 3}", "disturbances.seed=11"});
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

}  // namespace

TEST(StepApi, TickByTickIsTheRun) {
  const Scenario s = kicked_case5();
  CoSimulation ref(s);
  const RunMetrics a = ref.run();

  CoSimulation sim(s);
  sim.prepare_tick();
  EXPECT_TRUE(sim.at_tick_boundary());
  int64_t ticks = 0;
  while (sim.step_tick()) {
    ++ticks;
    EXPECT_TRUE(sim.at_tick_boundary());
    EXPECT_EQ(sim.tick(), ticks);
    EXPECT_EQ(sim.physics_step(), ticks * s.steps_per_tick);
  }
  EXPECT_TRUE(sim.done());
  EXPECT_FALSE(sim.step_tick()) << "nothing left to run";
  const RunMetrics& b = sim.metrics();
  EXPECT_EQ(a.trajectory_hash, b.trajectory_hash);
  EXPECT_EQ(sim.trajectory_hash(), b.trajectory_hash);
  EXPECT_EQ(a.solves, b.solves);
  EXPECT_EQ(ref.commands().size(), sim.commands().size());
  EXPECT_EQ(ref.kicks().size(), sim.kicks().size());
  EXPECT_GT(sim.kicks().size(), 0u);
  EXPECT_EQ(ref.events().size(), sim.events().size());
  EXPECT_EQ(sim.external_command_ticks(), 0);
}

TEST(StepApi, ForwardingTheControllersCommandsIsTheRun) {
  const Scenario s = kicked_case5();
  CoSimulation ref(s);
  const RunMetrics a = ref.run();

  CoSimulation sim(s);
  do {
    const std::vector<Eigen::VectorXd> u = sim.controller_commands();
    ASSERT_EQ(u.size(), s.vehicles.size());
    sim.set_external_commands(u);
  } while (sim.step_tick());
  EXPECT_EQ(a.trajectory_hash, sim.metrics().trajectory_hash);
  EXPECT_EQ(a.solves, sim.metrics().solves);
  EXPECT_EQ(sim.external_command_ticks(), s.total_steps / s.steps_per_tick);
  ASSERT_EQ(ref.commands().size(), sim.commands().size());
  for (std::size_t r = 0; r < ref.commands().size(); ++r) {
    EXPECT_EQ(ref.commands()[r].tick, sim.commands()[r].tick) << r;
    EXPECT_EQ(ref.commands()[r].vehicle, sim.commands()[r].vehicle) << r;
    EXPECT_EQ(ref.commands()[r].command_m, sim.commands()[r].command_m) << r;
  }
}

// Case 1's leader commanded straight through the triangle (10 m ahead): no MPC runs, the
// autopilot flies it in, and FCL reports the collision.
TEST(StepApi, ExternalCommandsFlyIntoAnObstacleAndTheGroundTruthSaysSo) {
  const Scenario s = load("case1.yaml");
  CoSimulation sim(s);
  const int leader = s.vehicle_index("leader");
  ASSERT_GE(leader, 0);
  const Clearances c0 = sim.clearances();
  ASSERT_EQ(c0.vehicle_obstacle_m.rows(), static_cast<Eigen::Index>(s.vehicles.size()));
  ASSERT_EQ(c0.vehicle_obstacle_m.cols(), static_cast<Eigen::Index>(s.obstacles.size()));
  EXPECT_GT(c0.vehicle_obstacle_m.minCoeff(), 0.0);
  EXPECT_TRUE(std::isinf(c0.vehicle_vehicle_m(0, 0)));
  EXPECT_EQ(c0.vehicle_vehicle_m(0, 1), c0.vehicle_vehicle_m(1, 0));
  double min_leader_clearance = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 60; ++k) {
    std::vector<Eigen::VectorXd> u;
    for (const auto& v : s.vehicles) u.push_back(v.position_m.head(s.dims));
    u[static_cast<std::size_t>(leader)] = s.obstacles[0].position_m.head(s.dims);
    sim.set_external_commands(u);
    ASSERT_TRUE(sim.step_tick());
    min_leader_clearance =
        std::min(min_leader_clearance, sim.clearances().vehicle_obstacle_m(leader, 0));
  }
  sim.stop();
  EXPECT_LT(min_leader_clearance, 0.0) << "the leader was commanded into the obstacle";
  EXPECT_TRUE(sim.solves().empty()) << "the controller was never consulted";
  EXPECT_EQ(sim.external_command_ticks(), 60);
  int collisions = 0;
  for (const auto& e : sim.events())
    if (e.kind == RunEventKind::collision && e.vehicle == leader &&
        e.other_kind == CollisionWith::obstacle)
      ++collisions;
  EXPECT_GE(collisions, 1);
  EXPECT_GE(sim.metrics().vehicle_obstacle_collisions, 1);
  // held commands are not logged again: one row per vehicle whose command changed, at tick 0
  EXPECT_EQ(sim.commands().size(), 1u);
}

TEST(StepApi, BadCallsAreRefusedByNameAndChangeNothing) {
  const Scenario s = load("case1.yaml");
  CoSimulation sim(s);
  std::vector<Eigen::VectorXd> ok;
  for (const auto& v : s.vehicles) ok.push_back(v.position_m.head(s.dims));

  std::vector<Eigen::VectorXd> short_list(ok.begin(), ok.end() - 1);
  EXPECT_THROW(sim.set_external_commands(short_list), std::invalid_argument);
  EXPECT_EQ(message_of([&] { sim.set_external_commands(short_list); }),
            "set_commands: 2 commands for 3 vehicles");
  auto nan = ok;
  nan[1](0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(message_of([&] { sim.set_external_commands(nan); }),
            "set_commands: vehicle 1 (" + s.vehicles[1].name + "): command (nan, " +
                std::to_string(static_cast<int>(ok[1](1))) + ") is not finite");
  auto wide = ok;
  wide[2] = Eigen::Vector3d(1, 2, 3);
  EXPECT_EQ(message_of([&] { sim.set_external_commands(wide); }),
            "set_commands: vehicle 2 (" + s.vehicles[2].name +
                "): 3 coordinates, the scenario has dims 2");
  // none of those changed the tick: the controller still flies it, as in a run
  EXPECT_TRUE(sim.step_tick());
  EXPECT_EQ(sim.external_command_ticks(), 0);
  EXPECT_FALSE(sim.solves().empty());

  // inside a tick: refused until the tick is finished
  ASSERT_TRUE(sim.step());
  EXPECT_FALSE(sim.at_tick_boundary());
  EXPECT_THROW(sim.set_external_commands(ok), std::logic_error);
  EXPECT_NE(message_of([&] { sim.controller_commands(); }).find("inside tick 1"),
            std::string::npos);
  EXPECT_TRUE(sim.step_tick());
  EXPECT_TRUE(sim.at_tick_boundary());
  EXPECT_EQ(sim.tick(), 2);

  // after the end
  while (sim.step_tick()) {
  }
  EXPECT_FALSE(sim.step_tick());
  const std::string ended = message_of([&] { sim.set_external_commands(ok); });
  EXPECT_NE(ended.find("set_commands: the run has ended"), std::string::npos) << ended;
  EXPECT_THROW(sim.controller_commands(), std::logic_error);
}
