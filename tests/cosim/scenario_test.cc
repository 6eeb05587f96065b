// Scenario loading and validation: every file in scenarios/ loads with every variant, and bad
// input is refused before any run with a message naming the file, the field path and the value.
#include "cosim/scenario.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "cosim/run.h"

namespace fs = std::filesystem;
using namespace skein::cosim;

namespace {

const fs::path kRepo = SKEIN_SOURCE_DIR;

// A fresh folder under the system temp dir (unique per test).
fs::path temp_dir(const std::string& name) {
  std::random_device rd;
  fs::path d =
      fs::temp_directory_path() / ("skein_cosim_test_" + name + "_" + std::to_string(rd()));
  fs::create_directories(d);
  return d;
}

LoadOptions variant(const std::string& v) {
  LoadOptions lo;
  lo.variant = v;
  return lo;
}

// A small valid scenario; `edit` replaces a line of it to make one thing wrong.
std::string base_yaml() {
  return R"(name: tiny
dims: 2
altitude_m: 1.0
workspace: {min_m: [-5, -5, 0], max_m: [10, 5, 5]}
physics: {step_s: 0.0025}
duration_s: 2
vehicles:
  - {name: leader, position_m: [0, 0]}
  - {name: wing, position_m: [0, -1]}
controller:
  update_sequence: [leader, wing]
  tick_s: 0.1
  horizon: 3
obstacles:
  - {name: block, mesh: obstacles/box_prism.obj, position_m: [4, 0, 0]}
groups:
  - {name: fleet, leader: leader, members: [wing], shape: line, spacing_m: 1.0, target_m: [8, 0]}
)";
}

fs::path write(const fs::path& dir, const std::string& text, const std::string& name = "s.yaml") {
  fs::path p = dir / name;
  std::ofstream(p) << text;
  return p;
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << "test bug: '" << from << "' not in the base scenario";
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

// Loads and returns the error message ("" if it loaded).
std::string load_error(const fs::path& file, const LoadOptions& opt = {}) {
  try {
    load_scenario(file, opt);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ScenarioFiles, EveryFileAndVariantLoads) {
  int files = 0;
  for (const auto& e : fs::directory_iterator(kRepo / "scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    ++files;
    SCOPED_TRACE(e.path().string());
    Scenario base = load_scenario(e.path());
    EXPECT_FALSE(base.vehicles.empty());
    EXPECT_EQ(base.total_steps % 1, 0);
    for (const auto& v : list_variants(e.path())) {
      LoadOptions lo;
      lo.variant = v;
      Scenario s = load_scenario(e.path(), lo);
      EXPECT_EQ(s.variant, v);
      EXPECT_FALSE(describe(s).empty());
    }
  }
  EXPECT_GE(files, 6);
}

TEST(ScenarioFiles, PaperSetupIsWhatTheFilesSay) {
  // Sec. 6: tick 0.1 s, N = 3, |v| <= 5 m/s, d_safe 0.5 m, d_com 10 m, Q = I, R = 0.1 I; except
  // the horizons the hover terminal ingredient needs to keep the pace, each said in its file:
  // case 3 N = 10 (2 s), case 6 N = 5
  const int horizon[] = {3, 3, 10, 3, 3, 5};
  for (int c = 1; c <= 6; ++c) {
    Scenario s = load_scenario(kRepo / "scenarios" / ("case" + std::to_string(c) + ".yaml"));
    SCOPED_TRACE(s.name);
    EXPECT_DOUBLE_EQ(s.controller.tick_s, 0.1);
    EXPECT_EQ(s.controller.horizon, horizon[c - 1]);
    EXPECT_DOUBLE_EQ(s.controller.limits.v_max_mps, 5.0);
    EXPECT_DOUBLE_EQ(s.controller.d_safe_m, 0.5);
    EXPECT_DOUBLE_EQ(s.controller.d_com_m, 10.0);
    EXPECT_TRUE(skein::controller::target_weight(s.controller)
                    .isApprox(Eigen::MatrixXd::Identity(s.dims, s.dims)));
    // case 4's main variant: q_formation 0.25 for issue 10's target time (its header says why);
    // its without_constraint variant keeps the paper's I (below)
    const double q_l = c == 4 ? 0.25 : 1.0;
    EXPECT_TRUE(skein::controller::formation_weight(s.controller)
                    .isApprox(q_l * Eigen::MatrixXd::Identity(s.dims, s.dims)));
    EXPECT_TRUE(skein::controller::input_weight(s.controller)
                    .isApprox(0.1 * Eigen::MatrixXd::Identity(s.dims, s.dims)));
    EXPECT_EQ(s.steps_per_tick, 40);  // 400 Hz physics
  }
  Scenario c4 = load_scenario(kRepo / "scenarios/case4.yaml", variant("without_constraint"));
  EXPECT_TRUE(
      skein::controller::formation_weight(c4.controller).isApprox(Eigen::MatrixXd::Identity(2, 2)));
  Scenario c5 = load_scenario(kRepo / "scenarios/case5.yaml", variant("multiplexed"));
  EXPECT_EQ(c5.controller.update_sequence.text(), "1,2,1,3");
  EXPECT_EQ(c5.controller.update_sequence.text(c5.vehicle_names()).substr(0, 7), "leader,");
  ASSERT_EQ(c5.controller.timeline.size(), 1u);
  EXPECT_EQ(c5.controller.timeline[0].tick, 13);  // re-targeted at 1.3 s
}

TEST(ScenarioFiles, VariantsOverrideTheBase) {
  Scenario robust = load_scenario(kRepo / "scenarios/case3.yaml", variant("robust"));
  Scenario nominal = load_scenario(kRepo / "scenarios/case3.yaml", variant("nominal"));
  EXPECT_TRUE(robust.controller.robust);
  EXPECT_FALSE(nominal.controller.robust);
  EXPECT_TRUE(robust.controller.terminal_hold_set);          // the hover ingredient: the guarantee
  EXPECT_FALSE(nominal.controller.terminal_hold_set);        // the paper's nominal MPC
  EXPECT_GT(robust.controller.disturbance.w_bar.size(), 2);  // W with its velocity part
  EXPECT_EQ(robust.disturbances.seed, nominal.disturbances.seed);  // same disturbance sequence
  Scenario with = load_scenario(kRepo / "scenarios/case4.yaml", variant("with_constraint"));
  Scenario without = load_scenario(kRepo / "scenarios/case4.yaml", variant("without_constraint"));
  EXPECT_TRUE(with.controller.popup_constraint);
  EXPECT_FALSE(without.controller.popup_constraint);
  EXPECT_FALSE(with.obstacles.at(0).known_in_advance);
}

TEST(ScenarioValidation, BaseIsValid) {
  fs::path d = temp_dir("base");
  EXPECT_EQ(load_error(write(d, base_yaml())), "");
}

TEST(ScenarioValidation, MissingMeshNamesFieldAndFile) {
  fs::path d = temp_dir("mesh");
  fs::path f =
      write(d, replace(base_yaml(), "obstacles/box_prism.obj", "obstacles/no_such_mesh.obj"));
  std::string e = load_error(f);
  EXPECT_NE(e.find(f.string() + ": obstacles[0].mesh: mesh file not found"), std::string::npos)
      << e;
  EXPECT_NE(e.find("no_such_mesh.obj"), std::string::npos) << e;
}

TEST(ScenarioValidation, ObstacleOverlappingAStartIsRefused) {
  fs::path d = temp_dir("overlap");
  fs::path f = write(d, replace(base_yaml(), "position_m: [4, 0, 0]", "position_m: [0.2, -1, 0]"));
  std::string e = load_error(f);
  EXPECT_NE(e.find("obstacles[0]"), std::string::npos) << e;
  EXPECT_NE(e.find("overlaps vehicle 'wing' at its start"), std::string::npos) << e;
}

TEST(ScenarioValidation, TargetOutsideTheWorkspace) {
  fs::path d = temp_dir("target");
  fs::path f = write(d, replace(base_yaml(), "target_m: [8, 0]", "target_m: [80, 0]"));
  std::string e = load_error(f);
  EXPECT_NE(e.find("groups[0].target_m: target is outside the workspace"), std::string::npos) << e;
  EXPECT_NE(e.find("got [80, 0]"), std::string::npos) << e;
}

TEST(ScenarioValidation, UpdateSequenceNamingAMissingVehicle) {
  fs::path d = temp_dir("seq");
  fs::path f = write(d, replace(base_yaml(), "update_sequence: [leader, wing]",
                                "update_sequence: [leader, wingman7]"));
  std::string e = load_error(f);
  EXPECT_NE(
      e.find(
          "controller.update_sequence[1]: names no vehicle (vehicles: leader, wing), got wingman7"),
      std::string::npos)
      << e;
}

TEST(ScenarioValidation, UpdateSequenceThatNeverUpdatesAVehicle) {
  fs::path d = temp_dir("seq2");
  fs::path f = write(
      d, replace(base_yaml(), "update_sequence: [leader, wing]", "update_sequence: [leader]"));
  std::string e = load_error(f);
  EXPECT_NE(
      e.find("controller.update_sequence: update_sequence = leader: never updates vehicle 'wing'"),
      std::string::npos)
      << e;
}

TEST(ScenarioValidation, MalformedValues) {
  fs::path d = temp_dir("malformed");
  {
    std::string e =
        load_error(write(d, replace(base_yaml(), "horizon: 3", "horizon: 0"), "a.yaml"));
    EXPECT_NE(e.find("a.yaml: controller.horizon: must be in [1, 50], got 0"), std::string::npos)
        << e;
  }
  {
    std::string e =
        load_error(write(d, replace(base_yaml(), "horizon: 3", "horizon: three"), "b.yaml"));
    EXPECT_NE(e.find("controller.horizon: must be an integer, got three"), std::string::npos) << e;
  }
  {
    std::string e = load_error(write(
        d, replace(base_yaml(), "position_m: [0, -1]", "position_m: [0, -1, 2, 3]"), "c.yaml"));
    EXPECT_NE(e.find("vehicles[1].position_m: must have 2 numbers, got [0, -1, 2, 3]"),
              std::string::npos)
        << e;
  }
  {
    // the physics step must divide the tick exactly
    std::string e =
        load_error(write(d, replace(base_yaml(), "step_s: 0.0025", "step_s: 0.003"), "d.yaml"));
    EXPECT_NE(e.find("controller.tick_s: must be a whole multiple of physics.step_s"),
              std::string::npos)
        << e;
  }
  {
    std::string e = load_error(write(d, "name: [unclosed\n", "e.yaml"));
    EXPECT_NE(e.find("e.yaml: not valid YAML"), std::string::npos) << e;
  }
}

TEST(ScenarioValidation, PlanAccelerationAboveTheAutopilotClampIsRefused) {
  // The plan's |a| bound is what the autopilot must deliver: above its clamp the model (and the
  // robust margins) promise what the vehicle cuts off.
  fs::path d = temp_dir("accel_clamp");
  {
    std::string e = load_error(
        write(d, replace(base_yaml(), "  horizon: 3", "  horizon: 3\n  limits: {a_max_mps2: 8}"),
              "a.yaml"));
    EXPECT_NE(e.find("a.yaml: controller.limits.a_max_mps2: exceeds vehicle 'leader''s "
                     "autopilot.max_accel_mps2 (6 m/s^2)"),
              std::string::npos)
        << e;
    EXPECT_NE(e.find("got 8"), std::string::npos) << e;
  }
  {
    // unset, the bound is the fleet's smallest clamp
    Scenario s = load_scenario(write(d,
                                     replace(base_yaml(), "{name: wing, position_m: [0, -1]}",
                                             "{name: wing, position_m: [0, -1], autopilot: "
                                             "{max_accel_mps2: 4}}"),
                                     "b.yaml"));
    EXPECT_DOUBLE_EQ(s.controller.limits.a_max_mps2, 4.0);
    EXPECT_DOUBLE_EQ(load_scenario(write(d, base_yaml(), "b2.yaml")).controller.limits.a_max_mps2,
                     6.0);
  }
  {
    // raising both together is accepted
    std::string e = load_error(write(
        d,
        replace(replace(base_yaml(), "  horizon: 3", "  horizon: 3\n  limits: {a_max_mps2: 8}"),
                "vehicles:\n", "vehicle_defaults: {autopilot: {max_accel_mps2: 9}}\nvehicles:\n"),
        "c.yaml"));
    EXPECT_EQ(e, "");
  }
}

TEST(ScenarioValidation, UnknownKeysAreErrors) {
  fs::path d = temp_dir("unknown");
  std::string e =
      load_error(write(d, replace(base_yaml(), "horizon: 3", "horizon: 3\n  horizn: 4")));
  EXPECT_NE(e.find("controller.horizn: unknown key"), std::string::npos) << e;
  e = load_error(write(d, base_yaml() + "colour: red\n", "top.yaml"));
  EXPECT_NE(e.find("top.yaml: colour: unknown key"), std::string::npos) << e;
}

TEST(ScenarioValidation, SetOverridesUseTheSameValidation) {
  fs::path d = temp_dir("set");
  fs::path f = write(d, base_yaml());
  LoadOptions lo;
  lo.overrides = {"controller.horizon=0"};
  std::string e = load_error(f, lo);
  EXPECT_NE(e.find("(--set controller.horizon=0): controller.horizon: must be in [1, 50], got 0"),
            std::string::npos)
      << e;
  lo.overrides = {"controller.horizn=4"};
  e = load_error(f, lo);
  EXPECT_NE(e.find("controller.horizn: unknown key"), std::string::npos) << e;
  // by name into a list, and a valid override takes effect
  lo.overrides = {"vehicles.wing.position_m=[1, -1]", "controller.horizon=5"};
  Scenario s = load_scenario(f, lo);
  EXPECT_DOUBLE_EQ(s.vehicles[1].position_m.x(), 1.0);
  EXPECT_EQ(s.controller.horizon, 5);
  lo.overrides = {"controller.horizon"};
  e = load_error(f, lo);
  EXPECT_NE(e.find("expected key.path=value"), std::string::npos) << e;
}

TEST(ScenarioValidation, UnknownVariantListsTheKnownOnes) {
  LoadOptions lo;
  lo.variant = "robustt";
  std::string e = load_error(kRepo / "scenarios/case3.yaml", lo);
  EXPECT_NE(e.find("no such variant (defined: robust, nominal)"), std::string::npos) << e;
}

TEST(ScenarioValidation, TimelineChecksGroupsAndTicks) {
  fs::path d = temp_dir("timeline");
  std::string y =
      base_yaml() + "timeline:\n  - at_s: 0.55\n    set_target: {group: fleet, target_m: [5, 0]}\n";
  std::string e = load_error(write(d, y, "a.yaml"));
  EXPECT_NE(e.find("timeline[0].at_s: must be a whole multiple of controller.tick_s"),
            std::string::npos)
      << e;
  y = base_yaml() + "timeline:\n  - at_s: 0.5\n    set_target: {group: flet, target_m: [5, 0]}\n";
  e = load_error(write(d, y, "b.yaml"));
  EXPECT_NE(
      e.find("timeline[0].set_target.group: names no group at this time (groups: fleet), got flet"),
      std::string::npos)
      << e;
}

TEST(OutputFolder, ExistingNonEmptyFolderIsRefusedWithoutOverwrite) {
  fs::path d = temp_dir("out");
  std::ofstream(d / "summary.json") << "{}";
  try {
    prepare_output_dir(d, false);
    FAIL() << "expected a refusal";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("output folder exists and is not empty (pass --overwrite"),
              std::string::npos)
        << e.what();
  }
  std::ofstream(d / "notes.txt") << "mine";
  EXPECT_NO_THROW(prepare_output_dir(d, true));
  EXPECT_FALSE(fs::exists(d / "summary.json"));  // a previous run's file is removed
  EXPECT_TRUE(fs::exists(d / "notes.txt"));      // anything else is left alone
  EXPECT_NO_THROW(prepare_output_dir(d / "fresh" / "nested", false));
}

TEST(FormationShapes, TheFileFillsTheControllersOneDescription) {
  // named shapes are the controller's own (formation_tree.h); a custom shape's offsets are from the
  // leader, so every wingman's parent is the leader and L is the offset
  fs::path d = temp_dir("shapes");
  std::string y = base_yaml();
  const auto at = y.find("groups:");
  ASSERT_NE(at, std::string::npos);
  y = y.substr(0, at) +
      "groups:\n  - {name: fleet, leader: leader, members: [wing], shape: custom, separations_m: "
      "{wing: [-1, 2]}}\n";
  const Scenario s = load_scenario(write(d, y, "c.yaml"));
  ASSERT_EQ(s.controller.groups.size(), 1u);
  const auto& f = s.controller.groups[0].formation;
  EXPECT_EQ(f.shape, skein::controller::FormationShape::custom);
  ASSERT_EQ(f.parents, std::vector<int>{0});
  EXPECT_TRUE(f.separations_m[0].isApprox(Eigen::Vector2d(-1, 2)));
  const auto tree = skein::controller::build_formation_tree(s.controller.groups[0], 2, 2);
  EXPECT_TRUE(tree.offset_from_leader(1).isApprox(Eigen::Vector2d(-1, 2)));
  // Case 5: a line with spacing 3 puts the wingmen at (0, -3) and (0, -6) from the leader
  const Scenario c5 = load_scenario(kRepo / "scenarios/case5.yaml", variant("multiplexed"));
  const auto t5 = skein::controller::build_formation_tree(c5.controller.groups[0], 2, 3);
  EXPECT_NEAR(t5.offset_from_leader(1)(1), -3.0, 1e-12);
  EXPECT_NEAR(t5.offset_from_leader(2)(1), -6.0, 1e-12);
  EXPECT_EQ(t5.parent_of(2), 1);
}

// The lag state's fields (robust_design.md §9.2): each bad value refused by the file, field and
// value; the shipped robust variant of case 3 flies it (state [p; v; a]).
TEST(ScenarioLoad, LagStateFieldsAreCheckedByName) {
  const fs::path f = kRepo / "scenarios" / "case3.yaml";
  auto err = [&](const std::vector<std::string>& overrides) {
    LoadOptions opt;
    opt.variant = "robust";
    opt.overrides = overrides;
    opt.check_meshes = false;
    return load_error(f, opt);
  };
  LoadOptions ok;
  ok.variant = "robust";
  ok.check_meshes = false;
  const Scenario sc = load_scenario(f, ok);
  for (const auto& v : sc.vehicles) {
    EXPECT_EQ(v.controller.model.lag_s, 0.045);
    EXPECT_EQ(v.controller.model.state_size(), 6);
  }
  EXPECT_EQ(sc.controller.disturbance.D.rows(), 6);
  const auto expect_has = [](const std::string& e, std::initializer_list<const char*> parts) {
    EXPECT_NE(e.find("case3.yaml"), std::string::npos) << e;
    for (const char* p : parts) EXPECT_NE(e.find(p), std::string::npos) << "'" << p << "' in " << e;
  };
  expect_has(err({"vehicle_defaults.model.lag_s=-0.01"}), {"model.lag_s", "-0.01"});
  expect_has(err({"vehicle_defaults.model.lag_s=2"}), {"model.lag_s", "[0, 1]", "2"});
  expect_has(err({"vehicle_defaults.model.lag_s=fast"}), {"model.lag_s", "fast"});
  // an a residual without the lag state has nothing to act on
  expect_has(err({"vehicle_defaults.model.lag_s=0"}), {"residual_a_mps2", "needs the lag state"});
  expect_has(err({"controller.robust.residual_a_mps2=50"}),
             {"residual_a_mps2", "more than twice", "50"});
  expect_has(err({"controller.robust.residual_a_mps2=-1"}), {"residual_a_mps2", "-1"});
  // one W for the fleet: every vehicle's model the same
  expect_has(err({"vehicles.1.model={lag_s: 0.03}"}), {"one autopilot model", "wingman"});
}

// The tube's gains (robust_design.md §9.3): into every vehicle's model; refused by the setting
// when unstable, out of bounds, an acceleration gain without the lag state, or a centralized run.
TEST(ScenarioLoad, TubeGainsAreCheckedByName) {
  const fs::path f = kRepo / "scenarios" / "case3.yaml";
  LoadOptions ok;
  ok.variant = "robust";
  ok.check_meshes = false;
  const Scenario sc = load_scenario(f, ok);
  for (const auto& v : sc.vehicles) {
    EXPECT_EQ(v.controller.model.feedback_p, -1.0);
    EXPECT_EQ(v.controller.model.feedback_v, -0.45);
    EXPECT_EQ(v.controller.model.feedback_tick_s, sc.controller.tick_s);
  }
  auto err = [&](const std::vector<std::string>& overrides) {
    LoadOptions opt = ok;
    opt.overrides = overrides;
    return load_error(f, opt);
  };
  const auto expect_has = [](const std::string& e, std::initializer_list<const char*> parts) {
    EXPECT_NE(e.find("case3.yaml"), std::string::npos) << e;
    for (const char* p : parts) EXPECT_NE(e.find(p), std::string::npos) << "'" << p << "' in " << e;
  };
  expect_has(err({"controller.tube.gain_v=5"}), {"controller.tube", "unstable", "spectral radius"});
  expect_has(err({"controller.tube.gain_p=1.5"}), {"tube.gain_p", "[-10, 0.99]", "1.5"});
  expect_has(err({"controller.tube.gain_v=nan"}), {"tube.gain_v"});
  expect_has(err({"vehicle_defaults.model.lag_s=0", "controller.robust.residual_a_mps2=0",
                  "controller.tube.gain_a=0.1"}),
             {"tube.gain_a", "needs the lag state"});
  expect_has(err({"controller.scheme=centralized"}), {"controller.tube", "decentralized"});
  // the nominal variant flies without it, as it always did
  LoadOptions nom = ok;
  nom.variant = "nominal";
  const Scenario n = load_scenario(f, nom);
  EXPECT_FALSE(n.vehicles.front().controller.model.has_feedback());
  EXPECT_FALSE(n.vehicles.front().controller.model.has_lag());
}
