// Scenario generators (cosim/generate.h, `skein generate`): the files they write load as written
// (vehicles, groups of at most the group size, every vehicle in exactly one update entry, the
// obstacles asked for); the same seed gives the same text and another seed other obstacles;
// the buildings of a city keep their streets; a request that cannot be placed is refused with
// its numbers; a generated fleet flies without contact; the CLI writes, refuses and loads back.
#include "cosim/generate.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "cosim/cosim.h"
#include "cosim/run.h"
#include "cosim/scenario.h"
#include "tests/cli_support.h"

using namespace skein::cosim;
namespace fs = std::filesystem;

namespace {

Scenario load_text(const std::string& text, const std::string& name) {
  const fs::path dir = skein::test::scratch_dir("generate_test");
  const fs::path file = dir / (name + ".yaml");
  std::ofstream(file) << text;
  LoadOptions lo;
  lo.allow_long = true;
  return load_scenario(file, lo);
}

std::string refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Generate, AFleetLoadsAsAskedWithEveryVehicleInOneUpdateEntry) {
  for (int n : {1, 7, 25, 1000}) {
    FleetGenSpec s;
    s.vehicles = n;
    s.group_size = n == 25 ? 4 : 10;
    const Scenario sc = load_text(generate_fleet(s), "fleet" + std::to_string(n));
    ASSERT_EQ(sc.vehicles.size(), static_cast<std::size_t>(n));
    const int groups = (n + s.group_size - 1) / s.group_size;
    ASSERT_EQ(sc.controller.groups.size(), static_cast<std::size_t>(groups));
    for (const auto& g : sc.controller.groups)
      EXPECT_LE(g.members.size(), static_cast<std::size_t>(s.group_size));  // the leader too
    EXPECT_EQ(sc.obstacles.size(), static_cast<std::size_t>(groups));       // one per lane
    // the update sequence: entry k holds vehicle k of every group, each vehicle once
    std::multiset<int> seen;
    for (const auto& entry : sc.controller.update_sequence.entries())
      for (int v : entry) seen.insert(v);
    ASSERT_EQ(seen.size(), static_cast<std::size_t>(n));
    for (int v = 0; v < n; ++v) EXPECT_EQ(seen.count(v), 1u) << v;
    EXPECT_EQ(sc.duration_s, 30.0);  // twice 45 m at 3 m/s
    EXPECT_EQ(sc.success.targets.size(), static_cast<std::size_t>(groups));
  }
}

TEST(Generate, TheSameSeedGivesTheSameFileAndAnotherSeedOtherObstacles) {
  FleetGenSpec a;
  a.vehicles = 30;
  a.obstacles_per_lane = 2;
  FleetGenSpec b = a;
  b.seed = 2;
  EXPECT_EQ(generate_fleet(a), generate_fleet(a));
  const Scenario sa = load_text(generate_fleet(a), "seed1"),
                 sb = load_text(generate_fleet(b), "seed2");
  ASSERT_EQ(sa.obstacles.size(), 6u);
  ASSERT_EQ(sb.obstacles.size(), 6u);
  int moved = 0;
  for (std::size_t o = 0; o < sa.obstacles.size(); ++o)
    moved += (sa.obstacles[o].position_m - sb.obstacles[o].position_m).norm() > 1e-3;
  EXPECT_EQ(moved, 6);
  for (std::size_t v = 0; v < sa.vehicles.size(); ++v)
    EXPECT_EQ(sa.vehicles[v].position_m, sb.vehicles[v].position_m);
  EXPECT_EQ(sb.disturbances.seed, 2u);
  CityGenSpec c;
  EXPECT_EQ(generate_city(c), generate_city(c));
}

// Every two buildings are at least a street apart on one axis (boxes, ∞-norm), all inside the
// block, clear of the start and the target; over seeds.
TEST(Generate, ACitysBuildingsKeepTheirStreets) {
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    CityGenSpec c;
    c.buildings = 40;
    c.seed = seed;
    const Scenario sc = load_text(generate_city(c), "city" + std::to_string(seed));
    ASSERT_EQ(sc.obstacles.size(), 40u);
    for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
      const auto& p = sc.obstacles[i];
      EXPECT_GE(p.position_m.x() - 0.5 * p.scale.x(), 10.0 - 1e-9);
      EXPECT_LE(p.position_m.x() + 0.5 * p.scale.x(), 10.0 + c.block_length_m + 1e-9);
      EXPECT_LE(std::abs(p.position_m.y()) + 0.5 * p.scale.y(), 0.5 * c.block_width_m + 1e-9);
      EXPECT_GE(p.scale.x(), 0.5 * c.building_size_m - 1e-3);
      EXPECT_LE(p.scale.x(), c.building_size_m + 1e-3);
      for (std::size_t j = i + 1; j < sc.obstacles.size(); ++j) {
        const auto& q = sc.obstacles[j];
        const double gx =
            std::abs(p.position_m.x() - q.position_m.x()) - 0.5 * (p.scale.x() + q.scale.x());
        const double gy =
            std::abs(p.position_m.y() - q.position_m.y()) - 0.5 * (p.scale.y() + q.scale.y());
        EXPECT_GE(std::max(gx, gy), c.street_m - 2e-3) << seed << ": b" << i << " b" << j;
      }
    }
  }
}

TEST(Generate, ARequestThatCannotBePlacedIsRefusedWithItsNumbers) {
  auto fleet = [](auto edit) {
    return refusal([&] {
      FleetGenSpec s;
      edit(s);
      generate_fleet(s);
    });
  };
  auto city = [](auto edit) {
    return refusal([&] {
      CityGenSpec s;
      edit(s);
      generate_city(s);
    });
  };
  struct Case {
    std::string msg;
    std::vector<std::string> pieces;
  };
  const std::vector<Case> cases = {
      {fleet([](FleetGenSpec& s) { s.vehicles = 0; }), {"--vehicles 0", "[1, 2000]"}},
      {fleet([](FleetGenSpec& s) { s.vehicles = 2001; }), {"--vehicles 2001"}},
      {fleet([](FleetGenSpec& s) { s.group_size = 11; }), {"--group-size 11", "[1, 10]"}},
      {fleet([](FleetGenSpec& s) { s.spacing_m = 0.3; }), {"--spacing-m 0.3", "d_safe_m 0.5"}},
      {fleet([](FleetGenSpec& s) { s.lane_m = 12; }),
       {"--lane-m 12", "spans 15 m", "at least 16.5 m"}},
      {fleet([](FleetGenSpec& s) {
         s.length_m = 20;
         s.obstacles_per_lane = 3;
       }),
       {"--length-m 20", "at least 54 m", "3 obstacle(s)"}},
      {fleet([](FleetGenSpec& s) { s.duration_s = -1; }), {"--duration-s -1"}},
      {fleet([](FleetGenSpec& s) { s.spacing_m = std::nan(""); }), {"--spacing-m nan"}},
      {city([](CityGenSpec& s) { s.buildings = 200; }),
       {"--buildings 200", "only", "fit in a 80 m x 40 m block", "seed 1"}},
      {city([](CityGenSpec& s) { s.vehicles = 11; }), {"--vehicles 11", "[1, 10]"}},
      {city([](CityGenSpec& s) { s.building_size_m = 50; }),
       {"--building-size-m 50", "larger than the block"}},
      {city([](CityGenSpec& s) { s.street_m = 0; }), {"--street-m 0"}},
  };
  for (const auto& c : cases) {
    ASSERT_FALSE(c.msg.empty()) << c.pieces.front() << " was accepted";
    for (const auto& piece : c.pieces)
      EXPECT_NE(c.msg.find(piece), std::string::npos) << piece << "\n  -> " << c.msg;
  }
}

// A generated fleet of 20 (two V's of 10, 4 s) flies: no contact, no infeasible solve.
TEST(Generate, AGeneratedFleetFlies) {
  FleetGenSpec s;
  s.vehicles = 20;
  s.duration_s = 4;
  CoSimulation sim(load_text(generate_fleet(s), "fly20"));
  const RunMetrics m = sim.run();
  EXPECT_EQ(m.collisions, 0);
  EXPECT_EQ(m.infeasible_solves, 0);
  EXPECT_GT(m.solves, 20 * 3);
}

// clearances.csv's nearest vehicle in a fleet comes from a sweep along the fleet's widest axis
// (cosim_metrics.cc nearest_vehicles, whenever every position is finite): at every sample of a
// 60-vehicle fleet it must be the vehicle the loop over all pairs picks, the lowest index on ties
TEST(Generate, AFleetsNearestVehiclesAreTheOnesEveryPairGives) {
  FleetGenSpec s;
  s.vehicles = 60;
  s.group_size = 4;  // V's of 4 in lanes 8 m apart: nearest neighbours across lanes too
  s.lane_m = 8;
  s.duration_s = 2;
  CoSimulation sim(load_text(generate_fleet(s), "nearest60"));
  const RunMetrics metrics = sim.run();
  const auto& sc = sim.scenario();
  // (and its summary lists the pairs that came near, but not the ~2 000 far pairs' bounds)
  const auto summary = nlohmann::json::parse(summary_json(sc, metrics, {}));
  const auto& mc = summary.at("min_clearance");
  std::size_t far = 0, exact = 0;
  for (const auto& p : metrics.pair_minima) (p.exact ? exact : far)++;
  EXPECT_GT(far, 1000u);
  EXPECT_EQ(mc.at("far_pairs_not_listed").get<std::size_t>(), far);
  EXPECT_EQ(mc.at("pairs").size(), exact);
  for (const auto& p : mc.at("pairs")) EXPECT_TRUE(p.at("exact").get<bool>()) << p.dump();
  std::map<int64_t, const std::vector<skein::sim::VehicleState>*> at;
  for (const auto& t : sim.trajectory()) at[t.physics_step] = &t.states;
  int rows = 0;
  for (const auto& r : sim.clearance_log()) {
    const auto& st = *at.at(r.physics_step);
    const auto i = static_cast<std::size_t>(r.vehicle);
    int best_j = -1;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < st.size(); ++j) {
      if (j == i) continue;
      const double g = (st[j].position_W_m - st[i].position_W_m).norm() - sc.vehicles[i].radius_m -
                       sc.vehicles[j].radius_m;
      if (g < best) {
        best = g;
        best_j = static_cast<int>(j);
      }
    }
    ASSERT_EQ(r.nearest_vehicle, best_j) << "vehicle " << i << " step " << r.physics_step;
    ++rows;
  }
  EXPECT_GT(rows, 60 * 10);
}

TEST(Generate, TheCliWritesRefusesAndLoadsBack) {
  const fs::path dir = skein::test::scratch_dir("generate_cli");
  const std::string out = (dir / "f.yaml").string();
  auto r = skein::test::run_skein("generate fleet --vehicles 12 --group-size 6 --seed 3 --out '" +
                                  out + "'");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("12 vehicles, 2 obstacles"), std::string::npos) << r.out;
  EXPECT_EQ(
      load_text(std::string(std::istreambuf_iterator<char>(std::ifstream(out).rdbuf()), {}), "back")
          .vehicles.size(),
      12u);
  r = skein::test::run_skein("generate fleet --vehicles 12 --out '" + out + "'");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("exists (--overwrite replaces it)"), std::string::npos) << r.out;
  r = skein::test::run_skein("generate fleet");  // --vehicles is required
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--vehicles"), std::string::npos) << r.out;
  r = skein::test::run_skein("generate city --buildings 3 --seed x");
  EXPECT_EQ(r.status, 2) << r.out;
  r = skein::test::run_skein("generate city --buildings 3 --vehicles 4");  // to stdout
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("name: city3"), std::string::npos) << r.out;
  r = skein::test::run_skein("generate --help");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("fleet"), std::string::npos);
  EXPECT_NE(r.out.find("city"), std::string::npos);
}
