// The `skein` command itself: --help on every command, bad input refused before any run with the
// message on stderr and exit status 2, the README's main job writing its outputs.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "tests/cli_support.h"

namespace fs = std::filesystem;

namespace {

const fs::path kRepo = SKEIN_SOURCE_DIR;

using Result = skein::test::CliResult;
Result run(const std::string& args) { return skein::test::run_skein(args); }
fs::path temp_dir() { return skein::test::scratch_dir("cli_test"); }

}  // namespace

TEST(Cli, HelpOnEveryCommand) {
  for (const char* c : {"", "run", "compare", "check", "monodromy", "generate", "plot", "view"}) {
    Result r = run(std::string(c) + " --help");
    EXPECT_EQ(r.status, 0) << c << "\n" << r.out;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << c << "\n" << r.out;
  }
  Result r = run("run --help");
  for (const char* o : {"--variant", "--video", "--no-render", "--seed", "--set", "--out",
                        "--overwrite", "--quiet"})
    EXPECT_NE(r.out.find(o), std::string::npos) << o;
}

TEST(Cli, ReadmeMainJobWritesItsOutputs) {
  fs::path out = temp_dir() / "case1";
  Result r = run("run scenarios/case1.yaml --out '" + out.string() + "' --overwrite --quiet");
  ASSERT_EQ(r.status, 0) << r.out;
  // with figures on, the browser viewer too (docs/viewer.md), and what it reads
  for (const char* f : {"trajectory.csv", "commands.csv", "solves.csv", "events.jsonl",
                        "summary.json", "figure.png", "plans.csv", "scene.json", "viewer.html"})
    EXPECT_TRUE(fs::exists(out / f)) << f << "\n" << r.out;
  EXPECT_NE(r.out.find("trajectory hash"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out / "figure_3d.png")) << "planar runs have only the top-down figure";
  // the same folder again without --overwrite: refused before the run
  Result again = run("run scenarios/case1.yaml --out '" + out.string() + "' --quiet");
  EXPECT_EQ(again.status, 2) << again.out;
  EXPECT_NE(again.out.find("output folder exists and is not empty (pass --overwrite"),
            std::string::npos)
      << again.out;
  EXPECT_TRUE(fs::exists(out / "scenario.txt"));
  fs::remove_all(out.parent_path());
}

TEST(Cli, ThreeDimensionalRunAlsoWritesAPerspectiveStill) {
  fs::path out = temp_dir() / "case6";
  Result r = run("run scenarios/case6.yaml --out '" + out.string() + "' --overwrite --quiet");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(fs::exists(out / "figure.png")) << r.out;
  ASSERT_TRUE(fs::exists(out / "figure_3d.png")) << r.out;
  EXPECT_GT(fs::file_size(out / "figure_3d.png"), 10000u);  // a rendered scene, not an empty image
  fs::remove_all(out.parent_path());
}

TEST(Cli, BadInputIsRefusedWithTheFieldPath) {
  Result r = run("check scenarios/case1.yaml --set controller.horizon=0");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("skein: error: scenarios/case1.yaml (--set controller.horizon=0): "
                       "controller.horizon: must be in [1, 50], got 0"),
            std::string::npos)
      << r.out;
  r =
      run("run scenarios/case1.yaml --no-render --quiet --out /tmp/never_written_by_skein --set "
          "obstacles.triangle.mesh=nope.obj");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("obstacles[0].mesh: mesh file not found"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists("/tmp/never_written_by_skein"));
  r = run("run scenarios/case3.yaml --variant robustt --no-render");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("no such variant (defined: robust, nominal)"), std::string::npos) << r.out;
  r = run("run scenarios/does_not_exist.yaml");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("does_not_exist.yaml: file not found"), std::string::npos) << r.out;
  // --threads: at least 1, at most the machine's cores, refused with both numbers
  const unsigned hw = std::thread::hardware_concurrency();
  const std::string too_many = std::to_string(hw > 0 ? hw + 1 : 257);
  for (const std::string& t : {std::string("0"), too_many, std::string("two")}) {
    r =
        run("run scenarios/case1.yaml --no-render --quiet --out /tmp/never_written_by_skein "
            "--threads " +
            t);
    EXPECT_EQ(r.status, 2) << t << ": " << r.out;
    EXPECT_NE(r.out.find("--threads"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("got " + t), std::string::npos) << r.out;
    r = run("compare scenarios/case1.yaml --no-render --quiet --threads " + t);
    EXPECT_EQ(r.status, 2) << t << ": " << r.out;
  }
  if (hw > 0) {
    r =
        run("run scenarios/case1.yaml --no-render --quiet --out /tmp/never_written_by_skein "
            "--threads " +
            too_many);
    EXPECT_NE(r.out.find("the " + std::to_string(hw) + " cores of this machine"), std::string::npos)
        << r.out;
  }
  EXPECT_FALSE(fs::exists("/tmp/never_written_by_skein"));
}

TEST(Cli, CheckAndMonodromyPrintOneScreen) {
  Result r = run("check scenarios/case5.yaml");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("OK: scenarios/case5.yaml and its 2 variant(s) are valid"),
            std::string::npos)
      << r.out;
  r = run("monodromy scenarios/case5.yaml --variant multiplexed");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("sequence (1,2,1,3)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stable (< 1)"), std::string::npos) << r.out;
  // robust with the hover box: how far a hovering vehicle's plans reach over a radio (§8.8),
  // between the box's 2b and §8.3's speed bound
  r = run("monodromy scenarios/case2.yaml");
  EXPECT_EQ(r.status, 0) << r.out;
  const size_t at = r.out.find("over a radio its plans, hovering, reach ");
  ASSERT_NE(at, std::string::npos) << r.out;
  const double rho = std::stod(r.out.substr(at + 40));
  EXPECT_GT(rho, 2.0);
  EXPECT_LT(rho, 9.75);
}

// `skein check` says which radio protocol a file with radio faults flies, and refuses a range
// shorter than d_safe naming the field and the value.
TEST(Cli, CheckNamesTheRadioProtocolAndRefusesARangeBelowDSafe) {
  const std::string faults =
      " --set 'faults=[{kind: radio_loss, probability: 0.2}, {kind: radio_delay, ticks: 2}]'";
  Result r = run("check scenarios/case2.yaml" + faults);
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("radio: the commit protocol"), std::string::npos) << r.out;
  r = run("check scenarios/case2.yaml" + faults + " --set controller.plan_commit=false");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("radio: plans used as received, stale-plan margin on "
                       "(controller.plan_commit: false)"),
            std::string::npos)
      << r.out;
  r = run("check scenarios/case1.yaml" + faults);  // nominal: no commit protocol
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("the commit protocol needs robust with the hover box"), std::string::npos)
      << r.out;
  r = run("check scenarios/case2.yaml --set 'faults=[{kind: radio_range, range_m: 0.2}]'");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("faults[0].range_m: must be at least controller.d_safe_m (0.5 m)"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("got 0.2"), std::string::npos) << r.out;
  // a range shorter than what d_com lets a pair drift apart is flown, with a note saying so
  r = run("check scenarios/case2.yaml --set 'faults=[{kind: radio_range, range_m: 6}]'");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("note: radio_range 6 m is shorter than what the connectivity limit lets a "
                       "pair drift apart (d_com 10 m per axis"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("controller.d_com_m ≤ 4.24"), std::string::npos) << r.out;
  r =
      run("check scenarios/case2.yaml --set 'faults=[{kind: radio_range, range_m: 6}]' --set "
          "controller.d_com_m=4");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out.find("note: radio_range"), std::string::npos) << r.out;
}

TEST(Cli, CompareWritesOneTableAndOneFigure) {
  fs::path out = temp_dir() / "cmp";
  Result r = run("compare scenarios/case5.yaml --out '" + out.string() + "' --quiet");
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* f : {"compare.csv", "compare.md", "compare.png", "multiplexed/summary.json",
                        "simultaneous/summary.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream csv(out / "compare.csv");
  int lines = 0;
  for (std::string l; std::getline(csv, l);) ++lines;
  EXPECT_EQ(lines, 3);  // header + 2 runs
  fs::remove_all(out.parent_path());
}

// `compare --threads N` reaches every run (ControllerConfig::threads): same trajectory hashes as
// with one thread, since the results do not depend on the workers.
TEST(Cli, CompareThreadsReachEveryRunWithTheSameTrajectories) {
  const fs::path dir = temp_dir();
  auto hashes = [&](const std::string& threads) {
    const fs::path out = dir / ("t" + threads);
    Result r = run("compare scenarios/case5.yaml --no-render --quiet --threads " + threads +
                   " --out '" + out.string() + "'");
    EXPECT_EQ(r.status, 0) << r.out;
    std::ifstream csv(out / "compare.csv");
    std::vector<std::string> h;
    for (std::string l; std::getline(csv, l);) h.push_back(l.substr(l.rfind(',') + 1));
    return h;
  };
  const std::vector<std::string> one = hashes("1"), two = hashes("2");
  ASSERT_EQ(one.size(), 3u);  // header + 2 runs
  EXPECT_EQ(one, two);
  fs::remove_all(dir);
}

TEST(Cli, BadThreadsAreRefusedNamingTheOption) {
  for (const char* cmd : {"run scenarios/case1.yaml", "compare scenarios/case5.yaml"}) {
    for (const char* v : {"0", "-1", "x"}) {
      Result r =
          run(std::string(cmd) +
              " --no-render --quiet --out /tmp/never_written_by_skein_threads --threads " + v);
      EXPECT_EQ(r.status, 2) << cmd << " --threads " << v << "\n" << r.out;
      EXPECT_NE(r.out.find("--threads"), std::string::npos) << cmd << " " << v << "\n" << r.out;
    }
  }
  EXPECT_FALSE(fs::exists("/tmp/never_written_by_skein_threads"));
}
