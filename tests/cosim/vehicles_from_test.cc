// `vehicles_from:` — the vehicles' starts from a Crazyswarm2 crazyflies.yaml: matched in order
// with the enabled robots, disabled ones skipped, resolved relative to the scenario file; every
// mismatch refused naming the robot, the field and the value.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "cosim/scenario.h"

namespace fs = std::filesystem;
using namespace skein::cosim;

namespace {

fs::path temp_dir(const std::string& name) {
  std::random_device rd;
  fs::path d =
      fs::temp_directory_path() / ("skein_vehicles_from_" + name + "_" + std::to_string(rd()));
  fs::create_directories(d / "cf");
  return d;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// The tiny scenario of the loader's tests, its starts taken from cf/crazyflies.yaml.
std::string scenario(
    const std::string& vehicles_from = "{file: cf/crazyflies.yaml, takeoff_height_m: 1.0}",
    const std::string& vehicles = "  - {name: leader}\n  - {name: wing}\n") {
  return "name: tiny\ndims: 2\naltitude_m: 1.0\n"
         "workspace: {min_m: [-5, -5, 0], max_m: [10, 5, 5]}\n"
         "physics: {step_s: 0.0025}\nduration_s: 2\n"
         "vehicles_from: " +
         vehicles_from + "\nvehicles:\n" + vehicles +
         "controller: {update_sequence: [leader, wing], tick_s: 0.1, horizon: 3}\n"
         "groups:\n  - {name: fleet, leader: leader, members: [wing], shape: line, spacing_m: 1.0, "
         "target_m: [8, 0]}\n";
}

// Crazyswarm2's layout (crazyflie/config/crazyflies.yaml): a disabled robot between two enabled
// ones, on the ground (z = 0), with the keys Skein does not read
const char* const kRobots = R"(fileversion: 3
robots:
  cf231:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E7E7
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf5:
    enabled: false
    uri: radio://0/80/2M/E7E7E7E705
    initial_position: [9.0, 9.0, 0.0]
    type: cf21
  cf7:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E707
    initial_position: [0.5, -1.0, 0.0]
    type: cf21
robot_types:
  cf21: {big_quad: false}
)";

std::string load_error(const fs::path& file) {
  try {
    load_scenario(file, {});
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << "test bug: '" << from << "' not found";
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

}  // namespace

TEST(VehiclesFrom, StartsAreTheEnabledRobotsInOrderPlusTheTakeoffHeight) {
  const fs::path d = temp_dir("ok");
  write(d / "cf" / "crazyflies.yaml", kRobots);
  write(d / "s.yaml", scenario());
  const Scenario sc = load_scenario(d / "s.yaml", {});
  ASSERT_EQ(sc.vehicles.size(), 2u);
  EXPECT_EQ(sc.vehicles[0].robot, "cf231");
  EXPECT_EQ(sc.vehicles[1].robot, "cf7");  // cf5 is disabled: skipped
  EXPECT_EQ(sc.vehicles[0].position_m, Eigen::Vector3d(0.0, 0.0, 1.0));
  EXPECT_EQ(sc.vehicles[1].position_m, Eigen::Vector3d(0.5, -1.0, 1.0));
  EXPECT_EQ(sc.vehicles_from, fs::weakly_canonical(d / "cf" / "crazyflies.yaml"));
  // skein check's description says where the starts came from
  const std::string text = describe(sc);
  EXPECT_NE(text.find("leader (robot cf231) at (0, 0, 1)"), std::string::npos) << text;
  fs::remove_all(d);
}

TEST(VehiclesFrom, AThreeDimensionalScenarioTakesZFromTheFile) {
  const fs::path d = temp_dir("3d");
  write(d / "cf" / "crazyflies.yaml", kRobots);
  std::string s =
      replace(scenario("{file: cf/crazyflies.yaml, takeoff_height_m: 0.5}"), "dims: 2", "dims: 3");
  s = replace(s, "target_m: [8, 0]", "target_m: [8, 0, 1]");
  write(d / "s.yaml", s);
  const Scenario sc = load_scenario(d / "s.yaml", {});
  EXPECT_EQ(sc.vehicles[1].position_m, Eigen::Vector3d(0.5, -1.0, 0.5));
  fs::remove_all(d);
}

TEST(VehiclesFrom, MismatchesAreRefusedByName) {
  const fs::path d = temp_dir("bad");
  const fs::path cf = d / "cf" / "crazyflies.yaml", sc = d / "s.yaml";
  write(cf, kRobots);
  // fewer enabled robots than vehicles
  write(sc, scenario("{file: cf/crazyflies.yaml, takeoff_height_m: 1.0}",
                     "  - {name: leader}\n  - {name: wing}\n  - {name: third}\n"));
  std::string e = load_error(sc);
  EXPECT_NE(e.find("has 2 enabled robot(s) (cf231, cf7), the scenario lists 3 vehicles"),
            std::string::npos)
      << e;
  // a position given twice
  write(sc, scenario("{file: cf/crazyflies.yaml, takeoff_height_m: 1.0}",
                     "  - {name: leader, position_m: [0, 0]}\n  - {name: wing}\n"));
  e = load_error(sc);
  EXPECT_NE(e.find("vehicles[0].position_m: vehicles_from gives this vehicle's start (robot "
                   "'cf231')"),
            std::string::npos)
      << e;
  // planar at the wrong height: the robots are on the ground and no take-off is given
  write(sc, scenario("cf/crazyflies.yaml"));
  e = load_error(sc);
  EXPECT_NE(e.find("robots.cf231.initial_position: robot 'cf231' (vehicle 'leader') starts at z = "
                   "0 m"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("altitude_m = 1"), std::string::npos) << e;
  // a robot without initial_position, and one with a NaN in it
  write(cf, replace(kRobots, "    initial_position: [0.5, -1.0, 0.0]\n", ""));
  write(sc, scenario());
  e = load_error(sc);
  EXPECT_NE(e.find("vehicles_from " + (d / "cf/crazyflies.yaml").string() + ": robots.cf7"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("initial_position"), std::string::npos) << e;
  write(cf, replace(kRobots, "[0.5, -1.0, 0.0]", "[0.5, .nan, 0.0]"));
  e = load_error(sc);
  EXPECT_NE(e.find("robots.cf7.initial_position"), std::string::npos) << e;
  EXPECT_NE(e.find(".nan"), std::string::npos) << e;
  // `enabled` must be a boolean (Crazyswarm2 reads it), a start inside the workspace
  write(cf, replace(kRobots, "enabled: false", "enabled: maybe"));
  e = load_error(sc);
  EXPECT_NE(e.find("robots.cf5.enabled"), std::string::npos) << e;
  write(cf, replace(kRobots, "[0.5, -1.0, 0.0]", "[50, -1.0, 0.0]"));
  e = load_error(sc);
  EXPECT_NE(e.find("robot 'cf7' (vehicle 'wing') start position is outside the workspace"),
            std::string::npos)
      << e;
  // two robots at one spot: the overlap names the robot's field
  write(cf, replace(kRobots, "[0.5, -1.0, 0.0]", "[0.0, 0.0, 0.0]"));
  e = load_error(sc);
  EXPECT_NE(e.find("robots.cf7.initial_position: starts overlapping vehicle 'leader'"),
            std::string::npos)
      << e;
  // no enabled robot, no file, not YAML, an unknown key of vehicles_from
  write(cf, "robots:\n  cf1: {enabled: false}\n");
  e = load_error(sc);
  EXPECT_NE(e.find("robots: no robot is enabled"), std::string::npos) << e;
  fs::remove(cf);
  e = load_error(sc);
  EXPECT_NE(e.find("vehicles_from.file: crazyflies file not found (looked for " +
                   (d / "cf/crazyflies.yaml").string()),
            std::string::npos)
      << e;
  write(cf, "robots: [unclosed\n");
  e = load_error(sc);
  EXPECT_NE(e.find("not valid YAML"), std::string::npos) << e;
  write(cf, kRobots);
  write(sc, scenario("{file: cf/crazyflies.yaml, takeof_height_m: 1.0}"));
  e = load_error(sc);
  EXPECT_NE(e.find("vehicles_from.takeof_height_m: unknown key"), std::string::npos) << e;
  fs::remove_all(d);
}
