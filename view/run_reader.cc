// A run folder read back for the viewer (run_data_internal.h): every file the page needs, every
// row checked, so that bad input is refused here with the file, line and field named (and never
// becomes a page that fails in the browser).
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/csv_reader.h"
#include "core/input_error.h"
#include "run_data_internal.h"

namespace skein::view {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

// A CSV file of the run, its header checked column by column (core/csv_reader.h words the
// refusals as "<file> line 3: field 'x_m': ...": docs/viewer.md quotes them).
skein::CsvReader run_csv(const RunData& r, const char* name,
                         const std::vector<std::string>& columns) {
  skein::CsvReader f(r.dir / name, "every run writes it; re-run the scenario with this skein");
  f.expect_columns(columns);
  return f;
}

json read_json(const fs::path& file, const std::string& why_needed) {
  const std::string text = skein::read_text_file(file, why_needed);
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw skein::InputError(file.string() + ": not valid JSON at byte " + std::to_string(e.byte) +
                            " (truncated or not a skein file)");
  }
}

const json& field(const json& j, const char* name, const fs::path& file, const char* type) {
  if (!j.is_object() || !j.contains(name))
    throw skein::InputError(file.string() + ": field '" + name + "' is missing");
  const json& v = j[name];
  const std::string t = type;
  const bool ok = (t == "number" && v.is_number()) || (t == "string" && v.is_string()) ||
                  (t == "array" && v.is_array()) || (t == "bool" && v.is_boolean()) ||
                  (t == "object" && v.is_object());
  if (!ok)
    throw skein::InputError(file.string() + ": field '" + name + "' is " + v.dump().substr(0, 60) +
                            ", expected a " + t);
  return v;
}

void read_scene(RunData& r) {
  const fs::path file = r.dir / "scene.json";
  const json j = read_json(file,
                           "written by skein run since the viewer exists; re-run the scenario "
                           "with this skein");
  if (!j.contains("format") || j["format"] != "skein-scene")
    throw skein::InputError(file.string() + ": field 'format' is not \"skein-scene\"");
  r.scenario = field(j, "scenario", file, "string").get<std::string>();
  r.variant = field(j, "variant", file, "string").get<std::string>();
  r.scheme = field(j, "scheme", file, "string").get<std::string>();
  r.robust = field(j, "robust", file, "bool").get<bool>();
  r.dims = field(j, "dims", file, "number").get<int>();
  if (r.dims != 2 && r.dims != 3)
    throw skein::InputError(file.string() + ": field 'dims': " + std::to_string(r.dims) +
                            " (2 or 3)");
  r.altitude_m = field(j, "altitude_m", file, "number").get<double>();
  r.tick_s = field(j, "tick_s", file, "number").get<double>();
  r.duration_s = field(j, "duration_s", file, "number").get<double>();
  const json& ws = field(j, "workspace", file, "object");
  for (int a = 0; a < 3; ++a) {
    r.workspace_min_m[static_cast<std::size_t>(a)] =
        field(ws, "min_m", file, "array").at(static_cast<std::size_t>(a)).get<double>();
    r.workspace_max_m[static_cast<std::size_t>(a)] =
        field(ws, "max_m", file, "array").at(static_cast<std::size_t>(a)).get<double>();
  }
  for (const auto& v : field(j, "vehicles", file, "array")) {
    r.vehicle_names.push_back(field(v, "name", file, "string").get<std::string>());
    r.vehicle_radius_m.push_back(field(v, "radius_m", file, "number").get<double>());
  }
  if (r.vehicle_names.empty())
    throw skein::InputError(file.string() + ": field 'vehicles' is empty");
  std::size_t index = 0;
  for (const auto& o : field(j, "obstacles", file, "array")) {
    SceneObstacle so;
    so.name = field(o, "name", file, "string").get<std::string>();
    so.known_in_advance = field(o, "known_in_advance", file, "bool").get<bool>();
    if (o.contains("detected_s") && o["detected_s"].is_number())
      so.detected_s = o["detected_s"].get<double>();
    so.drawn_as = field(o, "drawn_as", file, "string").get<std::string>();
    const std::string at = "obstacles[" + std::to_string(index) + "]";
    for (const auto& v : field(o, "vertices_m", file, "array")) {
      if (!v.is_number() || !std::isfinite(v.get<double>()))
        throw skein::InputError(file.string() + ": " + at + ".vertices_m: " + v.dump() +
                                " is not a finite number");
      so.vertices_m.push_back(v.get<float>());
    }
    if (so.vertices_m.size() % 3 != 0)
      throw skein::InputError(file.string() + ": " + at +
                              ".vertices_m: " + std::to_string(so.vertices_m.size()) +
                              " numbers, not x, y, z triples");
    const std::size_t nv = so.vertices_m.size() / 3;
    for (const auto& t : field(o, "triangles", file, "array")) {
      if (!t.is_number_integer() || t.get<long>() < 0 ||
          static_cast<std::size_t>(t.get<long>()) >= nv)
        throw skein::InputError(file.string() + ": " + at + ".triangles: " + t.dump() +
                                " is not a vertex index below " + std::to_string(nv));
      so.triangles.push_back(t.get<std::uint32_t>());
    }
    if (so.triangles.size() % 3 != 0)
      throw skein::InputError(file.string() + ": " + at + ".triangles: " +
                              std::to_string(so.triangles.size()) + " indices, not triples");
    r.obstacles.push_back(std::move(so));
    ++index;
  }
  for (const auto& t : field(j, "targets_m", file, "array")) {
    if (!t.is_array() || t.size() != 3)
      throw skein::InputError(file.string() + ": targets_m: " + t.dump() + " is not [x, y, z]");
    r.targets_m.push_back({t[0].get<double>(), t[1].get<double>(), t[2].get<double>()});
  }
}

void read_summary(RunData& r) {
  const fs::path file = r.dir / "summary.json";
  const json j = read_json(file, "every run writes it");
  const std::string sc = field(j, "scenario", file, "string").get<std::string>();
  if (sc != r.scenario)
    throw skein::InputError(file.string() + ": field 'scenario' is '" + sc +
                            "' but scene.json's is '" + r.scenario +
                            "': the files are of different runs");
  r.trajectory_hash = j.value("trajectory_hash", std::string());
  std::ostringstream s;
  s << "seed " << (j.contains("seed") ? j["seed"].dump() : std::string("?")) << ", "
    << (j.value("success", false) ? "criteria met" : "criteria NOT met");
  if (j.contains("crashes") && j["crashes"].is_object())
    s << ", " << j["crashes"].value("count", 0) << " crash(es)";
  if (j.contains("collisions") && j["collisions"].is_object())
    s << ", " << j["collisions"].value("total", 0) << " collision(s)";
  if (j.value("interrupted", false)) s << ", interrupted";
  s << ", hash " << r.trajectory_hash;
  r.summary_line = s.str();
}

void read_trajectory(RunData& r) {
  skein::CsvReader f =
      run_csv(r, "trajectory.csv",
              {"step", "time_s", "vehicle", "name", "x_m", "y_m", "z_m", "vx_mps", "vy_mps",
               "vz_mps", "qw", "qx", "qy", "qz", "wx_B_radps", "wy_B_radps", "wz_B_radps"});
  const long nv = static_cast<long>(r.vehicle_names.size());
  long expect = 0, step = -1;
  double t = 0.0;
  while (f.next_row()) {
    const long v = f.integer(2);
    if (v != expect)
      throw skein::InputError(f.where(2) + ": " + std::to_string(v) + ", expected " +
                              std::to_string(expect) + " (every sample lists vehicles 0.." +
                              std::to_string(nv - 1) + " of scene.json in order)");
    if (v == 0) {
      step = f.integer(0);
      t = f.number(1);
      if (!r.times_s.empty() && t <= r.times_s.back())
        throw skein::InputError(f.where(1) + ": " + f.text(1) +
                                " does not follow the previous sample's time");
      r.times_s.push_back(t);
    } else if (f.integer(0) != step) {
      throw skein::InputError(f.where(0) + ": " + f.text(0) + ", expected " + std::to_string(step) +
                              " (the sample's other vehicles')");
    }
    for (std::size_t c = 4; c < 7; ++c) r.positions_m.push_back(static_cast<float>(f.number(c)));
    expect = (v + 1) % nv;
  }
  if (expect != 0)
    throw skein::InputError(f.where() + ": the last sample (step " + std::to_string(step) +
                            ") lists " + std::to_string(expect) + " of the " + std::to_string(nv) +
                            " vehicles (the file is truncated)");
  if (r.times_s.empty()) throw skein::InputError(f.where() + ": no samples (header only)");
}

void read_clearances(RunData& r) {
  std::vector<std::string> cols = {"step",
                                   "time_s",
                                   "vehicle",
                                   "name",
                                   "formation_error_m",
                                   "nearest_vehicle",
                                   "nearest_vehicle_clearance_m"};
  for (std::size_t o = 0; o < r.obstacles.size(); ++o)
    cols.push_back("obstacle" + std::to_string(o) + "_clearance_m");
  skein::CsvReader f = run_csv(r, "clearances.csv", cols);
  const std::size_t nv = r.vehicle_names.size();
  std::size_t row = 0;
  while (f.next_row()) {
    const std::size_t sample = row / nv;
    if (sample >= r.times_s.size())
      throw skein::InputError(f.where() + ": more rows than trajectory.csv's " +
                              std::to_string(r.times_s.size()) + " samples × " +
                              std::to_string(nv) + " vehicles");
    if (f.integer(2) != static_cast<long>(row % nv) ||
        std::fabs(f.number(1) - r.times_s[sample]) > 1e-9)
      throw skein::InputError(f.where() + ": vehicle " + f.text(2) + " at " + f.text(1) +
                              " s is not trajectory.csv's row (vehicle " +
                              std::to_string(row % nv) + " at " +
                              std::to_string(r.times_s[sample]) + " s)");
    double c = f.number(6, false);
    for (std::size_t k = 7; k < f.header().size(); ++k) c = std::min(c, f.number(k, false));
    if (std::isnan(c)) c = std::numeric_limits<double>::infinity();
    r.clearance_m.push_back(static_cast<float>(c));
    r.formation_error_m.push_back(static_cast<float>(f.number(4, false)));
    ++row;
  }
  if (row != r.times_s.size() * nv)
    throw skein::InputError((r.dir / "clearances.csv").string() + ": " + std::to_string(row) +
                            " rows, expected " + std::to_string(r.times_s.size() * nv) +
                            " (trajectory.csv's samples × vehicles: one of the two is truncated)");
}

long vehicle_index(const skein::CsvReader& f, std::size_t c, long nv, bool fleet_allowed) {
  const long v = f.integer(c);
  if (v >= nv || v < (fleet_allowed ? -1 : 0))
    throw skein::InputError(f.where(c) + ": " + f.text(c) + " is not a vehicle of scene.json (0.." +
                            std::to_string(nv - 1) + ")");
  return v;
}

void read_solves(RunData& r) {
  skein::CsvReader f = run_csv(r, "solves.csv",
                               {"vehicle", "name", "tick", "time_s", "status", "nodes",
                                "solve_time_s", "build_time_s", "cost", "disjunctions"});
  const long nv = static_cast<long>(r.vehicle_names.size());
  while (f.next_row()) {
    r.solve_vehicle.push_back(static_cast<float>(vehicle_index(f, 0, nv, true)));
    r.solve_at_s.push_back(static_cast<float>(f.number(3)));
    r.solve_time_s.push_back(static_cast<float>(f.number(6)));
    const std::string& st = f.text(4);
    r.solve_ok.push_back(st == "optimal" || st == "node_limit" ? 1.0f : 0.0f);
  }
}

void read_plans(RunData& r) {
  skein::CsvReader f = run_csv(
      r, "plans.csv",
      {"tick", "time_s", "vehicle", "name", "k", "t_s", "x_m", "y_m", "z_m", "hover_box_m"});
  const long nv = static_cast<long>(r.vehicle_names.size());
  long tick = -1, vehicle = -1, next_k = 0;
  while (f.next_row()) {
    const long t = f.integer(0), v = vehicle_index(f, 2, nv, false), k = f.integer(4);
    if (k == 0) {
      r.plan_at_s.push_back(static_cast<float>(f.number(1)));
      r.plan_vehicle.push_back(static_cast<float>(v));
      r.plan_first.push_back(static_cast<float>(r.plan_point_t_s.size()));
      r.plan_count.push_back(0.0f);
      r.plan_hover_box_m.push_back(static_cast<float>(f.number(9)));
      tick = t;
      vehicle = v;
    } else if (k != next_k || t != tick || v != vehicle) {
      throw skein::InputError(f.where(4) + ": " + f.text(4) + " of vehicle " + f.text(2) +
                              " at tick " + f.text(0) + ", expected " +
                              (tick < 0 ? std::string("0 (a plan starts at k = 0)")
                                        : std::to_string(next_k) + " of vehicle " +
                                              std::to_string(vehicle) + " at tick " +
                                              std::to_string(tick) + ", or 0"));
    }
    r.plan_point_t_s.push_back(static_cast<float>(f.number(5)));
    for (std::size_t c = 6; c < 9; ++c) r.plan_points_m.push_back(static_cast<float>(f.number(c)));
    r.plan_count.back() += 1.0f;
    next_k = k + 1;
  }
}

void read_kicks(RunData& r) {
  skein::CsvReader f =
      run_csv(r, "disturbances.csv", {"tick", "time_s", "vehicle", "name", "wx_m", "wy_m", "wz_m"});
  const long nv = static_cast<long>(r.vehicle_names.size());
  while (f.next_row()) {
    r.kick_vehicle.push_back(static_cast<float>(vehicle_index(f, 2, nv, false)));
    r.kick_at_s.push_back(static_cast<float>(f.number(1)));
    for (std::size_t c = 4; c < 7; ++c) r.kick_m.push_back(static_cast<float>(f.number(c)));
  }
}

void read_events(RunData& r) {
  const fs::path file = r.dir / "events.jsonl";
  const std::string text = skein::read_text_file(file, "every run writes it");
  if (!text.empty() && text.back() != '\n')
    throw skein::InputError(file.string() + " line " +
                            std::to_string(std::count(text.begin(), text.end(), '\n') + 1) +
                            ": the line is cut short (the file is truncated)");
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const std::string at = file.string() + " line " + std::to_string(n);
    json j;
    try {
      j = json::parse(line);
    } catch (const json::parse_error& e) {
      throw skein::InputError(at + ": not valid JSON at byte " + std::to_string(e.byte));
    }
    const fs::path where(at);
    const std::string kind = field(j, "kind", where, "string").get<std::string>();
    if (kind != "crash" && kind != "collision") continue;
    RunEventMark m;
    m.kind = kind;
    m.time_s = field(j, "time_s", where, "number").get<double>();
    const std::string name = field(j, "vehicle", where, "string").get<std::string>();
    const auto it = std::find(r.vehicle_names.begin(), r.vehicle_names.end(), name);
    if (it == r.vehicle_names.end())
      throw skein::InputError(at + ": field 'vehicle': '" + name +
                              "' is not a vehicle of scene.json");
    m.vehicle = static_cast<int>(it - r.vehicle_names.begin());
    m.with = j.value("with", std::string());
    r.marks.push_back(m);
  }
}

}  // namespace

RunData read_run(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw skein::InputError(dir.string() + ": no such folder");
  if (!fs::is_directory(dir, ec))
    throw skein::InputError(dir.string() +
                            ": not a folder (expected a run folder: skein run --out DIR)");
  RunData r;
  r.dir = dir;
  read_scene(r);
  read_summary(r);
  read_trajectory(r);
  read_clearances(r);
  read_solves(r);
  read_plans(r);
  read_kicks(r);
  read_events(r);
  return r;
}

}  // namespace skein::view
