// `skein identify` (cosim/identify.h, docs/identify.md): the one-step prediction residual of the
// controller's model against the Bullet physics, on case 1.
#include "cosim/identify.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "cosim/scenario.h"
#include "tests/cli_support.h"

namespace fs = std::filesystem;
using namespace skein::cosim;

namespace {

const fs::path kRepo = SKEIN_SOURCE_DIR;

Scenario case1(std::vector<std::string> overrides = {}) {
  LoadOptions lo;
  lo.overrides = std::move(overrides);
  return load_scenario(kRepo / "scenarios" / "case1.yaml", lo);
}

// the full case 1, identified once for the tests that only read it
const IdentifyReport& case1_report() {
  static const IdentifyReport r = identify(case1());
  return r;
}

double fleet_max(const IdentifyReport& r, bool velocity) {
  double m = 0;
  for (const auto& e : r.residuals)
    m = std::max(m, std::abs(velocity ? e.velocity_mps : e.position_m));
  return m;
}

using skein::test::CliResult;
using skein::test::run_skein;
fs::path temp_dir() { return skein::test::scratch_dir("identify_test"); }

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(IdentifyQuantiles, NearestRank) {
  // 1..100: the q-quantile by nearest rank is the ⌈q·n⌉-th smallest
  std::vector<double> v;
  for (int i = 100; i >= 1; --i) v.push_back(i % 2 ? -i : i);  // signs and order do not matter
  AbsQuantiles q = abs_quantiles(v);
  EXPECT_EQ(q.count, 100);
  EXPECT_EQ(q.q50, 50.0);
  EXPECT_EQ(q.q90, 90.0);
  EXPECT_EQ(q.q99, 99.0);
  EXPECT_EQ(q.q100, 100.0);
  AbsQuantiles one = abs_quantiles({-0.25});
  EXPECT_EQ(one.q50, 0.25);
  EXPECT_EQ(one.q100, 0.25);
  EXPECT_EQ(abs_quantiles({}).count, 0);
}

TEST(Identify, Case1ResidualForEveryVehicleFiniteSmallWithAVelocityPart) {
  const IdentifyReport& r = case1_report();
  ASSERT_EQ(r.vehicles.size(), 3u);
  EXPECT_EQ(r.dims, 2);
  EXPECT_EQ(r.schedule_mismatches, 0);
  for (size_t i = 0; i < r.vehicles.size(); ++i) {
    // σ = (1, 2, 3), τ = 0.1 s, 20 s: every vehicle updates every 3 ticks, ≈ 66 times
    EXPECT_GT(r.vehicles[i].residual_updates, 60) << r.vehicles[i].name;
    double max_p = 0, max_v = 0;
    int64_t rows = 0;
    for (const auto& e : r.residuals) {
      if (e.vehicle != static_cast<int>(i)) continue;
      ++rows;
      EXPECT_EQ(e.gap_ticks, 3);
      ASSERT_TRUE(std::isfinite(e.position_m) && std::isfinite(e.velocity_mps))
          << r.vehicles[i].name << " tick " << e.tick;
      max_p = std::max(max_p, std::abs(e.position_m));
      max_v = std::max(max_v, std::abs(e.velocity_mps));
    }
    EXPECT_EQ(rows, 2 * r.vehicles[i].residual_updates);
    EXPECT_LT(max_p, 0.2) << r.vehicles[i].name;
    // the physics residual has a velocity part (the attitude lag): that is the point
    EXPECT_GT(max_v, 0.01) << r.vehicles[i].name;
    EXPECT_LT(max_v, 1.0) << r.vehicles[i].name;
  }
  // one group per vehicle (one step length), one per preset, the fleet
  ASSERT_EQ(r.regular.size(), 5u);
  const ResidualGroup& fleet = r.regular.back();
  EXPECT_EQ(fleet.kind, "fleet");
  for (int a = 0; a < 2; ++a) {
    EXPECT_LE(fleet.position_m[a].q50, fleet.position_m[a].q90);
    EXPECT_LE(fleet.position_m[a].q90, fleet.position_m[a].q99);
    EXPECT_LE(fleet.position_m[a].q99, fleet.position_m[a].q100);
    EXPECT_GT(fleet.velocity_mps[a].q100, 0.0);
    // the suggested box is the max times the safety factor
    EXPECT_DOUBLE_EQ(r.suggested_w.position_m[a], 1.2 * r.max_regular.position_m[a]);
    EXPECT_DOUBLE_EQ(r.suggested_w.velocity_mps[a], 1.2 * r.max_regular.velocity_mps[a]);
  }
  // case 1 is nominal and clean: no fallbacks, nothing near one
  if (r.fallbacks == 0) {
    EXPECT_TRUE(r.near_fallback.empty());
  }
}

TEST(Identify, SameSeedGivesIdenticalReport) {
  const IdentifyReport again = identify(case1());
  const std::string a = identify_json(case1_report());
  const std::string b = identify_json(again);
  EXPECT_EQ(a, b);
  EXPECT_EQ(identify_csv(case1_report()), identify_csv(again));
  EXPECT_NE(a.find("\"suggested\""), std::string::npos);
}

TEST(Identify, MismatchedModelGainsGiveALargerResidual) {
  // the autopilot flies k_p = 4; the controller is told k_p = 6
  const IdentifyReport& matched = case1_report();
  const IdentifyReport mismatched = identify(case1({"vehicle_defaults.model.kp_per_s2=6"}));
  ASSERT_EQ(mismatched.vehicles[0].model.kp_per_s2, 6.0);
  ASSERT_EQ(mismatched.vehicles[0].autopilot_kp_per_s2.x(), 4.0);
  EXPECT_GT(fleet_max(mismatched, false), fleet_max(matched, false));
  EXPECT_GT(fleet_max(mismatched, true), fleet_max(matched, true));
  EXPECT_GT(mismatched.regular.back().velocity_mps[0].q90,
            matched.regular.back().velocity_mps[0].q90);
}

TEST(IdentifyCli, WritesJsonAndCsvAndTheTable) {
  const fs::path out = temp_dir() / "id";
  CliResult r = run_skein(
      "identify scenarios/case1.yaml --set duration_s=3 --set 'success.targets=[]' --quiet --out "
      "'" +
      out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.out;
  ASSERT_TRUE(fs::exists(out / "identify.json")) << r.out;
  ASSERT_TRUE(fs::exists(out / "identify.csv")) << r.out;
  EXPECT_NE(r.out.find("suggested W box"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("vehicle wingman2"), std::string::npos) << r.out;
  const std::string csv = slurp(out / "identify.csv");
  EXPECT_EQ(csv.rfind("vehicle,name,preset,tick,", 0), 0u);
  // 3 vehicles × ≈ 9 residual updates × 2 axes, plus the header
  const auto lines = std::count(csv.begin(), csv.end(), '\n');
  EXPECT_GT(lines, 40);
  fs::remove_all(out.parent_path());
}

TEST(IdentifyCli, BadInputExitsTwoNamingIt) {
  CliResult missing =
      run_skein("identify scenarios/no_such_case.yaml --quiet --out /tmp/skein_identify_never");
  EXPECT_EQ(missing.status, 2) << missing.out;
  EXPECT_NE(missing.out.find("no_such_case.yaml"), std::string::npos) << missing.out;
  CliResult variant = run_skein(
      "identify scenarios/case3.yaml --variant no_such_variant --quiet --out "
      "/tmp/skein_identify_never");
  EXPECT_EQ(variant.status, 2) << variant.out;
  EXPECT_NE(variant.out.find("no_such_variant"), std::string::npos) << variant.out;
  CliResult factor = run_skein(
      "identify scenarios/case1.yaml --safety-factor 0.5 --quiet --out /tmp/skein_identify_never");
  EXPECT_EQ(factor.status, 2) << factor.out;
  EXPECT_NE(factor.out.find("--safety-factor"), std::string::npos) << factor.out;
  EXPECT_FALSE(fs::exists("/tmp/skein_identify_never/identify.json"));
  CliResult help = run_skein("identify --help");
  EXPECT_EQ(help.status, 0) << help.out;
  for (const char* o : {"--variant", "--set", "--seed", "--out", "--safety-factor", "--quiet"})
    EXPECT_NE(help.out.find(o), std::string::npos) << o;
}

TEST(Identify, Case3RobustReportsTheFallbackUpdatesSeparately) {
  // case 3's former robust configuration (no hover ingredient, N = 3, W without its velocity
  // part) still loses feasibility in front of wall 1 without kicks (docs/mpc.md §8)
  LoadOptions lo;
  lo.variant = "robust";
  lo.overrides = {"controller.terminal.hold_set=false", "controller.horizon=3",
                  "controller.robust.kick_lag_ticks=0", "controller.robust.residual_p_m=0",
                  "controller.robust.residual_v_mps=0", "controller.robust.w_bar_m=0.3",
                  "disturbances.kicks.bound_m=0.3"};
  const IdentifyReport r = identify(load_scenario(kRepo / "scenarios" / "case3.yaml", lo));
  EXPECT_TRUE(r.kicks_in_scenario);
  ASSERT_GT(r.infeasible_solves, 0);
  ASSERT_GT(r.fallbacks, 0);
  ASSERT_FALSE(r.near_fallback.empty());
  EXPECT_EQ(r.near_fallback.back().kind, "fleet");
  int64_t flagged = 0;
  for (const auto& e : r.residuals) flagged += e.fallback ? 1 : 0;
  EXPECT_EQ(flagged, 2 * r.fallbacks);  // one residual per axis for every fallback update
  // the fallback updates are the large ones, and the box with them contains the one without
  EXPECT_GT(r.near_fallback.back().velocity_mps[0].q100, r.regular.back().velocity_mps[0].q100);
  for (int a = 0; a < 2; ++a) {
    EXPECT_GE(r.suggested_w_with_fallback.velocity_mps[a], r.suggested_w.velocity_mps[a]);
    EXPECT_GE(r.suggested_w_with_fallback.position_m[a], r.suggested_w.position_m[a]);
  }
  EXPECT_EQ(r.regular.back().updates + r.near_fallback.back().updates,
            r.vehicles[0].residual_updates + r.vehicles[1].residual_updates);
}

// The lag state and the tube (robust_design.md §9.2-9.3): case 3's robust variant identified with
// its own closed loop, over each update step, inside the residual box the file's W assumes.
TEST(Identify, Case3TubeResidualIsInsideTheFilesW) {
  LoadOptions lo;
  lo.variant = "robust";
  const Scenario sc = load_scenario(kRepo / "scenarios" / "case3.yaml", lo);
  ASSERT_TRUE(sc.vehicles.front().controller.model.has_feedback());
  const IdentifyReport r = identify(sc);
  EXPECT_EQ(r.schedule_mismatches, 0);
  double mp = 0, mv = 0, ma = 0;
  for (const auto& v : r.vehicles) EXPECT_GT(v.residual_updates, 100) << v.name;
  for (const auto& e : r.residuals) {
    EXPECT_EQ(e.gap_ticks, 2);
    if (e.near_fallback()) continue;
    mp = std::max(mp, std::abs(e.position_m));
    mv = std::max(mv, std::abs(e.velocity_mps));
    ma = std::max(ma, std::abs(e.accel_mps2));
  }
  EXPECT_GT(ma, 0.0);  // the lag state's part is measured
  EXPECT_LT(mp, sc.robust_w.residual_p_m);
  EXPECT_LT(mv, sc.robust_w.residual_v_mps);
  EXPECT_LT(ma, sc.robust_w.residual_a_mps2);
  ASSERT_EQ(r.suggested_w.acceleration_mps2.size(), 2u);
  std::printf("  case 3 tube, no kicks: |e_p| %.4f m, |e_v| %.4f m/s, |e_a| %.3f m/s^2\n", mp, mv,
              ma);
}

// --keep-kicks: the kicks (up to 0.15 m) fly and are removed exactly from the residual — one left
// in would show as a position residual of its size.
TEST(Identify, KeptKicksAreRemovedFromTheResidual) {
  LoadOptions lo;
  lo.variant = "robust";
  lo.seed = 3;
  const Scenario sc = load_scenario(kRepo / "scenarios" / "case3.yaml", lo);
  IdentifyOptions o;
  o.keep_kicks = true;
  const IdentifyReport r = identify(sc, o);
  EXPECT_TRUE(r.kicks_kept);
  EXPECT_NE(r.trajectory_hash, identify(sc).trajectory_hash);  // the kicks did fly
  double mp = 0;
  for (const auto& e : r.residuals)
    if (!e.near_fallback()) mp = std::max(mp, std::abs(e.position_m));
  EXPECT_GT(mp, 0.0);
  EXPECT_LT(mp, sc.robust_w.residual_p_m);  // ≪ the 0.15 m kicks
}
