#include "exporter/run_folder.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "core/csv_reader.h"
#include "core/input_error.h"

namespace skein::exporter {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const fs::path& file, const std::string& what) {
  throw skein::InputError(file.string() + ": " + what);
}

// The vehicle index of the current row, checked against summary.json's list and the row's name.
std::size_t vehicle_of(const CsvReader& t, std::size_t c_vehicle, std::size_t c_name,
                       const RunInfo& run) {
  const long long v = t.integer(c_vehicle);
  if (v < 0 || v >= static_cast<long long>(run.vehicles.size()))
    throw skein::InputError(t.where(c_vehicle) + ": vehicle " + std::to_string(v) +
                            " is not in summary.json's " + std::to_string(run.vehicles.size()) +
                            " vehicles");
  const auto i = static_cast<std::size_t>(v);
  if (t.text(c_name) != run.vehicles[i])
    throw skein::InputError(t.where(c_name) + ": vehicle " + std::to_string(v) + " is '" +
                            run.vehicles[i] + "' in summary.json, got '" + t.text(c_name) + "'");
  return i;
}

double json_number(const fs::path& file, const nlohmann::json& j, const std::string& key) {
  if (!j.contains(key) || !j[key].is_number())
    fail(file, "'" + key + "' is missing or not a number");
  const double v = j[key].get<double>();
  if (!std::isfinite(v)) fail(file, "'" + key + "' is not finite");
  return v;
}

}  // namespace

RunInfo read_run_info(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw skein::InputError(dir.string() + ": no such folder");
  if (!fs::is_directory(dir, ec))
    throw skein::InputError(
        dir.string() + ": not a folder (expected a run folder: skein run --out DIR writes one)");
  const fs::path file = dir / "summary.json";
  const std::string text =
      read_text_file(file, "a run folder holds summary.json: skein run --out DIR writes one");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    fail(file, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) fail(file, "not a JSON object");
  RunInfo run;
  run.dir = dir;
  auto str = [&](const char* key) {
    return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
  };
  run.scenario = str("scenario");
  run.variant = str("variant");
  run.trajectory_hash = str("trajectory_hash");
  run.dims = static_cast<int>(json_number(file, j, "dims"));
  if (run.dims != 2 && run.dims != 3) fail(file, "'dims' must be 2 or 3");
  run.interrupted =
      j.contains("interrupted") && j["interrupted"].is_boolean() && j["interrupted"].get<bool>();
  run.sim_time_s = json_number(file, j, "sim_time_s");
  if (!j.contains("limits") || !j["limits"].is_object()) fail(file, "'limits' is missing");
  const auto& lim = j["limits"];
  for (const char* key : {"v_max_mps", "a_max_mps2"}) {
    std::optional<double>& out = std::string(key) == "v_max_mps" ? run.v_max_mps : run.a_max_mps2;
    if (!lim.contains(key)) fail(file, std::string("limits.") + key + " is missing");
    if (lim[key].is_null()) continue;  // no bound
    if (!lim[key].is_number() || !(lim[key].get<double>() > 0) ||
        !std::isfinite(lim[key].get<double>()))
      fail(file, std::string("limits.") + key + " must be a number > 0 or null");
    out = lim[key].get<double>();
  }
  if (!j.contains("vehicles") || !j["vehicles"].is_array() || j["vehicles"].empty())
    fail(file, "'vehicles' is missing or empty");
  for (const auto& v : j["vehicles"]) {
    if (!v.is_object() || !v.contains("name") || !v["name"].is_string() ||
        v["name"].get<std::string>().empty())
      fail(file, "every entry of 'vehicles' needs a 'name'");
    run.vehicles.push_back(v["name"].get<std::string>());
  }
  return run;
}

std::vector<SampledPath> read_flown_paths(const RunInfo& run) {
  const fs::path file = run.dir / "trajectory.csv";
  CsvReader t(file, "the flown path; skein run writes it");
  const std::size_t c_t = t.column("time_s"), c_v = t.column("vehicle"), c_n = t.column("name"),
                    c_x = t.column("x_m"), c_y = t.column("y_m"), c_z = t.column("z_m"),
                    c_vx = t.column("vx_mps"), c_vy = t.column("vy_mps"), c_vz = t.column("vz_mps");
  std::vector<SampledPath> paths(run.vehicles.size());
  std::vector<int> last_line(run.vehicles.size(), 0);
  while (t.next_row()) {
    const std::size_t i = vehicle_of(t, c_v, c_n, run);
    const double time = t.number(c_t);
    const Eigen::Vector3d p(t.number(c_x), t.number(c_y), t.number(c_z));
    const Eigen::Vector3d v(t.number(c_vx), t.number(c_vy), t.number(c_vz));
    auto& path = paths[i];
    if (!path.t_s.empty() && !(time > path.t_s.back())) {
      // the last row is written at the run's end, which may be a regular sample too: the same
      // row twice is one sample, anything else out of order is a broken file
      if (time == path.t_s.back() && p == path.p_W_m.back()) continue;
      throw skein::InputError(t.where(c_t) + ": time " + t.text(c_t) + " s of vehicle '" +
                              run.vehicles[i] + "' does not come after its previous row's (line " +
                              std::to_string(last_line[i]) + ")");
    }
    path.t_s.push_back(time);
    path.p_W_m.push_back(p);
    path.v_W_mps.push_back(v);
    last_line[i] = t.line();
  }
  for (std::size_t i = 0; i < paths.size(); ++i) {
    if (paths[i].t_s.size() < 2)
      fail(file, "vehicle '" + run.vehicles[i] + "' has " + std::to_string(paths[i].t_s.size()) +
                     " rows (a path needs at least 2)");
    // a file cut at a line break: its last complete rows end before the run did
    if (paths[i].t_s.back() < run.sim_time_s - 1e-6)
      fail(file, "vehicle '" + run.vehicles[i] +
                     "' ends at t = " + std::to_string(paths[i].t_s.back()) + " s (line " +
                     std::to_string(last_line[i]) + "), the run at " +
                     std::to_string(run.sim_time_s) +
                     " s (summary.json sim_time_s): the file is truncated");
  }
  return paths;
}

std::vector<SampledPath> read_planned_paths(const RunInfo& run) {
  const fs::path file = run.dir / "plans.csv";
  CsvReader t(file, "the MPC's plans, needed by --path planned; a run with plan logging writes it");
  const std::size_t c_tick = t.column("tick"), c_time = t.column("time_s"),
                    c_v = t.column("vehicle"), c_n = t.column("name"), c_k = t.column("k"),
                    c_ts = t.column("t_s"), c_x = t.column("x_m"), c_y = t.column("y_m"),
                    c_z = t.column("z_m");
  // plans by vehicle, in file order; a plan is the run of rows of one (vehicle, tick)
  struct Plan {
    double time_s = 0.0;
    int line = 0;
    std::vector<double> t_s;
    std::vector<Eigen::Vector3d> p;
  };
  std::vector<std::vector<Plan>> plans(run.vehicles.size());
  std::vector<long long> open_tick(run.vehicles.size(), -1);
  std::vector<long long> last_k(run.vehicles.size(), -1);
  while (t.next_row()) {
    const std::size_t i = vehicle_of(t, c_v, c_n, run);
    const long long tick = t.integer(c_tick);
    const long long k = t.integer(c_k);
    const double time = t.number(c_time), ts = t.number(c_ts);
    const Eigen::Vector3d p(t.number(c_x), t.number(c_y), t.number(c_z));
    auto& vp = plans[i];
    if (tick != open_tick[i]) {
      if (k != 0)
        throw skein::InputError(t.where(c_k) + ": a plan of vehicle '" + run.vehicles[i] +
                                "' (tick " + std::to_string(tick) +
                                ") starts at k = " + std::to_string(k) + ", not 0");
      if (!vp.empty() && !(time > vp.back().time_s))
        throw skein::InputError(t.where(c_time) + ": vehicle '" + run.vehicles[i] + "' plans at " +
                                t.text(c_time) + " s, not after its previous plan (line " +
                                std::to_string(vp.back().line) + ")");
      vp.push_back(Plan{time, t.line(), {}, {}});
      open_tick[i] = tick;
    } else {
      if (k != last_k[i] + 1)
        throw skein::InputError(t.where(c_k) + ": k = " + std::to_string(k) + " follows k = " +
                                std::to_string(last_k[i]) + " in the plan of vehicle '" +
                                run.vehicles[i] + "' at tick " + std::to_string(tick));
      if (time != vp.back().time_s)
        throw skein::InputError(t.where(c_time) + ": the plan of tick " + std::to_string(tick) +
                                " has time_s " + t.text(c_time) +
                                " here, another on its first row");
      if (!(ts > vp.back().t_s.back()))
        throw skein::InputError(t.where(c_ts) + ": t_s " + t.text(c_ts) +
                                " does not come after the plan's previous point");
    }
    last_k[i] = k;
    vp.back().t_s.push_back(ts);
    vp.back().p.push_back(p);
  }
  std::vector<SampledPath> paths(run.vehicles.size());
  for (std::size_t i = 0; i < plans.size(); ++i) {
    const auto& vp = plans[i];
    for (std::size_t j = 0; j < vp.size(); ++j) {
      const double until = j + 1 < vp.size() ? vp[j + 1].time_s : run.sim_time_s;
      const bool last = j + 1 == vp.size();
      for (std::size_t q = 0; q < vp[j].t_s.size(); ++q) {
        const double ts = vp[j].t_s[q];
        if (ts < vp[j].time_s || (last ? ts > until + 1e-9 : ts >= until)) continue;
        paths[i].t_s.push_back(ts);
        paths[i].p_W_m.push_back(vp[j].p[q]);
      }
    }
  }
  return paths;
}

std::vector<KickStats> read_kicks(const RunInfo& run) {
  std::vector<KickStats> out(run.vehicles.size());
  const fs::path file = run.dir / "disturbances.csv";
  std::error_code ec;
  if (!fs::exists(file, ec)) return out;
  CsvReader t(file, "the run's position kicks");
  const std::size_t c_v = t.column("vehicle"), c_n = t.column("name"), c_x = t.column("wx_m"),
                    c_y = t.column("wy_m"), c_z = t.column("wz_m");
  while (t.next_row()) {
    const std::size_t i = vehicle_of(t, c_v, c_n, run);
    const double w = Eigen::Vector3d(t.number(c_x), t.number(c_y), t.number(c_z)).norm();
    if (w == 0.0) continue;
    ++out[i].count;
    out[i].max_m = std::max(out[i].max_m, w);
  }
  return out;
}

}  // namespace skein::exporter
