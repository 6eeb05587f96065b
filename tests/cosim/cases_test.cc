// The paper's six cases (mission.md) end to end, headless: Bullet physics, the MPC on ticks, FCL
// ground truth every physics step. Assertions are on what FCL and the logs say, not on what the
// controller believes. These depend on the MPC (controller/formation_controller.*).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include "cosim/cosim.h"
#include "cosim/run.h"
#include "cosim/scenario.h"
#include "tests/cosim/scenario_test_support.h"

namespace fs = std::filesystem;
using namespace skein::cosim;

namespace {

const fs::path kRepo = SKEIN_SOURCE_DIR;

Scenario load(const std::string& file, const std::string& variant = "",
              std::vector<std::string> sets = {}) {
  return skein::cosim::testing::load_repo_scenario(file, variant, std::move(sets));
}

RunMetrics simulate(const Scenario& s) {
  CoSimulation sim(s);
  return sim.run();
}

std::string failures(const RunMetrics& m) {
  std::string s;
  for (const auto& f : m.failures) s += "\n  - " + f;
  return s;
}

// Zero FCL collisions and every target reached within tolerance and deadline. Infeasible solves
// (with the controller's fallback) are printed, and required to be none where asked (cases 1, 2,
// 4, 5, 6 on their files' seed: their seed populations are clean, cases_sweep_slow_test.cc).
void expect_clean_success(const RunMetrics& m, bool require_no_infeasible = false) {
  EXPECT_EQ(m.collisions, 0) << "FCL collisions" << failures(m);
  EXPECT_TRUE(m.all_targets_reached) << failures(m);
  if (require_no_infeasible) {
    EXPECT_EQ(m.infeasible_solves, 0) << failures(m);
  }
  std::printf(
      "  %lld solves, %lld infeasible, %lld collisions, min clearance v-o %.3f m v-v %.3f m\n",
      static_cast<long long>(m.solves), static_cast<long long>(m.infeasible_solves),
      static_cast<long long>(m.collisions), m.min_clearance_vehicle_obstacle_m,
      m.min_clearance_vehicle_vehicle_m);
  EXPECT_GT(m.solves, 0);
  EXPECT_EQ(m.autopilot_refused_steps, 0);
}

int collisions_between(const CoSimulation& sim, const std::string& vehicle,
                       const std::string& obstacle) {
  int n = 0;
  const auto& sc = sim.scenario();
  for (const auto& e : sim.events())
    if (e.kind == RunEventKind::collision && e.other_kind == CollisionWith::obstacle &&
        sc.vehicles[e.vehicle].name == vehicle && sc.obstacles[e.other].name == obstacle)
      ++n;
  return n;
}

}  // namespace

TEST(Case1, TriangleObstacleZeroCollisionsTargetReached) {
  expect_clean_success(simulate(load("case1.yaml")), true);
}

TEST(Case2, SplitZeroCollisionsBothTargetsReached) {
  RunMetrics m = simulate(load("case2.yaml"));
  expect_clean_success(m, true);  // the former infeasible solve after the split is gone
  ASSERT_EQ(m.targets.size(), 2u);
}

// Case 3 on a handful of kick sequences (the population claim, seeds 1-200 and 1-1000, is
// tests/cosim/case3_sweep_slow_test.cc and docs/results.md): the robust controller never loses
// feasibility, never collides and reaches both targets; the paper's nominal one fails on some.
TEST(Case3, RobustCleanOnSeedsNominalFailsOnSome) {
  int nominal_failed = 0;
  for (int seed = 1; seed <= 12; ++seed) {
    const std::vector<std::string> sets = {"disturbances.seed=" + std::to_string(seed)};
    if (seed <= 4) {
      RunMetrics r = simulate(load("case3.yaml", "robust", sets));
      std::printf("case3 seed %d robust:", seed);
      expect_clean_success(r, /*require_no_infeasible=*/true);
    }
    RunMetrics n = simulate(load("case3.yaml", "nominal", sets));
    if (n.collisions > 0 || n.infeasible_solves > 0 || !n.all_targets_reached) ++nominal_failed;
  }
  std::printf("case3 nominal: %d of seeds 1-12 collide, lose feasibility or miss a target\n",
              nominal_failed);
  EXPECT_GE(nominal_failed, 1);
}

TEST(Case4, WithoutTheSpatialHorizonTheLeaderHitsThePillar) {
  Scenario without = load("case4.yaml", "without_constraint");
  CoSimulation sim(without);
  RunMetrics m = sim.run();
  EXPECT_GE(collisions_between(sim, "leader", "pillar"), 1) << "FCL should report the leader in it";
  // the solid world: it crashes there, falls and never reaches its target (what the file expects)
  ASSERT_EQ(m.crashes.size(), 1u);
  EXPECT_EQ(without.vehicles[static_cast<std::size_t>(m.crashes[0].vehicle)].name, "leader");
  EXPECT_EQ(m.crashes[0].with_kind, CollisionWith::obstacle);
  EXPECT_EQ(without.obstacles[static_cast<std::size_t>(m.crashes[0].with)].name, "pillar");
  EXPECT_FALSE(m.all_targets_reached);
  EXPECT_TRUE(m.success) << failures(m);
}

TEST(Case4, WithTheSpatialHorizonNoCollision) {
  expect_clean_success(simulate(load("case4.yaml", "with_constraint")), true);
}

TEST(Case5, MultiplexedLeaderReachesTarget2Earlier) {
  RunMetrics mux = simulate(load("case5.yaml", "multiplexed"));
  RunMetrics sim = simulate(load("case5.yaml", "simultaneous"));
  ASSERT_EQ(mux.targets.size(), 1u);
  ASSERT_EQ(sim.targets.size(), 1u);
  ASSERT_TRUE(mux.targets[0].reached_s.has_value()) << failures(mux);
  ASSERT_TRUE(sim.targets[0].reached_s.has_value()) << failures(sim);
  const double t_mux = *mux.targets[0].reached_s, t_sim = *sim.targets[0].reached_s;
  std::printf(
      "case5: leader at target 2 after %.4f s with (1,2,1,3), %.4f s simultaneous (%.0f ms "
      "earlier)\n",
      t_mux, t_sim, 1e3 * (t_sim - t_mux));
  // "measurably": at least one physics step per 0.1 s tick of difference (40 steps = 0.1 s)
  EXPECT_LT(t_mux, t_sim - 0.05);
  EXPECT_EQ(mux.collisions, 0);
  EXPECT_EQ(sim.collisions, 0);
  EXPECT_EQ(mux.infeasible_solves, 0);
  EXPECT_EQ(sim.infeasible_solves, 0);
}

TEST(Case6, ThreeDimensionalZeroCollisions) {
  expect_clean_success(simulate(load("case6.yaml")), true);
}

TEST(Fleet10, TwoPerTickZeroCollisions) { expect_clean_success(simulate(load("fleet10.yaml"))); }

TEST(Determinism, SameSeedSameTrajectoryHash) {
  // kicks switched on so the run's RNG is exercised; short run
  std::vector<std::string> sets = {"disturbances.kicks={bound_m: 0.2, every_ticks: 3}",
                                   "disturbances.seed=11"};
  Scenario s = load("case5.yaml", "multiplexed", sets);
  RunMetrics a = simulate(s);
  RunMetrics b = simulate(s);
  EXPECT_EQ(a.trajectory_hash, b.trajectory_hash);
  EXPECT_EQ(a.trajectory_hash.size(), 16u);
  sets.back() = "disturbances.seed=12";
  RunMetrics c = simulate(load("case5.yaml", "multiplexed", sets));
  EXPECT_NE(a.trajectory_hash, c.trajectory_hash) << "a different seed must change the kicks";
}

TEST(RunOutputs, OneFolderWithEveryFile) {
  std::random_device rd;
  fs::path out = fs::temp_directory_path() / ("skein_cosim_run_" + std::to_string(rd()));
  Scenario s = load("case5.yaml", "multiplexed");
  RunOptions ro;
  ro.out_dir = out;
  ro.render = false;
  ro.quiet = true;
  RunResult r = run_scenario(s, ro);
  for (const char* f : {"trajectory.csv", "commands.csv", "solves.csv", "events.jsonl",
                        "summary.json", "disturbances.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream sum(out / "summary.json");
  std::string text((std::istreambuf_iterator<char>(sum)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"trajectory_hash\": \"" + r.metrics.trajectory_hash + "\""),
            std::string::npos);
  EXPECT_NE(text.find("\"real_time_factor\""), std::string::npos);
  // trajectory.csv: header + one row per vehicle per 10 steps (+ the initial state)
  std::ifstream traj(out / "trajectory.csv");
  int lines = 0;
  for (std::string l; std::getline(traj, l);) ++lines;
  EXPECT_EQ(lines, 1 + 3 * (static_cast<int>(s.total_steps / 10) + 1));
  // clearances.csv: the same samples, one column per obstacle, and the formation errors whose
  // mean and max the summary reports
  std::ifstream cl(out / "clearances.csv");
  std::string header;
  std::getline(cl, header);
  std::string want =
      "step,time_s,vehicle,name,formation_error_m,nearest_vehicle,"
      "nearest_vehicle_clearance_m";
  for (std::size_t o = 0; o < s.obstacles.size(); ++o)
    want += ",obstacle" + std::to_string(o) + "_clearance_m";
  EXPECT_EQ(header, want);
  int rows = 0, wingman_rows = 0;
  double err_sum = 0.0, err_max = 0.0;
  for (std::string l; std::getline(cl, l); ++rows) {
    std::vector<std::string> f;
    std::stringstream ls(l);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    ASSERT_EQ(f.size(), 7 + s.obstacles.size()) << l;
    if (f[4] == "nan") continue;
    ++wingman_rows;
    err_sum += std::stod(f[4]);
    err_max = std::max(err_max, std::stod(f[4]));
  }
  EXPECT_EQ(rows, lines - 1);
  ASSERT_GT(wingman_rows, 0);
  EXPECT_NEAR(err_sum / wingman_rows, r.metrics.formation_error_mean_m, 1e-9);
  EXPECT_EQ(err_max, r.metrics.formation_error_max_m);
  // a second run into the same folder is refused without --overwrite, before anything runs
  EXPECT_THROW(run_scenario(s, ro), std::invalid_argument);
  ro.overwrite = true;
  EXPECT_NO_THROW(run_scenario(s, ro));
  fs::remove_all(out);
}

TEST(AllScenarios, EveryFileAndVariantRunsHeadless) {
  // generic: whatever files scenarios/ holds, every variant runs to its end with usable outputs.
  // SKEIN_ALL_SCENARIOS_MAX_S caps each flight (the sanitizer job sets it, CMakePresets.json: its
  // point is the code each file reaches, not the whole mission — fleet100's robust minute alone
  // took over ten minutes there); the run then ends at the cap through CoSimulation::stop().
  const char* cap_env = std::getenv("SKEIN_ALL_SCENARIOS_MAX_S");
  const double cap =
      cap_env == nullptr ? std::numeric_limits<double>::infinity() : std::strtod(cap_env, nullptr);
  ASSERT_GT(cap, 0.0) << "SKEIN_ALL_SCENARIOS_MAX_S=" << cap_env;
  for (const auto& e : fs::directory_iterator(kRepo / "scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    std::vector<std::string> variants = list_variants(e.path());
    if (variants.empty()) variants.push_back("");
    for (const auto& v : variants) {
      SCOPED_TRACE(e.path().filename().string() + " " + v);
      LoadOptions lo;
      lo.variant = v;
      Scenario s = load_scenario(e.path(), lo);
      CoSimulation sim(s);
      RunMetrics m;
      if (cap < s.duration_s) {
        while (sim.time_s() < cap && sim.step()) {
        }
        sim.stop();
        m = sim.run();
        EXPECT_TRUE(sim.done());
        EXPECT_NEAR(m.sim_time_s, sim.time_s(), 1e-9);
        EXPECT_GE(m.sim_time_s, cap - 1e-9);
      } else {
        m = sim.run();
        EXPECT_EQ(sim.physics_step(), s.total_steps);
        EXPECT_NEAR(m.sim_time_s, s.duration_s, 1e-9);
      }
      EXPECT_EQ(m.autopilot_refused_steps, 0);
      EXPECT_EQ(m.trajectory_hash.size(), 16u);
      EXPECT_FALSE(sim.trajectory().empty());
      for (const auto& st : sim.trajectory().back().states)
        EXPECT_TRUE(st.position_W_m.allFinite());
    }
  }
}

TEST(Timeline, SplitMergeReshapeResequenceRunThrough) {
  // every task kind in one run: case 2's split, then merge, set_formation, set_sequence
  std::ifstream in(kRepo / "scenarios/case2.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string extra = R"(  - at_s: 18.0
    merge:
      groups: [group1, group2]
      into: {name: fleet, leader: leader, members: [wingman1, wingman2, wingman3, wingman4], shape: v, spacing_m: 2.0, target_m: [55, -6]}
  - at_s: 24.0
    set_formation: {group: fleet, shape: column, spacing_m: 1.5}
  - at_s: 26.0
    set_sequence: [leader, wingman1, leader, wingman2, leader, wingman3, leader, wingman4]
)";
  // append to the timeline list: before the next top-level key after `timeline:`
  const auto tl = text.find("\ntimeline:");
  ASSERT_NE(tl, std::string::npos);
  auto pos = text.find('\n', tl + 1);
  while (pos != std::string::npos && pos + 1 < text.size() &&
         (text[pos + 1] == ' ' || text[pos + 1] == '\n' || text[pos + 1] == '#'))
    pos = text.find('\n', pos + 1);
  ASSERT_NE(pos, std::string::npos);
  text.insert(pos + 1, extra + "\n");
  std::random_device rd;
  fs::path dir = fs::temp_directory_path() / ("skein_timeline_" + std::to_string(rd()));
  fs::create_directories(dir);
  std::ofstream(dir / "case2_merge.yaml") << text;
  Scenario s = load_scenario(dir / "case2_merge.yaml");
  ASSERT_EQ(s.controller.timeline.size(), 4u);
  CoSimulation sim(s);
  RunMetrics m = sim.run();
  int task_events = 0;
  for (const auto& e : sim.events())
    if (e.kind == RunEventKind::task) ++task_events;
  std::printf(
      "timeline run: %d task events, %lld collisions, %lld infeasible, formation error final %.2f "
      "m\n",
      task_events, static_cast<long long>(m.collisions),
      static_cast<long long>(m.infeasible_solves), m.formation_error_final_m);
  EXPECT_GE(task_events, 4);
  EXPECT_EQ(sim.physics_step(), s.total_steps);
  EXPECT_EQ(m.autopilot_refused_steps, 0);
  fs::remove_all(dir);
}

TEST(Schemes, DirectFliesTheFormationWithoutTheMpcAndTheLoopReadsItsGroups) {
  // the direct baseline lives in the controller; the loop keeps no task state of its own, so the
  // split of case 2 and the formation error come from the controller's trees
  // (robust off: the direct baseline solves no MPC, and case 2's W is identified for its 0.5 s
  // MPC steps, not for direct's every-tick updates, for which no hover set exists)
  Scenario s =
      load("case2.yaml", "", {"controller.scheme=direct", "controller.robust.enabled=false"});
  CoSimulation sim(s);
  const RunMetrics m = sim.run();
  EXPECT_EQ(m.solves, 0);  // no MPC
  int tasks = 0;
  for (const auto& e : sim.events()) tasks += e.kind == RunEventKind::task;
  EXPECT_GE(tasks, 1);  // the split
  // the leader moved most of the way to its first target (direct flies at ≈ v_max, no avoidance)
  const auto& last = sim.trajectory().back().states[0].position_W_m;
  EXPECT_GT(last.x(), 20.0);
  EXPECT_LT(m.formation_error_max_m, 50.0);
  EXPECT_GT(m.formation_error_mean_m, 0.0);
}

// The issue's L-prism (flown as its convex hull) in place of case 2's hexagon, unrotated: its flat
// left face stands across wingman1's straight line to its slot. With the formation cost alone the
// wingman comes to rest against the face and the leader, whose connectivity to it is latched,
// waits 9 m ahead for the rest of the run; a wingman at rest with its slot hidden follows the
// cost-to-go to the slot (controller.cost_to_go.wingmen), goes round, and the leader arrives.
TEST(Obstacles, AWingmanStoppedBehindAFaceGoesRoundItAndTheLeaderArrives) {
  const std::string mesh = (kRepo / "tools/hostile_inputs/cases/l_prism.obj").string();
  for (int seed : {5, 17}) {
    const std::vector<std::string> sets = {"obstacles.0.mesh=" + mesh,
                                           "obstacles.0.scale=[4, 4, 1]",
                                           "disturbances.seed=" + std::to_string(seed)};
    std::printf("case 2, L-prism, seed %d:", seed);
    expect_clean_success(simulate(load("case2.yaml", "", sets)), /*require_no_infeasible=*/true);
    if (seed != 5) continue;
    std::vector<std::string> off = sets;
    off.push_back("controller.cost_to_go.wingmen=false");
    const RunMetrics m = simulate(load("case2.yaml", "", off));
    EXPECT_EQ(m.collisions, 0) << failures(m);
    ASSERT_EQ(m.targets.size(), 2u);
    EXPECT_FALSE(m.targets[0].reached_s.has_value())
        << "without the wingmen's cost-to-go the leader should stall";
  }
}

TEST(Obstacles, APlanarScenarioFliesAnyConvexMeshByItsFootprint) {
  // a skewed octahedron is no vertical prism: the planar controller avoids its footprint over the
  // vehicles' altitude band; FCL checks the real 3D shape
  std::ifstream in(kRepo / "scenarios/case1.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::random_device rd;
  fs::path dir = fs::temp_directory_path() / ("skein_octa_" + std::to_string(rd()));
  fs::create_directories(dir);
  std::ofstream(dir / "c1.yaml") << text;
  LoadOptions lo;
  lo.overrides = {"obstacles.0.mesh=skew_octahedron.obj", "obstacles.0.scale=[2.5, 2.5, 2.5]",
                  "obstacles.0.position_m=[12, 0, 1.0]"};
  Scenario s = load_scenario(dir / "c1.yaml", lo);
  ASSERT_FALSE(s.obstacles.empty());
  ASSERT_FALSE(s.obstacles[0].polytope_W->is_vertical_prism(1e-6));
  CoSimulation sim(s);
  const RunMetrics m = sim.run();
  std::printf("skew octahedron in case 1: %lld collisions, %lld infeasible, min clearance %.3f m\n",
              static_cast<long long>(m.collisions), static_cast<long long>(m.infeasible_solves),
              m.min_clearance_vehicle_obstacle_m);
  EXPECT_EQ(m.collisions, 0);
  EXPECT_GT(m.min_clearance_vehicle_obstacle_m, 0.0);
  fs::remove_all(dir);
}

// `skein check` says which w̄ would fit when the hover guarantee is refused for the spacing
// (robust_design.md §9.5), and the number is right: at it the file is accepted, 0.01 m above
// refused.
TEST(RobustLimits, RefusalNamesTheLargestKickBoundThatFitsAndItDoes) {
  const fs::path f = kRepo / "scenarios" / "case3.yaml";
  auto construct = [&](const std::vector<std::string>& extra) -> std::string {
    LoadOptions o;
    o.variant = "robust";
    o.overrides = {"groups.0.spacing_m=1.5", "vehicles.1.position_m=[0, -1.5]"};
    o.overrides.insert(o.overrides.end(), extra.begin(), extra.end());
    try {
      const Scenario sc = load_scenario(f, o);
      CoSimulation sim(sc);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "";
  };
  const std::string e = construct({});
  const std::string key = "the largest w_bar_m that fits is ";
  const auto at = e.find(key);
  ASSERT_NE(at, std::string::npos) << e;
  EXPECT_NE(e.find("tightest spacing 1.5 m"), std::string::npos) << e;
  const double w = std::stod(e.substr(at + key.size()));
  EXPECT_GT(w, 0.01);
  EXPECT_LT(w, 0.15);
  char ok[64], over[64];
  std::snprintf(ok, sizeof(ok), "controller.robust.w_bar_m=%.4f", w);
  std::snprintf(over, sizeof(over), "controller.robust.w_bar_m=%.4f", w + 0.01);
  EXPECT_EQ(construct({ok}), "") << "the suggested w̄ " << w << " must be accepted";
  EXPECT_NE(construct({over}), "");
  // a spacing no kick bound fits: the residual alone is named
  const std::string r = construct({"groups.0.spacing_m=0.8", "vehicles.1.position_m=[0, -0.8]"});
  EXPECT_NE(r.find("no kick bound fits the tightest spacing 0.8 m"), std::string::npos) << r;
}
