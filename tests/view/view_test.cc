// The run viewer (view/viewer.h) and the run outputs it reads (plans.csv, scene.json): what the
// page holds is the run folder (checked against the CSVs read independently here), the plans are
// the controller's, the obstacles are the ground truth's, and every bad input is refused naming the
// file, line and field with exit 2 — never a page.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/input_error.h"
#include "cosim/run.h"
#include "cosim/scenario.h"
#include "tests/cli_support.h"
#include "view/viewer.h"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// CSV rows as maps column → text (independent of view/'s reader)
std::vector<std::map<std::string, std::string>> csv(const fs::path& p) {
  std::istringstream in(slurp(p));
  std::string line;
  std::vector<std::string> head;
  std::vector<std::map<std::string, std::string>> rows;
  auto split = [](const std::string& l) {
    std::vector<std::string> f;
    std::stringstream ss(l);
    std::string x;
    while (std::getline(ss, x, ',')) f.push_back(x);
    return f;
  };
  std::getline(in, line);
  head = split(line);
  while (std::getline(in, line)) {
    const auto f = split(line);
    std::map<std::string, std::string> r;
    for (std::size_t i = 0; i < head.size() && i < f.size(); ++i) r[head[i]] = f[i];
    rows.push_back(r);
  }
  return rows;
}

std::vector<std::uint8_t> unbase64(const std::string& s) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    return c == '+' ? 62 : 63;
  };
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i + 3 < s.size(); i += 4) {
    const int a = val(s[i]), b = val(s[i + 1]);
    out.push_back(static_cast<std::uint8_t>((a << 2) | (b >> 4)));
    if (s[i + 2] != '=') {
      const int c = val(s[i + 2]);
      out.push_back(static_cast<std::uint8_t>(((b & 15) << 4) | (c >> 2)));
      if (s[i + 3] != '=') out.push_back(static_cast<std::uint8_t>(((c & 3) << 6) | val(s[i + 3])));
    }
  }
  return out;
}
std::vector<float> floats(const std::string& b64) {
  const auto b = unbase64(b64);
  std::vector<float> v(b.size() / 4);
  std::memcpy(v.data(), b.data(), v.size() * 4);
  return v;
}

// One run per scenario for the whole suite (headless: no figures, so no viewer by the run itself)
struct Runs {
  fs::path root = skein::test::scratch_dir("view");
  fs::path run(const std::string& file, const std::string& variant, uint64_t seed,
               std::vector<std::string> sets = {}) {
    fs::path dir = root / (file + "-" + variant + "-" + std::to_string(seed));
    if (fs::exists(dir / "summary.json")) return dir;
    skein::cosim::LoadOptions lo;
    lo.variant = variant;
    lo.seed = seed;
    lo.overrides = std::move(sets);
    const auto sc =
        skein::cosim::load_scenario(fs::path(SKEIN_SOURCE_DIR) / "scenarios" / file, lo);
    skein::cosim::RunOptions ro;
    ro.out_dir = dir;
    ro.render = false;
    ro.quiet = true;
    skein::cosim::run_scenario(sc, ro);
    return dir;
  }
  ~Runs() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
};
Runs& runs() {
  static Runs r;  // the suite's shared run folders, removed at exit
  return r;
}

TEST(PlansCsv, OnePlanPerSolveWithASolutionStartingAtItsTick) {
  const fs::path dir = runs().run("case2.yaml", "", 3);
  const std::string head = slurp(dir / "plans.csv").substr(0, 60);
  EXPECT_EQ(head.substr(0, head.find('\n')),
            "tick,time_s,vehicle,name,k,t_s,x_m,y_m,z_m,hover_box_m");
  const auto plans = csv(dir / "plans.csv");
  const auto solves = csv(dir / "solves.csv");
  long with_solution = 0;
  for (const auto& s : solves)
    with_solution += s.at("status") == "optimal" || s.at("status") == "node_limit";
  long starts = 0;
  const json scene = json::parse(slurp(dir / "scene.json"));
  const double tick_s = scene["tick_s"].get<double>(), alt = scene["altitude_m"].get<double>();
  double prev_t = 0;
  for (std::size_t i = 0; i < plans.size(); ++i) {
    const auto& p = plans[i];
    const long k = std::stol(p.at("k"));
    const double t = std::stod(p.at("t_s"));
    if (k == 0) {
      ++starts;
      // a plan starts where its solve measured: at its tick
      EXPECT_NEAR(t, std::stod(p.at("tick")) * tick_s, 1e-9) << "row " << i + 2;
    } else {
      EXPECT_EQ(std::stol(plans[i - 1].at("k")), k - 1) << "row " << i + 2;
      EXPECT_GT(t, prev_t) << "row " << i + 2;
    }
    EXPECT_DOUBLE_EQ(std::stod(p.at("z_m")), alt) << "planar: at the altitude, row " << i + 2;
    prev_t = t;
  }
  EXPECT_GT(starts, 100);
  EXPECT_EQ(starts, with_solution);
}

TEST(PlansCsv, PlanStartsAtTheMeasuredPositionWithinTheKick) {
  // x[0] of a plan is the measured state at its tick: the trajectory sample of that step plus at
  // most the tick's kick (case 2: |w|∞ ≤ 0.03 m)
  const fs::path dir = runs().run("case2.yaml", "", 3);
  const auto traj = csv(dir / "trajectory.csv");
  std::map<std::pair<std::string, std::string>, const std::map<std::string, std::string>*> at;
  const json scene = json::parse(slurp(dir / "scene.json"));
  for (const auto& r : traj) at[{r.at("time_s"), r.at("vehicle")}] = &r;
  int compared = 0;
  for (const auto& p : csv(dir / "plans.csv")) {
    if (p.at("k") != "0") continue;
    const auto it = at.find({p.at("time_s"), p.at("vehicle")});
    if (it == at.end()) continue;
    for (const char* a : {"x_m", "y_m"})
      EXPECT_LE(std::fabs(std::stod(p.at(a)) - std::stod(it->second->at(a))), 0.03 + 1e-9)
          << a << " tick " << p.at("tick") << " vehicle " << p.at("vehicle");
    ++compared;
  }
  EXPECT_GT(compared, 100);
}

TEST(PlansCsv, RobustPlansEndInTheirHoverBoxNominalOnesHaveNone) {
  const fs::path robust = runs().run("case3.yaml", "robust", 3);
  const fs::path nominal = runs().run("case3.yaml", "nominal", 3);
  const auto r = csv(robust / "plans.csv"), n = csv(nominal / "plans.csv");
  ASSERT_FALSE(r.empty());
  ASSERT_FALSE(n.empty());
  for (const auto& p : r) EXPECT_GT(std::stod(p.at("hover_box_m")), 0.0);
  for (const auto& p : n) EXPECT_EQ(std::stod(p.at("hover_box_m")), 0.0);
}

TEST(SceneJson, ObstacleMeshesLieOnTheGroundTruthsWorldPolytopes) {
  const fs::path dir = runs().run("case2.yaml", "", 3);
  skein::cosim::LoadOptions lo;
  const auto sc =
      skein::cosim::load_scenario(fs::path(SKEIN_SOURCE_DIR) / "scenarios/case2.yaml", lo);
  const json scene = json::parse(slurp(dir / "scene.json"));
  ASSERT_EQ(scene["obstacles"].size(), sc.obstacles.size());
  ASSERT_EQ(scene["vehicles"].size(), sc.vehicles.size());
  for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
    const auto& o = scene["obstacles"][i];
    EXPECT_EQ(o["name"], sc.obstacles[i].name);
    EXPECT_EQ(o["drawn_as"], "mesh");
    const auto v = o["vertices_m"].get<std::vector<double>>();
    ASSERT_GE(v.size(), 12u);
    for (std::size_t k = 0; k < v.size(); k += 3) {
      const Eigen::Vector3d p(v[k], v[k + 1], v[k + 2]);
      // on the boundary of the world polytope (to the file's 1 µm rounding)
      EXPECT_NEAR(sc.obstacles[i].polytope_W->signed_distance(p), 0.0, 2e-6)
          << o["name"] << " " << k / 3;
    }
    EXPECT_EQ(o["triangles"].size() % 3, 0u);
  }
}

TEST(SceneJson, PopUpsCarryTheirFirstDetectionFromTheEvents) {
  // case 4: a pop-up pillar, detected by the leader first; scene.json's detected_s is the time of
  // the first popup_detected event naming it (events.jsonl)
  const fs::path dir = runs().run("case4.yaml", "", 1);
  const json scene = json::parse(slurp(dir / "scene.json"));
  std::istringstream in(slurp(dir / "events.jsonl"));
  std::string line;
  int popups = 0;
  for (const auto& o : scene["obstacles"]) {
    if (o["known_in_advance"].get<bool>()) {
      EXPECT_TRUE(o["detected_s"].is_null()) << o["name"];
      continue;
    }
    ++popups;
    double first = -1;
    // the quoted name built by appends: gcc 12's -Wrestrict misfires on "'" + name + "'"
    std::string quoted = "'";
    quoted += o["name"].get<std::string>();
    quoted += "'";
    in.clear();
    in.seekg(0);
    while (std::getline(in, line)) {
      const json e = json::parse(line);
      if (e["kind"] == "popup_detected" &&
          e["detail"].get<std::string>().find(quoted) != std::string::npos) {
        first = e["time_s"].get<double>();
        break;
      }
    }
    ASSERT_GE(first, 0.0) << "case 4's pop-up is detected";
    EXPECT_EQ(o["detected_s"].get<double>(), first) << o["name"];
  }
  EXPECT_EQ(popups, 1);
}

TEST(Viewer, PageHoldsTheRunFolderAndFetchesNothing) {
  const fs::path dir = runs().run("case2.yaml", "", 3);
  const skein::view::ViewerInfo info = skein::view::write_run_viewer(dir);
  const std::string html = slurp(dir / "viewer.html");
  EXPECT_EQ(info.bytes, html.size());
  // three.js r111 inlined, nothing loaded from elsewhere
  EXPECT_NE(html.find("REVISION=\"111\""), std::string::npos);
  EXPECT_NE(html.find("OrbitControls"), std::string::npos);
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  const std::string open = "<script id=\"skein-data\" type=\"application/json\">";
  const std::size_t a = html.find(open) + open.size(), b = html.find("</script>", a);
  const json data = json::parse(html.substr(a, b - a));
  const auto traj = csv(dir / "trajectory.csv");
  const std::size_t nv = data["vehicles"].size();
  EXPECT_EQ(static_cast<int>(nv), info.vehicles);
  const auto pos = floats(data["arrays"]["positions"].get<std::string>());
  ASSERT_EQ(pos.size(), traj.size() * 3);
  for (std::size_t r = 0; r < traj.size(); ++r) {
    EXPECT_EQ(pos[3 * r], static_cast<float>(std::stod(traj[r].at("x_m")))) << r;
    EXPECT_EQ(pos[3 * r + 2], static_cast<float>(std::stod(traj[r].at("z_m")))) << r;
  }
  const auto times = floats(data["arrays"]["times"].get<std::string>());
  EXPECT_EQ(times.size(), traj.size() / nv);
  EXPECT_EQ(info.samples, times.size());
  long plan_starts = 0;
  for (const auto& p : csv(dir / "plans.csv")) plan_starts += p.at("k") == "0";
  EXPECT_EQ(static_cast<long>(info.plans), plan_starts);
  EXPECT_EQ(floats(data["arrays"]["plan_at"].get<std::string>()).size(), info.plans);
  EXPECT_EQ(data["obstacles"].size(), json::parse(slurp(dir / "scene.json"))["obstacles"].size());
}

// a copy of the run folder to damage
fs::path damaged_copy(const fs::path& dir, const std::string& tag) {
  fs::path d = runs().root / ("bad-" + tag);
  fs::remove_all(d);
  fs::copy(dir, d, fs::copy_options::recursive);
  fs::remove(d / "viewer.html");
  return d;
}

void expect_refused(const fs::path& d, const std::string& text) {
  const auto r = skein::test::run_skein("view '" + d.string() + "'");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find(text), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "viewer.html")) << "a page was written for bad input";
}

TEST(ViewerBadInput, MissingFileIsNamed) {
  const fs::path d = damaged_copy(runs().run("case2.yaml", "", 3), "missing");
  fs::remove(d / "plans.csv");
  expect_refused(d, (d / "plans.csv").string() + ": missing");
  fs::remove(d / "scene.json");
  expect_refused(d, (d / "scene.json").string() + ": missing");
}

TEST(ViewerBadInput, TruncatedTrajectoryNamesTheLine) {
  const fs::path src = runs().run("case2.yaml", "", 3);
  // cut mid-line: the last line has no newline
  {
    const fs::path d = damaged_copy(src, "cut");
    std::string t = slurp(d / "trajectory.csv");
    t.resize(t.size() / 2);
    const std::size_t lines = static_cast<std::size_t>(std::count(t.begin(), t.end(), '\n'));
    std::ofstream(d / "trajectory.csv", std::ios::binary) << t;
    expect_refused(d, (d / "trajectory.csv").string() + " line " + std::to_string(lines + 1) +
                          ": the line is cut short");
  }
  // cut at a line end inside a sample: the sample misses vehicles
  {
    const fs::path d = damaged_copy(src, "cut_sample");
    std::string t = slurp(d / "trajectory.csv");
    t.resize(t.rfind('\n', t.size() - 2) + 1);  // the last row (the last vehicle) removed
    std::ofstream(d / "trajectory.csv", std::ios::binary) << t;
    expect_refused(d, "trajectory.csv line");
    expect_refused(d, "(the file is truncated)");
  }
  // a field that is not a number
  {
    const fs::path d = damaged_copy(src, "field");
    std::string t = slurp(d / "trajectory.csv");
    const std::size_t l3 = t.find('\n', t.find('\n') + 1) + 1;  // line 3
    const std::size_t x = [&] {
      std::size_t p = l3;
      for (int c = 0; c < 4; ++c) p = t.find(',', p) + 1;
      return p;
    }();
    t.replace(x, t.find(',', x) - x, "abc");
    std::ofstream(d / "trajectory.csv", std::ios::binary) << t;
    expect_refused(d,
                   (d / "trajectory.csv").string() + " line 3: field 'x_m': 'abc' is not a number");
  }
}

TEST(ViewerBadInput, NotARunFolder) {
  const fs::path d = runs().root / "empty";
  fs::create_directories(d);
  expect_refused(d, (d / "scene.json").string() + ": missing");
  const auto r = skein::test::run_skein("view '" + (runs().root / "nope").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("no such folder"), std::string::npos) << r.out;
}

TEST(SweepDashboard, RatesAreTheReportsAndForeignRunsAreRefused) {
  const fs::path sw = runs().root / "sweep";
  const auto s = skein::test::run_skein(
      "sweep scenarios/case2.yaml --variants base --seeds 1..2 "
      "--keep-runs all --no-plots --quiet --jobs 2 --out '" +
      sw.string() + "'");
  ASSERT_EQ(s.status, 0) << s.out;
  const auto v = skein::test::run_skein("view '" + sw.string() + "'");
  ASSERT_EQ(v.status, 0) << v.out;
  const std::string index = slurp(sw / "index.html");
  const json rep = json::parse(slurp(sw / "sweep_report.json"));
  ASSERT_EQ(rep["groups"].size(), 1u);
  EXPECT_EQ(rep["groups"][0]["runs"], 2);
  // the rate cell is the report's count and Wilson interval, as sweep.md prints it
  const json& c = rep["groups"][0]["collision"];
  char cell[96];
  std::snprintf(cell, sizeof(cell), "%ld (%.1f %%, %.1f–%.1f)", c["count"].get<long>(),
                100.0 * c["count"].get<double>() / c["of"].get<double>(),
                100.0 * c["lo"].get<double>(), 100.0 * c["hi"].get<double>());
  EXPECT_NE(index.find(cell), std::string::npos) << cell;
  EXPECT_NE(slurp(sw / "sweep.md").find(cell), std::string::npos) << cell;
  for (const auto& e : fs::directory_iterator(sw / "kept")) {
    EXPECT_TRUE(fs::exists(e.path() / "viewer.html")) << e.path();
    EXPECT_NE(index.find("kept/" + e.path().filename().string() + "/viewer.html"),
              std::string::npos);
  }
  // a foreign run folder dropped into kept/
  const fs::path foreign = sw / "kept" / "stranger";
  fs::copy(runs().run("case2.yaml", "", 3), foreign, fs::copy_options::recursive);
  auto r = skein::test::run_skein("view '" + sw.string() + "'");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find(foreign.string() + ": no record"), std::string::npos) << r.out;
  // ... or a kept run replaced by another run under its name
  fs::remove_all(foreign);
  const fs::path first = fs::directory_iterator(sw / "kept")->path();
  fs::remove(first / "summary.json");
  fs::copy_file(runs().run("case2.yaml", "", 3) / "summary.json", first / "summary.json");
  r = skein::test::run_skein("view '" + sw.string() + "'");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find((first / "summary.json").string() + ": field '"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("a foreign run in the sweep folder"), std::string::npos) << r.out;
}

}  // namespace
