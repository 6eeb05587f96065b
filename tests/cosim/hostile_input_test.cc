// Hostile input and lost outputs (docs/hostile_input.md): every input class the independent check
// found wanting, fed exactly, and the outputs a run must never lose. Each test names its row.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/wait.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "cosim/cosim.h"
#include "cosim/run.h"
#include "cosim/scenario.h"
#include "tests/cli_support.h"
#include "tests/cosim/summary_support.h"

namespace fs = std::filesystem;
using namespace skein::cosim;

namespace {

const fs::path kRepo = SKEIN_SOURCE_DIR;

fs::path temp_dir(const std::string& tag) { return skein::test::scratch_dir("hostile_" + tag); }

fs::path write(const fs::path& dir, const std::string& text, const std::string& name = "s.yaml") {
  fs::path p = dir / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

// A small valid planar scenario (2 vehicles, one obstacle), 2 s.
std::string base(const std::string& extra_top = "", const std::string& vehicle_name = "wing") {
  return "name: tiny\n" + extra_top +
         "dims: 2\naltitude_m: 1.0\nworkspace: {min_m: [-5, -5, 0], max_m: [10, 5, "
         "5]}\nduration_s: 2\n"
         "vehicles:\n  - {name: leader, position_m: [0, 0]}\n  - {name: " +
         vehicle_name +
         ", position_m: [0, -1]}\n"
         "controller: {update_sequence: [leader, " +
         vehicle_name +
         "], tick_s: 0.1, horizon: 3}\n"
         "obstacles:\n  - {name: block, mesh: obstacles/box_prism.obj, position_m: [4, 0, 0]}\n"
         "groups:\n  - {name: fleet, leader: leader, members: [" +
         vehicle_name + "], shape: line, spacing_m: 1.0, target_m: [8, 0]}\n";
}

std::string load_error(const fs::path& file, const LoadOptions& lo = {}) {
  try {
    load_scenario(file, lo);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

using Cli = skein::test::CliResult;
Cli cli(const std::string& args) { return skein::test::run_skein(args); }

using skein::test::read_summary;

#define EXPECT_HAS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << (text)

}  // namespace

TEST(HostileInput, HugeDurationIsRefusedBeforeAnyIntegerConversion) {
  const fs::path d = temp_dir("duration");
  std::string e = load_error(write(d, [] {
    std::string y = base();
    return y.replace(y.find("duration_s: 2"), 13, "duration_s: 1e20");
  }()));
  EXPECT_HAS(e, "duration_s: must be at most 3600 s without --allow-long");
  EXPECT_HAS(e, "got 1e20");
  LoadOptions lo;
  lo.overrides = {"duration_s=1e18"};
  e = load_error(write(d, base(), "b.yaml"), lo);
  EXPECT_HAS(e, "duration_s: must be at most 3600 s");
  // 1e12 s: refused even with --allow-long (at most 30 days)
  lo.overrides = {"duration_s=1e12"};
  lo.allow_long = true;
  EXPECT_HAS(load_error(write(d, base(), "c.yaml"), lo), "duration_s: must be at most 2.592e+06 s");
  // and the CLI: check names the field, run exits 2 at once
  Cli r = cli("check '" + (d / "s.yaml").string() + "'");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_HAS(r.out, "duration_s");
}

TEST(HostileInput, ADuplicateKeyIsAnErrorNamingBothLines) {
  const fs::path d = temp_dir("dup");
  // a second controller block (it would have switched inter_sample on and been ignored)
  std::string e = load_error(write(d, base() + "controller: {inter_sample: true}\n"));
  EXPECT_HAS(e, "controller: key given twice (lines 9 and 14)");
  // a repeated field inside one mapping
  std::string y = base();
  y.replace(y.find("horizon: 3}"), 11, "horizon: 3, horizon: 5}");
  EXPECT_HAS(load_error(write(d, y, "b.yaml")),
             "controller.horizon: key given twice (lines 9 and 9)");
}

TEST(HostileInput, NamesMustBeUtf8) {
  const fs::path d = temp_dir("utf8");
  const std::string bad_name = std::string("w\xff") + "ing";
  std::string e = load_error(write(d, base("", bad_name)));
  EXPECT_HAS(e, "must be valid UTF-8 text");
  EXPECT_HAS(e, "vehicles[1].name");
  // a name with real (valid) UTF-8 loads, runs, and its summary is valid JSON
  const fs::path f = write(d, base("", "flügel"), "ok.yaml");
  Scenario s = load_scenario(f);
  RunOptions ro;
  ro.out_dir = d / "out";
  ro.render = false;
  ro.quiet = true;
  run_scenario(s, ro);
  const auto j = read_summary(ro.out_dir);
  EXPECT_EQ(j["scenario"], "tiny");
}

TEST(HostileInput, AFleetBeyondTheBoundNeedsAllowLongAndALargeOneKeepsItsResults) {
  const fs::path d = temp_dir("fleet");
  auto fleet = [](int n) {
    std::string y =
        "name: many\ndims: 2\naltitude_m: 1.0\nworkspace: {min_m: [-5, -5, 0], max_m: [400, 400, "
        "5]}\n"
        "duration_s: 0.2\nvehicles:\n";
    for (int i = 0; i < n; ++i)
      y += "  - {name: v" + std::to_string(i) + ", position_m: [" + std::to_string(2 * (i % 20)) +
           ", " + std::to_string(2 * (i / 20)) + "]}\n";
    return y;
  };
  EXPECT_HAS(load_error(write(d, fleet(201))),
             "vehicles: lists 201 vehicles; at most 200 without --allow-long");
  // 120 vehicles: valid; the formation analysis (per vehicle, linear in the fleet) no longer
  // costs minutes after the run, and the results are written
  Scenario s = load_scenario(write(d, fleet(120), "ok.yaml"));
  RunOptions ro;
  ro.out_dir = d / "out";
  ro.render = false;
  ro.quiet = true;
  const auto t0 = std::chrono::steady_clock::now();
  RunResult r = run_scenario(s, ro);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(wall, 60.0);
  const auto j = read_summary(ro.out_dir);
  EXPECT_TRUE(j["monodromy_spectral_radius"].is_number()) << j["notes"];
  EXPECT_LT(j["monodromy_spectral_radius"].get<double>(), 1.0);
  EXPECT_TRUE(fs::exists(ro.out_dir / "trajectory.csv"));
}

TEST(HostileInput, AVehicleThatCannotLiftItselfIsRefusedByField) {
  const fs::path d = temp_dir("mass");
  std::string y = base();
  y.replace(y.find("{name: leader, position_m: [0, 0]}"), 34,
            "{name: leader, position_m: [0, 0], quadrotor: {mass_kg: 1e9}}");
  const std::string e = load_error(write(d, y));
  EXPECT_HAS(e, "vehicles[0].quadrotor");
  EXPECT_HAS(e, "mass_kg = 1e+09");
  EXPECT_HAS(e, "thrust-to-weight must exceed 1.2");
}

TEST(HostileInput, TheDefaultOutputFolderStaysInsideOut) {
  const fs::path d = temp_dir("escape");
  std::string y = base();
  y.replace(0, 10, "name: ../../escaped\n");
  const fs::path f = write(d, y);
  // run from a scratch folder so that out/ is created there
  const fs::path work = d / "work";
  fs::create_directories(work);
  const std::string cmd = "cd '" + work.string() + "' && '" + std::string(SKEIN_EXECUTABLE) +
                          "' run '" + f.string() + "' --no-render --quiet > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(fs::exists(work / "out" / "_.._escaped" / "summary.json"));
  EXPECT_FALSE(fs::exists(d / "escaped"));
  EXPECT_FALSE(fs::exists(work.parent_path().parent_path() / "escaped"));
}

TEST(HostileInput, AnOverLargeFileIsRefusedBeforeParsing) {
  const fs::path d = temp_dir("big");
  std::string y = base() + "pad:\n";
  while (y.size() < std::size_t{10} * 1024 * 1024) y += "  - 1\n";
  const fs::path f = write(d, y);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string e = load_error(f);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_HAS(e, "a scenario file may have at most 1048576 bytes");
  EXPECT_LT(wall, 1.0);
}

TEST(HostileInput, AHugeListIndexInSetIsNamed) {
  const fs::path d = temp_dir("index");
  LoadOptions lo;
  lo.overrides = {"vehicles.99999999999999999999.position_m=[1,1]"};
  const std::string e = load_error(write(d, base()), lo);
  EXPECT_HAS(e, "vehicles.99999999999999999999: index 99999999999999999999 is out of range");
  Cli r = cli("check '" + (d / "s.yaml").string() +
              "' --set 'vehicles.99999999999999999999.position_m=[1,1]'");
  EXPECT_EQ(r.status, 2) << r.out;
}

TEST(HostileInput, AFolderIsNotAScenario) {
  Cli r = cli("run /tmp --quiet");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_HAS(r.out, "/tmp: not a regular file");
}

TEST(HostileInput, BadSeedsAreRefusedByName) {
  for (const char* s : {"-1", "99999999999999999999", "7x", "1e3"}) {
    Cli r = cli(
        std::string("run scenarios/case1.yaml --no-render --quiet --out /tmp/skein_never --seed ") +
        s);
    EXPECT_EQ(r.status, 2) << s << ": " << r.out;
    EXPECT_HAS(r.out, "--seed");
  }
  EXPECT_FALSE(fs::exists("/tmp/skein_never/summary.json"));
}

TEST(HostileInput, AnUnknownCommandIsNamedAndBadCommandLinesExit2) {
  Cli r = cli("fly scenarios/case1.yaml");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_HAS(r.out, "unknown command 'fly'");
  r = cli("run scenarios/case1.yaml --no-such-flag");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_HAS(r.out, "--no-such-flag");
  r = cli("run");
  EXPECT_EQ(r.status, 2) << r.out;
}

TEST(HostileInput, DisturbancesBeyondReasonAreRefused) {
  const fs::path d = temp_dir("dist");
  LoadOptions lo;
  lo.overrides = {"controller.robust={enabled: true, w_bar_m: 1e6}"};
  EXPECT_HAS(load_error(write(d, base()), lo),
             "controller.robust.w_bar_m: is more than a quarter of the workspace");
  lo.overrides = {"disturbances={wind: {max_force_N: 1e9}}"};
  EXPECT_HAS(load_error(write(d, base(), "b.yaml"), lo),
             "disturbances.wind.max_force_N: is more than vehicle 'leader'");
  lo.overrides = {"disturbances={kicks: {bound_m: 1e3}}"};
  EXPECT_HAS(load_error(write(d, base(), "c.yaml"), lo),
             "disturbances.kicks.bound_m: is more than a quarter");
}

TEST(HostileInput, ASeedWithoutDisturbancesIsSaid) {
  LoadOptions lo;
  lo.seed = 7;
  // fleet10.yaml has no disturbances (cases 1-6 all have seeded kicks now)
  Scenario s = load_scenario(kRepo / "scenarios/fleet10.yaml", lo);
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_HAS(s.notes[0], "--seed 7 has no effect");
  Cli r = cli("check scenarios/fleet10.yaml");  // no --seed, no note
  EXPECT_EQ(r.out.find("has no effect"), std::string::npos);
}

TEST(HostileInput, AnIntegerIsCheckedBeforeItIsNarrowed) {
  // the fuzz campaign's finding: 4294967299 passed "≥ 1", became int 3 and loaded as horizon 3
  const fs::path d = temp_dir("narrow");
  LoadOptions lo;
  lo.overrides = {"controller.horizon=4294967299"};
  EXPECT_HAS(load_error(write(d, base()), lo),
             "controller.horizon: must be in [1, 50], got 4294967299");
}

TEST(HostileInput, CheckRefusesWhatTheControllerWouldRefuse) {
  // d_safe_m = 0 passed the loader once and was refused by the controller at run time
  const fs::path d = temp_dir("agree");
  LoadOptions lo;
  lo.overrides = {"controller.d_safe_m=0"};
  EXPECT_HAS(load_error(write(d, base()), lo), "controller.d_safe_m: must be > 0");
}

// --- no lost results

TEST(LostResults, ALateStageFailureIsANoteAndTheSummaryStays) {
  const fs::path d = temp_dir("late");
  Scenario s = load_scenario(write(d, base()));
  RunOptions ro;
  ro.out_dir = d / "out";
  ro.quiet = true;
  fs::create_directories(ro.out_dir / "figure.png");  // the figure cannot be written there
  std::ofstream(ro.out_dir / "figure.png" / "keep") << "a folder that is not ours to remove";
  ro.overwrite = true;
  RunResult r = run_scenario(s, ro);
  const auto j = read_summary(ro.out_dir);
  EXPECT_EQ(j["interrupted"], false);
  bool noted = false;
  for (const auto& n : j["notes"])
    noted = noted || n.get<std::string>().find("figure.png not written") != std::string::npos;
  EXPECT_TRUE(noted) << j["notes"];
  EXPECT_FALSE(fs::exists(ro.out_dir / "summary.json.tmp"));
}

TEST(LostResults, AStopRequestHalfwayWritesAnInterruptedSummaryWithEverythingUpToThen) {
  const fs::path d = temp_dir("stop");
  std::string y = base();
  y.replace(y.find("duration_s: 2"), 13, "duration_s: 10");
  Scenario s = load_scenario(write(d, y));
  std::atomic<bool> stop{false};
  RunOptions ro;
  ro.out_dir = d / "out";
  ro.render = false;
  ro.stop_requested = &stop;
  ro.progress = [&](const std::string& line) {
    if (line.find(" 50%") != std::string::npos) stop.store(true);  // what SIGTERM's handler does
  };
  RunResult r = run_scenario(s, ro);
  EXPECT_TRUE(r.metrics.interrupted);
  const auto j = read_summary(ro.out_dir);
  EXPECT_EQ(j["interrupted"], true);
  const double t = j["sim_time_s"].get<double>();
  EXPECT_GE(t, 4.9);
  EXPECT_LT(t, 6.0);
  // the trajectory holds every sample up to the stop
  std::ifstream tr(ro.out_dir / "trajectory.csv");
  std::string line, last;
  while (std::getline(tr, line)) last = line;
  const double t_last = std::stod(last.substr(last.find(',') + 1));
  EXPECT_NEAR(t_last, t, 0.03);
}

TEST(LostResults, SigtermOnTheCliWritesTheSummary) {
  const fs::path d = temp_dir("sigterm");
  std::string y = base();
  // an hour of simulated time: minutes of wall time even at several hundred times real time
  y.replace(y.find("duration_s: 2"), 13, "duration_s: 3600");
  const fs::path f = write(d, y);
  const fs::path out = d / "out";
  // SIGTERM once the run has begun (its handler is installed before the output files are
  // opened): a fixed sleep raced the start-up of a sanitizer build on a loaded machine (exit 143)
  const std::string cmd =
      std::string("'") + SKEIN_EXECUTABLE + "' run '" + f.string() +
      "' --no-render --quiet --out '" + out.string() +
      "' > /dev/null 2>&1 & pid=$!; for i in $(seq 1200); do [ -e '" + out.string() +
      "/trajectory.csv' ] && break; sleep 0.05; done; sleep 0.2; kill -TERM $pid; wait $pid; "
      "echo $?";
  const Cli r = skein::test::run_shell(cmd);
  EXPECT_EQ(std::atoi(r.out.c_str()), 130) << r.out;
  const auto j = read_summary(out);
  EXPECT_EQ(j["interrupted"], true);
  EXPECT_GT(j["sim_time_s"].get<double>(), 0.0);
}

TEST(LostResults, AFullDiskKeepsAValidSummary) {
  const fs::path d = temp_dir("full");
  const fs::path mnt = d / "small";
  fs::create_directories(mnt);
  // 1.5 MiB: room for the reserved summary (1 MiB) and a little of the logs
  if (mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=1536k") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here";
  std::string y = base();
  y.replace(y.find("duration_s: 2"), 13, "duration_s: 30");
  Scenario s = load_scenario(write(d, y));
  s.outputs.trajectory_every_steps = 1;  // ~2 MB of trajectory: more than the disk holds
  RunOptions ro;
  ro.out_dir = mnt / "out";
  ro.render = false;
  ro.quiet = true;
  RunResult r = run_scenario(s, ro);
  const auto j = read_summary(ro.out_dir);
  bool noted = false;
  for (const auto& n : j["notes"])
    noted = noted || n.get<std::string>().find("trajectory.csv incomplete") != std::string::npos;
  EXPECT_TRUE(noted) << j["notes"];
  EXPECT_EQ(j["physics_steps"], s.total_steps);
  umount(mnt.c_str());
}

TEST(LostResults, AnUnwritableVideoPathCostsTheVideoNotTheRun) {
  const fs::path d = temp_dir("video");
  Scenario s = load_scenario(write(d, base()));
  RunOptions ro;
  ro.out_dir = d / "out";
  ro.quiet = true;
  ro.video = true;
  ro.overwrite = true;
  fs::create_directories(ro.out_dir / "video.mp4");  // a folder where the video should go
  std::ofstream(ro.out_dir / "video.mp4" / "keep") << "a folder that is not ours to remove";
  RunResult r = run_scenario(s, ro);
  const auto j = read_summary(ro.out_dir);
  bool noted = false;
  for (const auto& n : j["notes"])
    noted = noted || n.get<std::string>().find("video") != std::string::npos;
  EXPECT_TRUE(noted) << j["notes"];
  EXPECT_EQ(j["physics_steps"], s.total_steps);
}
