// The viewer in a real browser (label `browser`, docs/viewer.md "The browser test"): Debian's
// headless Chromium, WebGL on SwiftShader, opens the pages of a case 2 run, a fleet100 run, a case
// 6 run, a case 3 nominal run that crashed (found in a sweep by its events.jsonl, not assumed) and
// that sweep's dashboard; reads the scene back from the page's own state (#skein-state) and checks
// it against the run folder; and takes the screenshots of docs/images/ (checked not to be blank).
// The screenshots land in <build>/browser/screenshots/; scripts/viewer_screenshots.sh copies them
// into docs/images/. Fails, never skips, when chromium is missing.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "render/renderer.h"
#include "tests/cli_support.h"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using clock_type = std::chrono::steady_clock;

const fs::path kWork = SKEIN_BROWSER_WORK;

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

double seconds_since(clock_type::time_point t0) {
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}

std::string chromium() {
  const char* env = std::getenv("SKEIN_CHROMIUM");
  if (env && *env) return env;
  const auto r = skein::test::run_shell("command -v chromium 2>/dev/null");
  std::string p = r.out.substr(0, r.out.find('\n'));
  return p;
}

// What the page says about itself, and its screenshot. The flags: SwiftShader's WebGL without a
// GPU (Chromium 156 wants --enable-unsafe-swiftshader for it), no sandbox (root in CI), a profile
// of its own, one window size for the screenshots.
struct Page {
  std::string state;  // #skein-state's JSON text; empty when the DOM held none (then `problem`)
  std::string problem;
  fs::path screenshot;
  double seconds = 0;
};
// Runs on a worker thread (several pages at once: each launch has its own profile folder), so it
// reports instead of asserting; the test asserts on the result.
Page open_page(const fs::path& html, const std::string& hash, const std::string& shot) {
  Page p;
  const std::string exe = chromium();
  if (exe.empty()) {
    p.problem = "chromium not found";
    return p;
  }
  fs::create_directories(kWork / "screenshots");
  p.screenshot = kWork / "screenshots" / shot;
  fs::remove(p.screenshot);
  const fs::path profile = kWork / ("profile_" + shot);
  const std::string url =
      "file://" + fs::absolute(html).string() + (hash.empty() ? "" : "#" + hash);
  const std::string cmd = "'" + exe +
                          "' --headless --no-sandbox --use-angle=swiftshader "
                          "--enable-unsafe-swiftshader --disable-gpu-sandbox --no-first-run "
                          "--disable-extensions --hide-scrollbars --user-data-dir='" +
                          profile.string() + "' --window-size=1280,800 --screenshot='" +
                          p.screenshot.string() + "' --dump-dom '" + url + "' 2>/dev/null";
  const auto t0 = clock_type::now();
  const auto r = skein::test::run_shell(cmd);
  p.seconds = seconds_since(t0);
  std::error_code ec;
  fs::remove_all(profile, ec);
  const std::string open = "<pre id=\"skein-state\" hidden=\"\">";
  const std::size_t a = r.out.find(open);
  if (a == std::string::npos) {
    p.problem = "no #skein-state in the DOM of " + url + ":\n" + r.out.substr(0, 2000);
    return p;
  }
  const std::size_t b = r.out.find("</pre>", a);
  std::string text = r.out.substr(a + open.size(), b - a - open.size());
  // the DOM dump escapes the state's text
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"&quot;", "\""}, {"&lt;", "<"}, {"&gt;", ">"}, {"&amp;", "&"}}) {
    for (std::size_t k; (k = text.find(from)) != std::string::npos;)
      text.replace(k, from.size(), to);
  }
  if (json::parse(text, nullptr, false).is_discarded())
    p.problem = "the state is not JSON: " + text;
  else
    p.state = text;
  return p;
}

// Every page at once (Chromium's start-up dominates and is mostly waiting): the pages in order.
struct PageJob {
  fs::path html;
  std::string hash, shot;
};
std::vector<Page> open_pages(const std::vector<PageJob>& jobs) {
  std::vector<std::future<Page>> running;
  running.reserve(jobs.size());
  for (const auto& j : jobs)
    running.push_back(std::async(std::launch::async, open_page, j.html, j.hash, j.shot));
  std::vector<Page> pages;
  pages.reserve(running.size());
  for (auto& f : running) pages.push_back(f.get());
  return pages;
}

// Not blank: the luminance varies, and more than 3 % of the pixels differ from the commonest
// colour (a page that failed shows its background and at most a line of text).
void expect_not_blank(const fs::path& png) {
  ASSERT_TRUE(fs::exists(png)) << png;
  const skein::render::Image im = skein::render::read_png(png);
  ASSERT_GT(im.width_px, 100);
  std::vector<long> hist(1 << 12, 0);
  double sum = 0, sum2 = 0;
  const long n = static_cast<long>(im.width_px) * im.height_px;
  for (long i = 0; i < n; ++i) {
    const int r = im.rgb[3 * i], g = im.rgb[3 * i + 1], b = im.rgb[3 * i + 2];
    ++hist[((r >> 4) << 8) | ((g >> 4) << 4) | (b >> 4)];
    const double y = 0.299 * r + 0.587 * g + 0.114 * b;
    sum += y;
    sum2 += y * y;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  const long top = *std::max_element(hist.begin(), hist.end());
  EXPECT_GT(var, 50.0) << png << ": luminance variance " << var;
  EXPECT_GT(1.0 - static_cast<double>(top) / n, 0.03) << png << ": nearly one colour";
}

int count_lines(const fs::path& p) {
  const std::string t = slurp(p);
  return static_cast<int>(std::count(t.begin(), t.end(), '\n'));
}

json report;  // timings and measurements, written to <work>/browser_report.json at the end

fs::path run(const std::string& name, const std::string& args) {
  fs::path dir = kWork / name;
  const auto t0 = clock_type::now();
  const auto r = skein::test::run_skein(args + " --out '" + dir.string() + "' --overwrite --quiet");
  report["runs"][name] = seconds_since(t0);
  EXPECT_EQ(r.status, 0) << r.out;
  return dir;
}

void view(const fs::path& dir) {
  const auto t0 = clock_type::now();
  const auto r = skein::test::run_skein("view '" + dir.string() + "'");
  report["view_s"][dir.filename().string()] = seconds_since(t0);
  EXPECT_EQ(r.status, 0) << r.out;
}

// The state checked against the run folder: vehicles, obstacles, time range.
void expect_scene(const json& st, const fs::path& dir) {
  const json scene = json::parse(slurp(dir / "scene.json"));
  ASSERT_TRUE(st.value("ready", false)) << st.dump();
  EXPECT_EQ(st["vehicles"].get<std::size_t>(), scene["vehicles"].size());
  EXPECT_EQ(st["obstacles"].get<std::size_t>(), scene["obstacles"].size());
  const std::string traj = slurp(dir / "trajectory.csv");
  const std::size_t l2 = traj.find('\n') + 1;
  const double t_first = std::stod(traj.substr(traj.find(',', l2) + 1));
  const std::size_t last = traj.rfind('\n', traj.size() - 2) + 1;
  const double t_last = std::stod(traj.substr(traj.find(',', last) + 1));
  EXPECT_NEAR(st["t_begin"].get<double>(), t_first, 1e-5);
  EXPECT_NEAR(st["t_end"].get<double>(), t_last, 1e-4);
  EXPECT_EQ(st["samples"].get<int>(),
            (count_lines(dir / "trajectory.csv") - 1) / static_cast<int>(scene["vehicles"].size()));
}

TEST(Browser, ViewersAndDashboardInHeadlessChromium) {
  ASSERT_FALSE(chromium().empty())
      << "chromium not found: the browser test needs Debian's chromium (apt-get install chromium; "
         "scripts/setup.sh --test installs it)";
  fs::create_directories(kWork);
  const auto t_all = clock_type::now();

  // the runs: case 2 with figures on (its viewer is the run's own), the others headless + view
  const fs::path case2 = run("case2", "run scenarios/case2.yaml --seed 3");
  ASSERT_TRUE(fs::exists(case2 / "viewer.html")) << "skein run with figures on writes viewer.html";
  const fs::path fleet = run("fleet100", "run scenarios/fleet100.yaml --no-render --threads 2");
  view(fleet);
  const fs::path case6 = run("case6", "run scenarios/case6.yaml --no-render");
  view(case6);
  const fs::path sweep = kWork / "sweep_case3";
  fs::remove_all(sweep);
  {
    const auto t0 = clock_type::now();
    const auto r = skein::test::run_skein(
        "sweep scenarios/case3.yaml --variants nominal --seeds 1..6 --no-plots --quiet --jobs 2 "
        "--out '" +
        sweep.string() + "'");
    report["runs"]["sweep_case3_nominal_1..6"] = seconds_since(t0);
    ASSERT_EQ(r.status, 0) << r.out;
  }
  view(sweep);
  // a kept run that crashed, by its events.jsonl
  fs::path crashed;
  int crash_events = 0;
  double crash_t = 0;
  for (const auto& e : fs::directory_iterator(sweep / "kept")) {
    std::istringstream in(slurp(e.path() / "events.jsonl"));
    std::string line;
    int n = 0;
    double t = 0;
    while (std::getline(in, line)) {
      const json j = json::parse(line);
      if (j["kind"] == "crash") {
        if (n == 0) t = j["time_s"].get<double>();
        ++n;
      }
    }
    if (n > 0 && crashed.empty()) {
      crashed = e.path();
      crash_events = n;
      crash_t = t;
    }
  }
  ASSERT_FALSE(crashed.empty())
      << "no case 3 nominal run of seeds 1..6 crashed (their events.jsonl "
         "hold no crash): choose other seeds for this test";
  report["crash_run"] = crashed.filename().string();

  const auto t_browser = clock_type::now();
  // case 2 at a quarter, half and three quarters of the run; fleet100 with its frame rate
  // (bench=30: 30 frames over the whole run, timed); case 6 in 3D; the crash (after it, and
  // before it); the dashboard
  const json scene2 = json::parse(slurp(case2 / "scene.json"));
  const json scene6 = json::parse(slurp(case6 / "scene.json"));
  EXPECT_EQ(scene6["dims"].get<int>(), 3);
  const double d2 = scene2["duration_s"].get<double>();
  auto at = [](double t, const char* rest) {
    char hash[96];
    std::snprintf(hash, sizeof(hash), "t=%.2f%s", t, rest);
    return std::string(hash);
  };
  std::vector<PageJob> jobs = {
      {case2 / "viewer.html", at(0.25 * d2, "&view=top"), "viewer_case2_t1.png"},
      {case2 / "viewer.html", at(0.50 * d2, "&view=top"), "viewer_case2_t2.png"},
      {case2 / "viewer.html", at(0.75 * d2, "&view=top"), "viewer_case2_t3.png"},
      {fleet / "viewer.html", "t=15", "viewer_fleet100.png"},
      {case6 / "viewer.html", at(0.6 * scene6["duration_s"].get<double>(), "&view=orbit"),
       "viewer_case6_3d.png"},
      {crashed / "viewer.html", at(crash_t + 0.5, "&view=top"), "viewer_case3_nominal_crash.png"},
      {crashed / "viewer.html", at(std::max(0.0, crash_t - 0.5), ""), "before_crash.png"},
      {sweep / "index.html", "", "sweep_dashboard.png"}};
  const std::vector<Page> pages = open_pages(jobs);
  // the frame rate alone (not while the other pages load): 60 frames over the whole run
  const Page bench = open_page(fleet / "viewer.html", "t=15&bench=60", "fleet100_bench.png");
  ASSERT_TRUE(bench.problem.empty()) << bench.problem;
  const json bench_state = json::parse(bench.state);
  std::vector<json> states;
  states.reserve(pages.size());
  for (const auto& pg : pages) states.push_back(pg.state.empty() ? json() : json::parse(pg.state));
  for (std::size_t k = 0; k < pages.size(); ++k) {
    ASSERT_TRUE(pages[k].problem.empty()) << jobs[k].shot << ": " << pages[k].problem;
    report["pages"][jobs[k].shot] = pages[k].seconds;
    if (jobs[k].shot != "before_crash.png") expect_not_blank(pages[k].screenshot);
  }
  for (std::size_t k = 0; k < 3; ++k) {
    const json& st = states[k];
    expect_scene(st, case2);
    EXPECT_NEAR(st["t"].get<double>(),
                std::round((0.25 * static_cast<double>(k + 1)) * d2 * 100) / 100, 1e-6);
    EXPECT_GT(st["plans_visible"].get<int>(), 0) << "plans drawn at " << jobs[k].hash;
    EXPECT_EQ(st["crash_markers"].get<int>(), 0);
  }
  {
    const json& st = states[3];
    expect_scene(st, fleet);
    EXPECT_EQ(st["vehicles"].get<int>(), 100);
    ASSERT_TRUE(bench_state.contains("bench")) << bench_state.dump();
    EXPECT_GT(bench_state["bench"]["fps"].get<double>(), 0.0);
    report["fleet100"] = {{"viewer_bytes", fs::file_size(fleet / "viewer.html")},
                          {"bench", bench_state["bench"]},
                          {"bench_page_s", bench.seconds},
                          {"antialias", bench_state["antialias"]},
                          {"webgl_renderer", bench_state["webgl_renderer"]}};
  }
  expect_scene(states[4], case6);
  {
    const json& st = states[5];
    expect_scene(st, crashed);
    EXPECT_EQ(st["crash_markers"].get<int>(), crash_events);
    EXPECT_GE(st["crash_markers_visible"].get<int>(), 1);
    EXPECT_EQ(states[6]["crash_markers_visible"].get<int>(), 0)
        << "a crash marker before the crash";
  }
  {
    const json& st = states[7];
    ASSERT_TRUE(st.value("ready", false));
    EXPECT_EQ(st["groups"].get<int>(), 1);
    int kept = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(sweep / "kept")) ++kept;
    EXPECT_EQ(st["viewer_links"].get<int>(), kept);
  }
  report["browser_s"] = seconds_since(t_browser);
  report["total_s"] = seconds_since(t_all);
  std::ofstream(kWork / "browser_report.json") << report.dump(2) << "\n";
  std::printf("%s\n", report.dump(2).c_str());
}

}  // namespace
