// skein sweep: the definition (seeds, grid, ids), the child-process runner (exit, signal, timeout,
// stop), the folder (records, refusals), the statistics (Wilson interval against published
// values), and the command itself (the same sweep.csv whatever the worker count; a SIGKILLed sweep
// resumed gives the uninterrupted sweep's sweep.csv; bad input refused before any run).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "sweep/process.h"
#include "sweep/report.h"
#include "sweep/spec.h"
#include "sweep/store.h"
#include "tests/cli_support.h"

namespace fs = std::filesystem;
using namespace skein::sweep;

namespace {

const fs::path kRepo = SKEIN_SOURCE_DIR;

fs::path temp_dir(const std::string& tag) { return skein::test::scratch_dir("sweep_test_" + tag); }

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

using Result = skein::test::CliResult;
using skein::test::run_skein;

// A short case 3 (8 s, no target switch): its kicks vary with the seed and the nominal variant
// collides on some seeds, so the rows differ from run to run.
const std::string kShort =
    "sweep scenarios/case3.yaml --set duration_s=8 --set 'timeline=[]' --set "
    "'success={targets: []}' --quiet --no-plots ";

}  // namespace

TEST(SweepSpec, SeedsRangesListsAndRefusals) {
  EXPECT_EQ(parse_seeds("1..3"), (std::vector<std::uint64_t>{1, 2, 3}));
  EXPECT_EQ(parse_seeds("7"), (std::vector<std::uint64_t>{7}));
  EXPECT_EQ(parse_seeds("1..2,10, 4..5"), (std::vector<std::uint64_t>{1, 2, 10, 4, 5}));
  EXPECT_EQ(parse_seeds("18446744073709551615").back(), 18446744073709551615ull);
  EXPECT_EQ(parse_seeds("18446744073709551614..18446744073709551615").size(), 2u);
  auto refused = [](const std::string& text, const std::string& expect) {
    try {
      parse_seeds(text);
      ADD_FAILURE() << text << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("--seeds"), std::string::npos) << e.what();
    }
  };
  refused("5..3", "empty range 5..3 (5 > 3)");
  refused("", "no seed");
  refused("1,,2", "empty element");
  refused("-1", "'-1' is not a whole number");
  refused("1..x", "'x' is not a whole number");
  refused("18446744073709551616", "is not a whole number");
  refused("1..3,2", "seed 2 is given twice");
  refused("0..20000000", "more than 10000000 seeds");
}

TEST(SweepSpec, GridAxesSplitAtTopLevelCommasOnly) {
  GridAxis a = parse_grid_axis("controller.robust.w_bar_m=0.1,0.2, 0.3");
  EXPECT_EQ(a.key, "controller.robust.w_bar_m");
  EXPECT_EQ(a.values, (std::vector<std::string>{"0.1", "0.2", "0.3"}));
  a = parse_grid_axis("vehicles.leader.position_m=[0,1],[2,3]");
  EXPECT_EQ(a.values, (std::vector<std::string>{"[0,1]", "[2,3]"}));
  a = parse_grid_axis("disturbances.kicks={bound_m: 0.1, every_ticks: 3},'a,b'");
  EXPECT_EQ(a.values.size(), 2u);
  for (const char* bad : {"nokey", "=1,2", "k=", "k=1,,2", "k=1,1"}) {
    EXPECT_THROW(parse_grid_axis(bad), std::invalid_argument) << bad;
  }
}

TEST(SweepSpec, RunsInOneFixedOrderWithStableIds) {
  SweepSpec s;
  s.variants = {"robust", ""};
  s.seeds = {3, 1};
  s.grid = {parse_grid_axis("a=1,2"), parse_grid_axis("b=x,y,z")};
  s.sets = {"duration_s=5"};
  const auto points = grid_points(s);
  ASSERT_EQ(points.size(), 6u);
  EXPECT_EQ(points[0], (std::vector<std::string>{"a=1", "b=x"}));
  EXPECT_EQ(points[5], (std::vector<std::string>{"a=2", "b=z"}));
  const auto runs = enumerate_runs(s);
  ASSERT_EQ(runs.size(), 2u * 6u * 2u);
  for (size_t i = 0; i < runs.size(); ++i) EXPECT_EQ(runs[i].index, static_cast<int>(i));
  EXPECT_EQ(run_id(s, runs[0]), "robust.g0.s3");
  EXPECT_EQ(run_id(s, runs[1]), "robust.g0.s1");
  EXPECT_EQ(run_id(s, runs.back()), "base.g5.s1");
  std::set<std::string> ids;
  for (const auto& k : runs) ids.insert(run_id(s, k));
  EXPECT_EQ(ids.size(), runs.size());
  EXPECT_EQ(run_overrides(s, runs[3]), (std::vector<std::string>{"duration_s=5", "a=1", "b=y"}));
  // the definition names what changes a result, not how the sweep is run
  s.scenario = kRepo / "scenarios/case1.yaml";
  const std::string d = definition_json(s, "0.0.0");
  SweepSpec t = s;
  t.jobs = 7;
  t.run_timeout_s = 3;
  t.keep_runs = KeepRuns::all;
  EXPECT_EQ(definition_json(t, "0.0.0"), d);
  t.seeds = {3, 2};
  EXPECT_NE(definition_json(t, "0.0.0"), d);
}

// Published values: Wilson (1927) score interval, as tabulated by Newcombe (1998), Stat. Med. 17,
// Table I (method 3, 95 %): 81/263 → 0.2553–0.3662, 15/148 → 0.0624–0.1605, 0/20 → 0–0.1611,
// 1/29 → 0.0061–0.1718.
TEST(SweepReport, WilsonIntervalMatchesNewcombe1998) {
  const struct {
    long k, n;
    double lo, hi;
  } ref[] = {{81, 263, 0.2553, 0.3662},
             {15, 148, 0.0624, 0.1605},
             {0, 20, 0.0, 0.1611},
             {1, 29, 0.0061, 0.1718}};
  for (const auto& r : ref) {
    const auto [lo, hi] = wilson_interval(r.k, r.n);
    EXPECT_NEAR(lo, r.lo, 6e-5) << r.k << "/" << r.n;
    EXPECT_NEAR(hi, r.hi, 6e-5) << r.k << "/" << r.n;
  }
  EXPECT_EQ(wilson_interval(0, 0), (std::pair<double, double>{0.0, 1.0}));
  const auto [lo, hi] = wilson_interval(1000, 1000);
  EXPECT_DOUBLE_EQ(hi, 1.0);
  EXPECT_NEAR(lo, 0.99617, 1e-5);  // 1 − z²/(n + z²)
}

TEST(SweepProcess, ExitSignalTimeoutAndStop) {
  const fs::path d = temp_dir("proc");
  ProcessResult r = run_process({"/bin/sh", "-c", "echo hello; exit 3"}, d / "a.log", 0, nullptr);
  EXPECT_EQ(r.end, ProcessResult::End::exited);
  EXPECT_EQ(r.code, 3);
  EXPECT_EQ(tail_lines(d / "a.log", 5), "hello");
  r = run_process({"/bin/sh", "-c", "kill -SEGV $$"}, d / "b.log", 0, nullptr);
  EXPECT_EQ(r.end, ProcessResult::End::signalled);
  EXPECT_EQ(r.code, SIGSEGV);
  const auto t0 = std::chrono::steady_clock::now();
  r = run_process({"/bin/sleep", "30"}, d / "c.log", 0.3, nullptr);
  EXPECT_EQ(r.end, ProcessResult::End::timed_out);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  std::atomic<bool> stop{false};
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    stop = true;
  });
  r = run_process({"/bin/sleep", "30"}, d / "d.log", 0, &stop);
  t.join();
  EXPECT_EQ(r.end, ProcessResult::End::interrupted);
  r = run_process({"/nonexistent/binary"}, d / "e.log", 0, nullptr);
  EXPECT_EQ(r.end, ProcessResult::End::exited);
  EXPECT_EQ(r.code, 127);
  fs::remove_all(d);
}

TEST(SweepStore, RecordsRoundTripAndForeignFoldersAreRefused) {
  const fs::path d = temp_dir("store") / "sw";
  prepare_sweep_dir(d, "{\"a\": 1}\n");
  RunRecord r;
  r.id = "robust.g0.s5";
  r.index = 4;
  r.variant = "robust";
  r.grid = {"k=1"};
  r.seed = 5;
  r.status = RunStatus::criteria_not_met;
  r.summary_json = "{\"success\": false, \"x\": 0.1}";
  write_record(d, r);
  std::ofstream(d / "runs" / "half.json.tmp123") << "{";  // a write cut short by SIGKILL
  const auto got = load_records(d);
  ASSERT_EQ(got.size(), 1u);
  const RunRecord& g = got.at("robust.g0.s5");
  EXPECT_EQ(g.seed, 5u);
  EXPECT_EQ(g.status, RunStatus::criteria_not_met);
  EXPECT_EQ(g.grid, r.grid);
  EXPECT_NE(g.summary_json.find("\"x\":0.1"), std::string::npos) << g.summary_json;
  EXPECT_FALSE(fs::exists(d / "runs" / "half.json.tmp123"));
  // the same definition again: accepted; another: refused, naming the field
  EXPECT_NO_THROW(prepare_sweep_dir(d, "{\"a\": 1}\n"));
  try {
    prepare_sweep_dir(d, "{\"a\": 2}\n");
    ADD_FAILURE() << "another sweep's folder was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("another sweep's results (a differs"), std::string::npos)
        << e.what();
  }
  const fs::path foreign = d.parent_path() / "foreign";
  fs::create_directories(foreign);
  std::ofstream(foreign / "notes.txt") << "mine";
  EXPECT_THROW(prepare_sweep_dir(foreign, "{}\n"), std::invalid_argument);
  EXPECT_TRUE(fs::exists(foreign / "notes.txt"));
  fs::remove_all(d.parent_path());
}

TEST(SweepCli, SameCsvWhateverTheWorkerCountAndResumedAfterSigkill) {
  const fs::path d = temp_dir("cli");
  const std::string seeds = "--seeds 1..8 ";
  Result one = run_skein(kShort + seeds + "--jobs 1 --out '" + (d / "one").string() + "'");
  ASSERT_EQ(one.status, 0) << one.out;
  Result two = run_skein(kShort + seeds + "--jobs 2 --out '" + (d / "two").string() + "'");
  ASSERT_EQ(two.status, 0) << two.out;
  const std::string csv = read(d / "one" / "sweep.csv");
  EXPECT_EQ(csv, read(d / "two" / "sweep.csv"));
  // 2 variants x 8 seeds, one header; the hashes differ between seeds (the kicks are seeded)
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 17);
  EXPECT_NE(csv.find("robust.g0.s1,robust,1,ok"), std::string::npos) << csv;
  EXPECT_NE(csv.find("nominal.g0.s8,nominal,8,"), std::string::npos) << csv;
  EXPECT_TRUE(fs::exists(d / "one" / "sweep.md"));
  EXPECT_TRUE(fs::exists(d / "one" / "sweep_timing.csv"));
  EXPECT_FALSE(fs::exists(d / "one" / "work"));

  // SIGKILL mid-way, then the same command: the same sweep.csv
  const fs::path k = d / "killed";
  const std::string cmd = "cd '" + kRepo.string() + "' && exec '" + std::string(SKEIN_EXECUTABLE) +
                          "' " + kShort + seeds + "--jobs 2 --out '" + k.string() +
                          "' >/dev/null 2>&1";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto records = [&] {
    if (!fs::exists(k / "runs")) return 0;
    int n = 0;
    for (const auto& e : fs::directory_iterator(k / "runs")) n += e.path().extension() == ".json";
    return n;
  };
  while (records() < 3 &&
         std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 120)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  kill(pid, SIGKILL);
  int st = 0;
  waitpid(pid, &st, 0);
  const int before = records();
  EXPECT_GE(before, 3);
  EXPECT_LT(before, 16) << "the sweep finished before it could be killed";
  Result resumed = run_skein(kShort + seeds + "--jobs 2 --out '" + k.string() + "'");
  ASSERT_EQ(resumed.status, 0) << resumed.out;
  EXPECT_NE(resumed.out.find(std::to_string(before) + " skipped as already recorded"),
            std::string::npos)
      << resumed.out;
  EXPECT_EQ(read(k / "sweep.csv"), csv);
  fs::remove_all(d);
}

TEST(SweepCli, TimedOutRunsAreRecordedAndTheSweepGoesOn) {
  const fs::path d = temp_dir("timeout");
  Result r = run_skein(kShort + "--seeds 1..2 --variants robust --run-timeout 0.001 --out '" +
                       (d / "t").string() + "'");
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string csv = read(d / "t" / "sweep.csv");
  EXPECT_NE(csv.find("robust.g0.s1,robust,1,timed_out"), std::string::npos) << csv;
  EXPECT_NE(csv.find("robust.g0.s2,robust,2,timed_out"), std::string::npos) << csv;
  EXPECT_NE(read(d / "t" / "sweep.md").find("| robust | 2 | – | – | – | – | 2 |"),
            std::string::npos)
      << read(d / "t" / "sweep.md");
  EXPECT_TRUE(fs::exists(d / "t" / "kept" / "robust.g0.s1")) << "failing runs are kept";
  fs::remove_all(d);
}

TEST(SweepCli, GridPointsAreRunsAndTheReportHasTheirRates) {
  const fs::path d = temp_dir("grid");
  Result r = run_skein(kShort +
                       "--seeds 1..2 --variants nominal --grid controller.horizon=3,5 "
                       "--out '" +
                       (d / "g").string() + "'");
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string csv = read(d / "g" / "sweep.csv");
  EXPECT_NE(csv.find("id,variant,controller.horizon,seed,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("nominal.g1.s2,nominal,5,2,"), std::string::npos) << csv;
  const std::string md = read(d / "g" / "sweep.md");
  EXPECT_NE(md.find("| nominal, controller.horizon=3 | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| nominal, controller.horizon=5 | 2 |"), std::string::npos) << md;
  fs::remove_all(d);
}

// --keep-going: a grid point the loader refuses (horizon 0) is printed with the loader's message
// and its runs are recorded as errors carrying it; the other point's runs are as without the
// refused one. Every point refused: still refused before any run.
TEST(SweepCli, KeepGoingRecordsARefusedGridPointsRunsAsErrors) {
  const fs::path d = temp_dir("keep_going");
  Result r = run_skein(kShort +
                       "--seeds 1..2 --variants robust --grid controller.horizon=0,10 --keep-going "
                       "--out '" +
                       (d / "k").string() + "'");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("[sweep] refused (--keep-going: its runs are recorded as errors): "),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("controller.horizon"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(variant robust, grid controller.horizon=0)"), std::string::npos) << r.out;
  const std::string csv = read(d / "k" / "sweep.csv");
  for (const char* id : {"robust.g0.s1,robust,0,1,error,2,", "robust.g0.s2,robust,0,2,error,2,"})
    EXPECT_NE(csv.find(id), std::string::npos) << id << "\n" << csv;
  EXPECT_NE(csv.find("robust.g1.s1,robust,10,1,ok,0,"), std::string::npos) << csv;
  EXPECT_NE(
      read(d / "k" / "sweep.md").find("| robust, controller.horizon=0 | 2 | – | – | – | – | 2 |"),
      std::string::npos)
      << read(d / "k" / "sweep.md");
  // the same sweep without the refused point flies the same trajectories for the other one
  Result alone = run_skein(kShort +
                           "--seeds 1..2 --variants robust --grid controller.horizon=10 "
                           "--out '" +
                           (d / "a").string() + "'");
  ASSERT_EQ(alone.status, 0) << alone.out;
  const std::string a = read(d / "a" / "sweep.csv");
  const auto hash_of = [](const std::string& text, const std::string& id) {
    const size_t at = text.find("\n" + id + ",");
    if (at == std::string::npos) return std::string();
    const std::string row = text.substr(at + 1, text.find('\n', at + 1) - at - 1);
    std::smatch m;  // the trajectory hash: the row's one 16-hex-digit cell
    return std::regex_search(row, m, std::regex(",([0-9a-f]{16}),")) ? m[1].str() : std::string();
  };
  for (const char* s : {"1", "2"}) {
    const std::string h = hash_of(csv, std::string("robust.g1.s") + s);
    EXPECT_FALSE(h.empty()) << csv;
    EXPECT_EQ(h, hash_of(a, std::string("robust.g0.s") + s)) << "seed " << s;
  }
  // every point refused: nothing would run, refused before any run
  Result none = run_skein(kShort +
                          "--seeds 1 --variants robust --grid controller.horizon=0,-1 "
                          "--keep-going --out '" +
                          (d / "n").string() + "'");
  EXPECT_EQ(none.status, 2) << none.out;
  EXPECT_NE(none.out.find("every (variant, grid point) is refused, nothing would run"),
            std::string::npos)
      << none.out;
  EXPECT_FALSE(fs::exists(d / "n"));
  fs::remove_all(d);
}

// A file with variants swept without --variants flies its variants, not the file as written: the
// sweep says so, naming them (a command written before the file had variants changes meaning);
// with --variants it says nothing.
TEST(SweepCli, WithoutVariantsItNamesTheVariantsItFlies) {
  const fs::path d = temp_dir("variants_note");
  const std::string args =
      "sweep scenarios/case3.yaml --set duration_s=1 --set 'timeline=[]' --set "
      "'success={targets: []}' --no-plots --seeds 1 --jobs 1";
  Result all = run_skein(args + " --out '" + (d / "all").string() + "'");
  ASSERT_EQ(all.status, 0) << all.out;
  EXPECT_NE(all.out.find("[sweep] variants: robust, nominal (all of the file's; --variants base "
                         "flies the file as written)"),
            std::string::npos)
      << all.out;
  Result base = run_skein(args + " --variants base --out '" + (d / "base").string() + "'");
  ASSERT_EQ(base.status, 0) << base.out;
  EXPECT_EQ(base.out.find("[sweep] variants:"), std::string::npos) << base.out;
}

TEST(SweepCli, BadInputIsRefusedBeforeAnyRun) {
  const fs::path d = temp_dir("bad");
  const std::string out = " --out '" + (d / "o").string() + "'";
  const struct {
    std::string args, expect;
  } cases[] = {
      {"--seeds 5..3", "--seeds 5..3: empty range"},
      {"--seeds 1..2 --grid controller.no_such_key=1,2", "no_such_key"},
      {"--seeds 1..2 --grid controller.horizon=3,0", "controller.horizon"},
      {"--seeds 1..2 --grid controller.horizon=3 --grid controller.horizon=4",
       "--grid controller.horizon: the key is given twice"},
      {"--seeds 1..2 --variants robust,nosuch", "--variants nosuch"},
      {"--seeds 1..2 --jobs -1", "--jobs -1"},
      {"--seeds 1..2 --run-timeout -1", "--run-timeout"},
      {"--seeds 1..2 --keep-runs some", "--keep-runs some"},
  };
  for (const auto& c : cases) {
    Result r = run_skein(kShort + c.args + out);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.out;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.args << "\n" << r.out;
    EXPECT_FALSE(fs::exists(d / "o")) << c.args << ": the folder was created";
  }
  // another sweep's folder: refused, its results untouched
  Result first = run_skein(kShort + "--seeds 1 --variants robust" + out);
  ASSERT_EQ(first.status, 0) << first.out;
  const std::string csv = read(d / "o" / "sweep.csv");
  Result other = run_skein(kShort + "--seeds 2 --variants robust" + out);
  EXPECT_EQ(other.status, 2) << other.out;
  EXPECT_NE(other.out.find("holds another sweep's results (seeds differs"), std::string::npos)
      << other.out;
  EXPECT_EQ(read(d / "o" / "sweep.csv"), csv);
  // a folder with somebody else's files
  fs::create_directories(d / "foreign");
  std::ofstream(d / "foreign" / "thesis.tex") << "x";
  Result foreign = run_skein(kShort + "--seeds 1" + " --out '" + (d / "foreign").string() + "'");
  EXPECT_EQ(foreign.status, 2) << foreign.out;
  EXPECT_NE(foreign.out.find("not a sweep's"), std::string::npos) << foreign.out;
  Result help = run_skein("sweep --help");
  EXPECT_EQ(help.status, 0);
  for (const char* o : {"--variants", "--seeds", "--grid", "--set", "--out", "--jobs",
                        "--run-timeout", "--keep-runs", "--no-plots", "--quiet", "--keep-going"})
    EXPECT_NE(help.out.find(o), std::string::npos) << o;
  fs::remove_all(d);
}
