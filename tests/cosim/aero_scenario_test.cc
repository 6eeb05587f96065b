// The aerodynamic interaction in a run (issue 13 part 2): scenarios/downwash3d.yaml, where one
// vehicle passes 1 m under another, flown with downwash and ground effect on and off; the
// scenario fields of physics.aero and disturbances.wind.turbulence, and their refusals at load
// (file, field, value).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "cosim/cosim.h"
#include "cosim/scenario.h"

namespace fs = std::filesystem;
using namespace skein::cosim;

namespace {

const fs::path kRepo = SKEIN_SOURCE_DIR;

Scenario load(const std::string& variant = "", std::vector<std::string> sets = {},
              std::optional<uint64_t> seed = {}) {
  LoadOptions lo;
  lo.variant = variant;
  lo.overrides = std::move(sets);
  lo.seed = seed;
  return load_scenario(kRepo / "scenarios" / "downwash3d.yaml", lo);
}

struct Flight {
  RunMetrics metrics;
  double runner_min_z_m = 1e9;         // over the pass under `upper` (|x - 5| < 0.5 m)
  double runner_min_z_before_m = 1e9;  // before it (x < 4.5 m)
  double upper_min_z_m = 1e9;
};

Flight fly(const Scenario& s) {
  CoSimulation sim(s);
  Flight f;
  f.metrics = sim.run();
  const int runner = s.vehicle_index("runner"), upper = s.vehicle_index("upper");
  for (const auto& t : sim.trajectory()) {
    const auto& p = t.states[static_cast<std::size_t>(runner)].position_W_m;
    if (std::abs(p.x() - 5.0) < 0.5) f.runner_min_z_m = std::min(f.runner_min_z_m, p.z());
    if (p.x() < 4.5) f.runner_min_z_before_m = std::min(f.runner_min_z_before_m, p.z());
    f.upper_min_z_m =
        std::min(f.upper_min_z_m, t.states[static_cast<std::size_t>(upper)].position_W_m.z());
  }
  return f;
}

std::string load_error(const std::vector<std::string>& sets) {
  try {
    load({}, sets);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

#define EXPECT_HAS(text, part) \
  EXPECT_NE(std::string(text).find(part), std::string::npos) << "got: " << (text)

}  // namespace

TEST(AeroScenario, DownwashShowsInTheTrajectoryAndVanishesWhenOff) {
  const Scenario on_s = load(), off_s = load("aero_off");
  ASSERT_TRUE(on_s.aero.downwash.enabled);
  ASSERT_TRUE(on_s.aero.ground_effect.enabled);
  ASSERT_FALSE(off_s.aero.downwash.enabled);
  ASSERT_FALSE(off_s.aero.ground_effect.enabled);
  const Flight on = fly(on_s), off = fly(off_s);
  std::printf(
      "  runner min z under upper: on %.4f m, off %.4f m; before it on %.4f, off %.4f; upper "
      "min z on %.4f, off %.4f\n",
      on.runner_min_z_m, off.runner_min_z_m, on.runner_min_z_before_m, off.runner_min_z_before_m,
      on.upper_min_z_m, off.upper_min_z_m);
  for (const Flight* f : {&on, &off}) {
    EXPECT_EQ(f->metrics.collisions, 0);
    EXPECT_TRUE(f->metrics.all_targets_reached);
    EXPECT_EQ(f->metrics.autopilot_refused_steps, 0);
  }
  EXPECT_NE(on.metrics.trajectory_hash, off.metrics.trajectory_hash);
  // off: the kicks (|w| <= 0.01 m) and the MPC's own vertical motion only
  EXPECT_GT(off.runner_min_z_m, 2.0 - 0.03);
  // on: the wake pushes the runner down as it crosses (0.076 N on the axis at dz = 1 m)
  EXPECT_LT(on.runner_min_z_m, off.runner_min_z_m - 0.03);
  // the dip is where the wake is: before it the runner flies as without
  EXPECT_GT(on.runner_min_z_before_m, 2.0 - 0.03);
}

TEST(AeroScenario, SeededAndDeterministic) {
  const Scenario a = load("turbulence");
  ASSERT_TRUE(a.disturbances.wind.turbulence.enabled);
  const RunMetrics m1 = CoSimulation(a).run(), m2 = CoSimulation(a).run();
  EXPECT_EQ(m1.trajectory_hash, m2.trajectory_hash);
  const RunMetrics m3 = CoSimulation(load("turbulence", {}, 2)).run();
  EXPECT_NE(m1.trajectory_hash, m3.trajectory_hash) << "the seed must vary the disturbances";
  const RunMetrics base = CoSimulation(load()).run();
  EXPECT_NE(m1.trajectory_hash, base.trajectory_hash) << "turbulence must change the run";
}

TEST(AeroScenario, FieldsAreReadAndDescribed) {
  const Scenario s = load("turbulence");
  // MIL-F-8785C at h = 2 m (6.5617 ft), W20 = 7.7 m/s: sigma_w = 0.77, L_w = 2 m,
  // k = 0.177 + 0.000823 * 6.5617 = 0.182400; sigma_u = 0.77 / k^0.4 = 1.52083 m/s,
  // L_u = 6.5617 ft / k^1.2 = 50.557 ft = 15.410 m
  const auto& t = s.disturbances.wind.turbulence;
  EXPECT_NEAR(t.sigma_mps(2), 0.77, 1e-12);
  EXPECT_NEAR(t.sigma_mps(0), 1.52083, 1e-5);
  EXPECT_NEAR(t.scale_length_m(0), 15.410, 1e-3);
  EXPECT_NEAR(t.scale_length_m(2), 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(t.mean_wind_mps, 2.0);
  const std::string text = describe(s);
  EXPECT_HAS(text, "aero: downwash gym_pybullet_drones (C1 2267.18 N");
  EXPECT_HAS(text, "ground effect cheeseman_bennett (z/R >= 0.5");
  EXPECT_HAS(text, "Dryden turbulence: mean wind 2 m/s");
  EXPECT_HAS(text, "MIL-F-8785C low altitude");
  EXPECT_HAS(describe(load("aero_off")), "aero: off");
  // explicit parameters
  const Scenario e = load({}, {"physics.aero.downwash={coeff_1_N: 100, coeff_2: 0.2, "
                               "coeff_3_m: 0.01, min_vertical_m: 0.2, max_horizontal_m: 3}",
                               "disturbances.wind.turbulence={model: dryden, mean_wind_mps: 1, "
                               "sigma_mps: [0.5, 0.4, 0.3], scale_length_m: [10, 9, 8]}"});
  EXPECT_DOUBLE_EQ(e.aero.downwash.coeff_1_N, 100);
  EXPECT_DOUBLE_EQ(e.aero.downwash.coeff_3_m, 0.01);
  EXPECT_DOUBLE_EQ(e.aero.downwash.max_horizontal_m, 3);
  EXPECT_EQ(e.disturbances.wind.turbulence.sigma_mps, Eigen::Vector3d(0.5, 0.4, 0.3));
  EXPECT_EQ(e.disturbances.wind.turbulence.scale_length_m, Eigen::Vector3d(10, 9, 8));
  // every other scenario: everything off
  const Scenario c1 = load_scenario(kRepo / "scenarios" / "case1.yaml");
  EXPECT_FALSE(c1.aero.downwash.enabled);
  EXPECT_FALSE(c1.aero.ground_effect.enabled);
  EXPECT_FALSE(c1.disturbances.wind.turbulence.enabled);
}

TEST(AeroScenario, BadFieldsAreRefusedWithFileFieldAndValue) {
  const std::string file = "downwash3d.yaml (--set ";
  EXPECT_HAS(load_error({"physics.aero.downwash.model=neural_swarm"}),
             "physics.aero.downwash.model: must be one of gym_pybullet_drones, got neural_swarm");
  EXPECT_HAS(load_error({"physics.aero.downwash.model=neural_swarm"}), file);
  EXPECT_HAS(load_error({"physics.aero.downwash.coeff_1_N=-3"}),
             "physics.aero.downwash.coeff_1_N: ");
  EXPECT_HAS(load_error({"physics.aero.downwash.coeff_1_N=-3"}), "got -3");
  EXPECT_HAS(load_error({"physics.aero.downwash.min_vertical_m=0"}),
             "physics.aero.downwash.min_vertical_m: ");
  EXPECT_HAS(load_error({"physics.aero.downwash.strength=2"}), "physics.aero.downwash.strength");
  EXPECT_HAS(load_error({"physics.aero.ground_effect.model=hayden"}),
             "physics.aero.ground_effect.model: must be one of cheeseman_bennett, got hayden");
  EXPECT_HAS(load_error({"physics.aero.ground_effect.min_height_over_radius=0.2"}),
             "physics.aero.ground_effect.min_height_over_radius: must be > 0.25");
  EXPECT_HAS(load_error({"physics.aero.ground_effect.min_height_over_radius=0.2"}), "got 0.2");
  EXPECT_HAS(load_error({"physics.aero.vortex_ring={}"}), "physics.aero.vortex_ring");
  EXPECT_HAS(load_error({"physics.aero=3"}), "physics.aero");
  const std::string t = "disturbances.wind.turbulence=";
  const std::string ok = "model: dryden, mean_wind_mps: 2, ";
  EXPECT_HAS(load_error({t + "{model: von_karman, mean_wind_mps: 2, wind_at_6m_mps: 5, "
                             "altitude_m: 2}"}),
             "disturbances.wind.turbulence.model: must be one of dryden, got von_karman");
  EXPECT_HAS(load_error({t + "{mean_wind_mps: 2, wind_at_6m_mps: 5, altitude_m: 2}"}),
             "disturbances.wind.turbulence.model");
  EXPECT_HAS(load_error({t + "{model: dryden, mean_wind_mps: -1, wind_at_6m_mps: 5, "
                             "altitude_m: 2}"}),
             "disturbances.wind.turbulence.mean_wind_mps: must be > 0");
  EXPECT_HAS(load_error({t + "{" + ok + "sigma_mps: [1, -0.5, 1], scale_length_m: [1, 1, 1]}"}),
             "disturbances.wind.turbulence.sigma_mps: component v must be in [0, 20], got [1, "
             "-0.5, 1]");
  EXPECT_HAS(load_error({t + "{" + ok + "sigma_mps: [1, 1, 1], scale_length_m: [1, 0, 1]}"}),
             "disturbances.wind.turbulence.scale_length_m: component v must be in [0.01");
  EXPECT_HAS(load_error({t + "{" + ok + "sigma_mps: [1, 1], scale_length_m: [1, 1, 1]}"}),
             "disturbances.wind.turbulence.sigma_mps");
  EXPECT_HAS(load_error({t + "{" + ok + "wind_at_6m_mps: -2, altitude_m: 2}"}),
             "disturbances.wind.turbulence.wind_at_6m_mps: ");
  EXPECT_HAS(load_error({t + "{" + ok + "wind_at_6m_mps: 5, altitude_m: 500}"}),
             "disturbances.wind.turbulence.altitude_m: must be in (0, 304.8] m");
  EXPECT_HAS(load_error({t + "{" + ok + "wind_at_6m_mps: 5}"}),
             "disturbances.wind.turbulence.altitude_m");
  EXPECT_HAS(load_error({t + "{" + ok +
                         "wind_at_6m_mps: 5, altitude_m: 2, sigma_mps: [1, 1, 1], "
                         "scale_length_m: [1, 1, 1]}"}),
             "give either sigma_mps and scale_length_m, or wind_at_6m_mps and altitude_m");
  EXPECT_HAS(load_error({t + "{model: dryden, mean_wind_mps: 2}"}),
             "disturbances.wind.turbulence: needs sigma_mps and scale_length_m");
  EXPECT_HAS(load_error({t + "{model: dryden, mean_wind_mps: 45, wind_at_6m_mps: 30, "
                             "altitude_m: 2}"}),
             "disturbances.wind.turbulence.mean_wind_mps: with 3 sigma of gust");
  EXPECT_HAS(load_error({t + "{" + ok + "wind_at_6m_mps: 5, altitude_m: 2, gusty: true}"}),
             "disturbances.wind.turbulence.gusty");
}
