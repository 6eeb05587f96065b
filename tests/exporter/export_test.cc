// export_run on synthetic run folders: the files read back as Crazyswarm2 reads them, the planned
// path's heads, the limit check, and every bad input refused by name with nothing written.
#include "exporter/export.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "core/input_error.h"
#include "tests/cli_support.h"

namespace skein::exporter {
namespace {

namespace fs = std::filesystem;

void write(const fs::path& f, const std::string& text) {
  std::ofstream out(f, std::ios::binary);
  out << text;
}

std::string slurp(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// `text` with `n` characters at `offset` after the first `anchor` (at or after `from`) replaced
// by `by`; the test fails if the anchor is missing. (Built from substrings, not
// std::string::replace: gcc 12 -O3 warns -Wrestrict on replace at a computed position, a false
// positive.)
std::string edit(const std::string& text, const std::string& anchor, std::size_t offset,
                 std::size_t n, const std::string& by, std::size_t from = 0) {
  const std::size_t pos = text.find(anchor, from);
  if (pos == std::string::npos || pos + offset + n > text.size()) {
    ADD_FAILURE() << "test bug: '" << anchor << "' not found";
    return text;
  }
  return text.substr(0, pos + offset) + by + text.substr(pos + offset + n);
}

// A vehicle's path in the synthetic runs: a smooth curve at ≤ 1.2 m/s, per vehicle offset in y.
Eigen::Vector3d path_of(int vehicle, double t) {
  return {0.8 * t + 0.4 * std::sin(1.5 * t), 2.0 * vehicle + 0.3 * std::cos(t), 1.0};
}

Eigen::Vector3d velocity_of(double t) {
  return {0.8 + 0.6 * std::cos(1.5 * t), -0.3 * std::sin(t), 0.0};
}

std::string summary_json(double v_max, double a_max, double sim_time_s = 4.0) {
  std::ostringstream s;
  s << R"({"scenario": "synthetic", "variant": "", "trajectory_hash": "abc", "dims": 2,)"
    << R"( "sim_time_s": )" << sim_time_s << R"(, "limits": {"v_max_mps": )" << v_max
    << R"(, "a_max_mps2": )" << a_max << R"(, "d_safe_m": 0.5},)"
    << R"( "vehicles": [{"name": "leader"}, {"name": "wing"}]})";
  return s.str();
}

// trajectory.csv of two vehicles over [0, 4] s every 0.025 s, the run folder's columns
std::string trajectory_csv(double until_s = 4.0) {
  std::string s =
      "step,time_s,vehicle,name,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,qw,qx,qy,qz,wx_B_radps,"
      "wy_B_radps,wz_B_radps\n";
  char b[512];
  for (int step = 0; step * 0.025 <= until_s + 1e-12; ++step)
    for (int v = 0; v < 2; ++v) {
      const double t = step * 0.025;
      const Eigen::Vector3d p = path_of(v, t), vel = velocity_of(t);
      std::snprintf(b, sizeof b,
                    "%d,%.17g,%d,%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,1,0,0,0,0,0,0\n", step * 10,
                    t, v, v == 0 ? "leader" : "wing", p.x(), p.y(), p.z(), vel.x(), vel.y(),
                    vel.z());
      s += b;
    }
  return s;
}

fs::path make_run(const std::string& tag, double v_max = 5.0, double a_max = 6.0) {
  fs::path d = test::scratch_dir("export_" + tag);
  write(d / "summary.json", summary_json(v_max, a_max));
  write(d / "trajectory.csv", trajectory_csv());
  return d;
}

// Crazyswarm2's layout read back the test's own way: skip the header, 33 numbers per row.
struct Row {
  double duration;
  double c[4][8];
};
std::vector<Row> read_crazyswarm2(const fs::path& f) {
  std::istringstream in(slurp(f));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("duration,x^0,x^1,", 0), 0u) << line;
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(ls, cell, ',')) v.push_back(std::stod(cell));
    EXPECT_EQ(v.size(), 33u);
    Row r{};
    r.duration = v[0];
    for (int a = 0; a < 4; ++a)
      for (int k = 0; k < 8; ++k) r.c[a][k] = v[1 + 8 * a + k];
    rows.push_back(r);
  }
  return rows;
}

// as uav_trajectory.py's Trajectory.eval: the first piece whose end is at or after t
Eigen::Vector3d eval_rows(const std::vector<Row>& rows, double t) {
  double start = 0.0;
  for (const auto& r : rows) {
    if (t <= start + r.duration || &r == &rows.back()) {
      const double s = t - start;
      Eigen::Vector3d p;
      for (int a = 0; a < 3; ++a) {
        double v = 0.0;
        for (int k = 7; k >= 0; --k) v = v * s + r.c[a][k];
        p(a) = v;
      }
      return p;
    }
    start += r.duration;
  }
  return {};
}

TEST(Export, Crazyswarm2FilesReproduceTheFlownPathWithinTheTolerance) {
  const fs::path run = make_run("roundtrip");
  ExportOptions o;
  o.fit.tolerance_m = 0.005;
  const ExportReport r = export_run(run, o);
  ASSERT_TRUE(r.written) << report_text(r);
  EXPECT_EQ(r.out_dir, run / "export" / "crazyswarm2-flown");
  ASSERT_EQ(r.vehicles.size(), 2u);
  for (int v = 0; v < 2; ++v) {
    const auto rows = read_crazyswarm2(r.out_dir / (v == 0 ? "leader.csv" : "wing.csv"));
    ASSERT_EQ(rows.size(), r.vehicles[static_cast<std::size_t>(v)].pieces);
    double total = 0.0, worst = 0.0;
    for (const auto& row : rows) total += row.duration;
    EXPECT_NEAR(total, 4.0, 1e-9);
    for (int i = 0; i <= 160; ++i) {
      const double t = i * 0.025;
      worst = std::max(worst, (eval_rows(rows, t) - path_of(v, t)).norm());
    }
    EXPECT_LE(worst, 0.005);
    EXPECT_NEAR(worst, r.vehicles[static_cast<std::size_t>(v)].max_deviation_m, 1e-9);
    for (const auto& row : rows)
      for (int k = 0; k < 8; ++k) EXPECT_EQ(row.c[3][k], 0.0);  // yaw 0
  }
  // the report
  const std::string j = slurp(r.out_dir / "export.json");
  EXPECT_NE(j.find("\"trajectory_hash\": \"abc\""), std::string::npos);
  EXPECT_NE(j.find("\"max_deviation_m\""), std::string::npos);
  fs::remove_all(run);
}

TEST(Export, OverTheLimitIsRefusedNamingVehiclePieceValueAndLimitUnlessAllowed) {
  // the path's x speed reaches 0.8 + 0.6 = 1.4 m/s: a v_max of 1 m/s is exceeded
  const fs::path run = make_run("limits", 1.0, 6.0);
  ExportOptions o;
  const ExportReport r = export_run(run, o);
  EXPECT_FALSE(r.written);
  EXPECT_FALSE(fs::exists(r.out_dir));
  ASSERT_FALSE(r.limit_violations.empty());
  const std::string& msg = r.limit_violations[0];
  EXPECT_NE(msg.find("leader: piece "), std::string::npos) << msg;
  EXPECT_NE(msg.find("|v_x| = 1.4"), std::string::npos) << msg;
  EXPECT_NE(msg.find("> v_max 1 m/s"), std::string::npos) << msg;
  EXPECT_NEAR(r.vehicles[0].rates.axis_speed_mps.value, 1.4, 0.01);
  o.allow_over_limits = true;
  const ExportReport w = export_run(run, o);
  EXPECT_TRUE(w.written);
  EXPECT_TRUE(fs::exists(w.out_dir / "leader.csv"));
  fs::remove_all(run);
}

TEST(Export, CsvIsTheSamplesAsOneTable) {
  const fs::path run = make_run("csv");
  ExportOptions o;
  o.format = Format::csv;
  o.vehicles = {"wing"};
  const ExportReport r = export_run(run, o);
  ASSERT_TRUE(r.written);
  std::istringstream in(slurp(r.out_dir / "positions.csv"));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "time_s,vehicle,name,x_m,y_m,z_m");
  int n = 0;
  while (std::getline(in, line)) {
    double t = 0, x = 0, y = 0, z = 0;
    int v = -1;
    char name[16] = {};
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%d,%15[^,],%lf,%lf,%lf", &t, &v, name, &x, &y, &z), 6);
    EXPECT_EQ(v, 1);
    EXPECT_STREQ(name, "wing");
    EXPECT_EQ(Eigen::Vector3d(x, y, z), path_of(1, t));  // %.17g round-trips
    ++n;
  }
  EXPECT_EQ(n, 161);
  fs::remove_all(run);
}

// plans.csv of one vehicle: plans every 0.5 s, points every 0.2 s for k = 0..5, each plan's
// positions marked by its index in z so that the test knows which plan a point came from
TEST(Export, ThePlannedPathIsTheHeadOfEveryPlanUntilTheNext) {
  const fs::path run = make_run("planned");
  std::string s = "tick,time_s,vehicle,name,k,t_s,x_m,y_m,z_m,hover_box_m\n";
  char b[256];
  for (int j = 0; j < 8; ++j)
    for (int v = 0; v < 2; ++v)
      for (int k = 0; k <= 5; ++k) {
        const double t0 = 0.5 * j, ts = t0 + 0.2 * k;
        std::snprintf(b, sizeof b, "%d,%.17g,%d,%s,%d,%.17g,%.17g,%d,%.17g,0.1\n", 5 * j, t0, v,
                      v == 0 ? "leader" : "wing", k, ts, ts, v, 1.0 + 0.01 * j);
        s += b;
      }
  write(run / "plans.csv", s);
  const RunInfo info = read_run_info(run);
  const auto paths = read_planned_paths(info);
  ASSERT_EQ(paths.size(), 2u);
  // plans 0..6: k = 0, 1, 2 (t0, t0 + 0.2, t0 + 0.4 < t0 + 0.5); plan 7 at 3.5 s: points up to
  // the run's end, 4 s: k = 0, 1, 2 (3.5, 3.7, 3.9)
  ASSERT_EQ(paths[0].t_s.size(), 8u * 3u);
  for (std::size_t q = 0; q < paths[0].t_s.size(); ++q) {
    const int j = static_cast<int>(q / 3), k = static_cast<int>(q % 3);
    EXPECT_NEAR(paths[0].t_s[q], 0.5 * j + 0.2 * k, 1e-12);
    EXPECT_NEAR(paths[0].p_W_m[q].z(), 1.0 + 0.01 * j, 1e-12) << "point " << q;
  }
  ExportOptions o;
  o.path = PathKind::planned;
  const ExportReport r = export_run(run, o);
  ASSERT_TRUE(r.written) << report_text(r);
  EXPECT_EQ(r.out_dir, run / "export" / "crazyswarm2-planned");
  EXPECT_EQ(r.vehicles[1].samples, 24u);
  fs::remove_all(run);
}

#ifdef SKEIN_EXECUTABLE
// The round trip on a real run: 8 s of case 2 flown by `skein run`, exported, the files read back
// and evaluated by the test, against trajectory.csv as the test reads it.
TEST(Export, RoundTripOfARealCase2Run) {
  const fs::path d = test::scratch_dir("export_case2");
  const auto run = test::run_skein(
      "run scenarios/case2.yaml --set duration_s=8 --set "
      "'success.targets=[]' --no-render --quiet --out '" +
      (d / "run").string() + "'");
  ASSERT_EQ(run.status, 0) << run.out;
  ExportOptions o;
  o.allow_over_limits = true;  // the flown path overshoots a_max a little (reported, below)
  const ExportReport r = export_run(d / "run", o);
  ASSERT_TRUE(r.written) << report_text(r);
  // trajectory.csv: name (column 3) and x, y, z (columns 4-6) by the test's own split
  std::map<std::string, std::vector<std::array<double, 4>>> flown;
  std::istringstream in(slurp(d / "run" / "trajectory.csv"));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::istringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) f.push_back(cell);
    flown[f[3]].push_back({std::stod(f[1]), std::stod(f[4]), std::stod(f[5]), std::stod(f[6])});
  }
  ASSERT_EQ(flown.size(), 5u);
  for (const auto& v : r.vehicles) {
    const auto rows = read_crazyswarm2(r.out_dir / v.file);
    ASSERT_EQ(rows.size(), v.pieces);
    double worst = 0.0;
    for (const auto& s : flown[v.name])
      worst = std::max(worst, (eval_rows(rows, s[0]) - Eigen::Vector3d(s[1], s[2], s[3])).norm());
    EXPECT_LE(worst, o.fit.tolerance_m) << v.name;
    // continuity at the joints, by the test's own derivatives of the file's coefficients
    for (std::size_t i = 0; i + 1 < rows.size(); ++i)
      for (int a = 0; a < 3; ++a)
        for (int order = 0; order <= 3; ++order) {
          auto deriv = [&](const Row& row, double t) {
            double val = 0.0;
            for (int k = 7; k >= order; --k) {
              double f = 1.0;
              for (int m = 0; m < order; ++m) f *= k - m;
              val = val * t + f * row.c[a][k];
            }
            return val;
          };
          const double left = deriv(rows[i], rows[i].duration), right = deriv(rows[i + 1], 0.0);
          EXPECT_NEAR(left, right, 1e-7 * (1.0 + std::abs(left)))
              << v.name << " joint " << i << " axis " << a << " derivative " << order;
        }
  }
  fs::remove_all(d);
}
#endif

// --- bad input: an InputError naming the file (and line), nothing written

std::string refusal(const fs::path& run, const ExportOptions& o) {
  try {
    export_run(run, o);
  } catch (const skein::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

void expect_nothing_written(const fs::path& run) {
  EXPECT_FALSE(fs::exists(run / "export")) << "something was written under " << run;
}

TEST(ExportRefuses, AFolderThatIsNotARun) {
  const fs::path d = test::scratch_dir("export_bad");
  EXPECT_NE(refusal(d / "nope", {}).find("nope: no such folder"), std::string::npos);
  EXPECT_NE(refusal(d, {}).find("summary.json: missing"), std::string::npos);
  write(d / "summary.json", summary_json(5, 6));
  EXPECT_NE(refusal(d, {}).find("trajectory.csv: missing"), std::string::npos);
  write(d / "summary.json", "{\"dims\": 2, \"sim_time_s\": ");
  EXPECT_NE(refusal(d, {}).find("summary.json: not valid JSON"), std::string::npos);
  expect_nothing_written(d);
  fs::remove_all(d);
}

TEST(ExportRefuses, ATruncatedOrGarbledTrajectoryNamingTheLine) {
  const fs::path run = make_run("truncated");
  const std::string full = trajectory_csv();
  // cut mid-line: the last line has no newline
  write(run / "trajectory.csv", full.substr(0, full.size() - 20));
  std::string e = refusal(run, {});
  EXPECT_NE(e.find("trajectory.csv line 323: the line is cut short (no newline at the end of the "
                   "file: the file is truncated)"),
            std::string::npos)
      << e;
  // cut at a line break: the vehicles end before the run did
  write(run / "trajectory.csv", trajectory_csv(3.0));
  e = refusal(run, {});
  EXPECT_NE(e.find("ends at t = 3.0"), std::string::npos) << e;
  EXPECT_NE(e.find("the file is truncated"), std::string::npos) << e;
  // a garbled number and a NaN, each named by line and column
  write(run / "trajectory.csv", edit(full, ",0,leader,", 10, 1, "x"));
  e = refusal(run, {});
  EXPECT_NE(e.find("line 2: field 'x_m': 'x' is not a number"), std::string::npos) << e;
  const std::size_t line3 = full.find('\n', full.find('\n') + 1) + 1;  // the third line
  write(run / "trajectory.csv", edit(full, ",1,wing,", 8, 1, "nan", line3));
  e = refusal(run, {});
  EXPECT_NE(e.find("line 3: field 'x_m': nan is not a finite number"), std::string::npos) << e;
  // a header without a position column
  write(run / "trajectory.csv", "step,time_s,vehicle,name,x_m,y_m\n0,0,0,leader,0,0\n");
  e = refusal(run, {});
  EXPECT_NE(e.find("line 1: no column 'z_m'"), std::string::npos) << e;
  // a name that is not summary.json's
  write(run / "trajectory.csv", edit(full, ",leader,", 0, 8, ",leadr,"));
  e = refusal(run, {});
  EXPECT_NE(e.find("is 'leader' in summary.json, got 'leadr'"), std::string::npos) << e;
  // rows of a vehicle out of time order (line 4 is leader at 0.025 s: made 0 s, a different row)
  write(run / "trajectory.csv", edit(full, "10,0.025000000000000001,0,leader,", 3, 20, "0"));
  e = refusal(run, {});
  EXPECT_NE(e.find("line 4: field 'time_s': time 0 s of vehicle 'leader' does not come after its "
                   "previous row's (line 2)"),
            std::string::npos)
      << e;
  // a vehicle name that cannot be a file name
  write(run / "summary.json", edit(summary_json(5, 6), "\"wing\"", 1, 4, "../wing"));
  std::string renamed = full;
  for (std::size_t p = renamed.find(",wing,"); p != std::string::npos;
       p = renamed.find(",wing,", p + 1))
    renamed = renamed.substr(0, p) + ",../wing," + renamed.substr(p + 6);
  write(run / "trajectory.csv", renamed);
  e = refusal(run, {});
  EXPECT_NE(e.find("vehicle name '../wing' cannot be a file name"), std::string::npos) << e;
  expect_nothing_written(run);
  fs::remove_all(run);
}

// A CSV whose last line has no newline was cut short, perhaps inside its last field: refused,
// naming the file and the line. (The exporter used to read such a line as a row, so a kick cut
// from 0.25 m to "0.2" in disturbances.csv was taken as whole; and to skip one blank line at the
// end, which no run writes.)
TEST(ExportRefuses, ACsvCutInsideItsLastFieldNamingTheFileAndLine) {
  const fs::path run = make_run("cut_field");
  const std::string kicks = "tick,time_s,vehicle,name,wx_m,wy_m,wz_m\n3,0.075,0,leader,0,0,0.25\n";
  write(run / "disturbances.csv", kicks);
  // whole: read, its kick quoted in full
  ExportOptions o;
  o.format = Format::csv;
  o.out = run / "out";
  const ExportReport r = export_run(run, o);
  ASSERT_FALSE(r.notes.empty());
  EXPECT_NE(r.notes[0].find("leader was kicked 1 times (disturbances.csv, up to 0.25 m)"),
            std::string::npos)
      << r.notes[0];
  fs::remove_all(o.out);
  // cut inside wz_m: "0.2" is not read as the kick
  write(run / "disturbances.csv", kicks.substr(0, kicks.size() - 2));
  std::string e = refusal(run, {});
  EXPECT_EQ(e, (run / "disturbances.csv").string() +
                   " line 2: the line is cut short (no newline at the end of the file: the file "
                   "is truncated)");
  // trajectory.csv without only its last newline: its last field may have been cut too
  const std::string full = trajectory_csv();
  write(run / "disturbances.csv", kicks);
  write(run / "trajectory.csv", full.substr(0, full.size() - 1));
  e = refusal(run, {});
  EXPECT_EQ(e, (run / "trajectory.csv").string() +
                   " line 323: the line is cut short (no newline at the end of the file: the file "
                   "is truncated)");
  // a blank line at the end: no run writes one
  write(run / "trajectory.csv", full + "\n");
  e = refusal(run, {});
  EXPECT_EQ(e, (run / "trajectory.csv").string() + " line 324: empty line");
  expect_nothing_written(run);
  fs::remove_all(run);
}

TEST(ExportRefuses, AnUnknownVehicleAMissingPlansFileAndAnOccupiedOutput) {
  const fs::path run = make_run("names");
  ExportOptions o;
  o.vehicles = {"leader", "ghost"};
  std::string e = refusal(run, o);
  EXPECT_NE(e.find("--vehicles ghost: no such vehicle"), std::string::npos) << e;
  EXPECT_NE(e.find("(vehicles: leader, wing)"), std::string::npos) << e;
  o.vehicles = {};
  o.path = PathKind::planned;
  e = refusal(run, o);
  EXPECT_NE(e.find("plans.csv: missing"), std::string::npos) << e;
  expect_nothing_written(run);
  // an output folder with something in it, without --overwrite
  o.path = PathKind::flown;
  o.out = run / "mine";
  fs::create_directories(o.out);
  write(o.out / "keep.txt", "x");
  e = refusal(run, o);
  EXPECT_NE(e.find("--out is not empty"), std::string::npos) << e;
  EXPECT_TRUE(fs::exists(o.out / "keep.txt"));
  o.overwrite = true;
  EXPECT_TRUE(export_run(run, o).written);
  EXPECT_FALSE(fs::exists(o.out / "keep.txt"));
  EXPECT_TRUE(fs::exists(o.out / "leader.csv"));
  // --out naming the run folder itself (or its parent) is refused even with --overwrite: it
  // would replace the run
  ExportOptions into_run = o;
  into_run.out = run;
  e = refusal(run, into_run);
  EXPECT_NE(e.find("--out is the run folder or holds it"), std::string::npos) << e;
  into_run.out = run.parent_path();
  e = refusal(run, into_run);
  EXPECT_NE(e.find("--out is the run folder or holds it"), std::string::npos) << e;
  EXPECT_TRUE(fs::exists(run / "summary.json"));
  // no temporary folder left beside it
  for (const auto& entry : fs::directory_iterator(run))
    EXPECT_EQ(entry.path().filename().string().find(".mine.tmp"), std::string::npos);
  fs::remove_all(run);
}

TEST(ExportRefuses, AFitThatCannotMeetTheToleranceWritesNothing) {
  const fs::path run = make_run("tolerance");
  ExportOptions o;
  // one septic over the whole 4 s (no split allowed) misses 0.4 sin(1.5 t) by far more
  o.fit.tolerance_m = 1e-5;
  o.fit.max_piece_s = 4.0;
  o.fit.min_piece_s = 3.9;
  const ExportReport r = export_run(run, o);
  EXPECT_FALSE(r.written);
  ASSERT_FALSE(r.tolerance_failures.empty());
  EXPECT_NE(r.tolerance_failures[0].find("not within --tolerance-m 1e-05 m"), std::string::npos)
      << r.tolerance_failures[0];
  expect_nothing_written(run);
  fs::remove_all(run);
}

}  // namespace
}  // namespace skein::exporter
