#include "exporter/run_folder.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/input_error.h"

namespace skein::exporter {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const fs::path& file, const std::string& what) {
  throw skein::InputError(file.string() + ": " + what);
}

std::string read_file(const fs::path& file, const std::string& what_for) {
  std::error_code ec;
  if (!fs::exists(file, ec)) fail(file, "no such file (" + what_for + ")");
  if (!fs::is_regular_file(file, ec)) fail(file, "not a regular file");
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(file, "cannot be read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A CSV table with a header row: the columns a reader asks for by name, each data line split
// into as many fields as the header has, numbers parsed strictly (the whole field, finite).
class Table {
 public:
  Table(fs::path file, const std::string& text) : file_(std::move(file)) {
    std::size_t pos = 0;
    int line_no = 0;
    while (pos < text.size()) {
      std::size_t end = text.find('\n', pos);
      const bool last_without_newline = end == std::string::npos;
      if (last_without_newline) end = text.size();
      std::string line = text.substr(pos, end - pos);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      ++line_no;
      pos = end + 1;
      if (line_no == 1) {
        header_ = split(line);
        if (header_.empty() || header_[0].empty()) fail(file_, "line 1: no header row");
        continue;
      }
      if (line.empty()) {
        if (pos >= text.size()) break;  // the newline that ends the file
        fail(file_, "line " + std::to_string(line_no) + ": empty line");
      }
      std::vector<std::string> f = split(line);
      if (f.size() != header_.size())
        fail(file_, "line " + std::to_string(line_no) + ": " + std::to_string(f.size()) +
                        " fields, the header has " + std::to_string(header_.size()) +
                        (last_without_newline ? " (the file ends mid-line: truncated?)" : ""));
      rows_.push_back(std::move(f));
      lines_.push_back(line_no);
    }
    if (header_.empty()) fail(file_, "empty file (expected a header row and data)");
  }

  std::size_t column(const std::string& name) const {
    const auto it = std::find(header_.begin(), header_.end(), name);
    if (it == header_.end()) {
      std::string h;
      for (const auto& c : header_) h += (h.empty() ? "" : ",") + c;
      if (h.size() > 160) h = h.substr(0, 157) + "...";
      fail(file_, "line 1: no column '" + name + "' (header: " + h + ")");
    }
    return static_cast<std::size_t>(it - header_.begin());
  }
  std::size_t rows() const { return rows_.size(); }
  int line(std::size_t r) const { return lines_[r]; }
  const std::string& text(std::size_t r, std::size_t c) const { return rows_[r][c]; }

  double number(std::size_t r, std::size_t c) const {
    const std::string& s = rows_[r][c];
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size())
      fail(file_, where(r, c) + ": not a number, got '" + s + "'");
    if (!std::isfinite(v)) fail(file_, where(r, c) + ": not finite, got '" + s + "'");
    return v;
  }
  long long integer(std::size_t r, std::size_t c) const {
    const std::string& s = rows_[r][c];
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
      fail(file_, where(r, c) + ": not a whole number, got '" + s + "'");
    return v;
  }
  std::string where(std::size_t r, std::size_t c) const {
    return "line " + std::to_string(lines_[r]) + ", column " + header_[c];
  }
  const fs::path& file() const { return file_; }

 private:
  static std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> out;
    std::size_t pos = 0;
    for (;;) {
      const std::size_t comma = line.find(',', pos);
      out.push_back(line.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos));
      if (comma == std::string::npos) break;
      pos = comma + 1;
    }
    return out;
  }

  fs::path file_;
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<int> lines_;
};

// The vehicle index of a row, checked against summary.json's list and the row's name.
std::size_t vehicle_of(const Table& t, std::size_t r, std::size_t c_vehicle, std::size_t c_name,
                       const RunInfo& run) {
  const long long v = t.integer(r, c_vehicle);
  if (v < 0 || v >= static_cast<long long>(run.vehicles.size()))
    fail(t.file(), t.where(r, c_vehicle) + ": vehicle " + std::to_string(v) +
                       " is not in summary.json's " + std::to_string(run.vehicles.size()) +
                       " vehicles");
  const auto i = static_cast<std::size_t>(v);
  if (t.text(r, c_name) != run.vehicles[i])
    fail(t.file(), t.where(r, c_name) + ": vehicle " + std::to_string(v) + " is '" +
                       run.vehicles[i] + "' in summary.json, got '" + t.text(r, c_name) + "'");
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
      read_file(file, "a run folder holds summary.json: skein run --out DIR writes one");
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
  const Table t(file, read_file(file, "the flown path; skein run writes it"));
  const std::size_t c_t = t.column("time_s"), c_v = t.column("vehicle"), c_n = t.column("name"),
                    c_x = t.column("x_m"), c_y = t.column("y_m"), c_z = t.column("z_m"),
                    c_vx = t.column("vx_mps"), c_vy = t.column("vy_mps"), c_vz = t.column("vz_mps");
  std::vector<SampledPath> paths(run.vehicles.size());
  std::vector<int> last_line(run.vehicles.size(), 0);
  for (std::size_t r = 0; r < t.rows(); ++r) {
    const std::size_t i = vehicle_of(t, r, c_v, c_n, run);
    const double time = t.number(r, c_t);
    const Eigen::Vector3d p(t.number(r, c_x), t.number(r, c_y), t.number(r, c_z));
    const Eigen::Vector3d v(t.number(r, c_vx), t.number(r, c_vy), t.number(r, c_vz));
    auto& path = paths[i];
    if (!path.t_s.empty() && !(time > path.t_s.back())) {
      // the last row is written at the run's end, which may be a regular sample too: the same
      // row twice is one sample, anything else out of order is a broken file
      if (time == path.t_s.back() && p == path.p_W_m.back()) continue;
      fail(file, t.where(r, c_t) + ": time " + t.text(r, c_t) + " s of vehicle '" +
                     run.vehicles[i] + "' does not come after its previous row's (line " +
                     std::to_string(last_line[i]) + ")");
    }
    path.t_s.push_back(time);
    path.p_W_m.push_back(p);
    path.v_W_mps.push_back(v);
    last_line[i] = t.line(r);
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
  const Table t(file, read_file(file,
                                "the MPC's plans, needed by --path planned; a run with plan "
                                "logging writes it"));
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
  for (std::size_t r = 0; r < t.rows(); ++r) {
    const std::size_t i = vehicle_of(t, r, c_v, c_n, run);
    const long long tick = t.integer(r, c_tick);
    const long long k = t.integer(r, c_k);
    const double time = t.number(r, c_time), ts = t.number(r, c_ts);
    const Eigen::Vector3d p(t.number(r, c_x), t.number(r, c_y), t.number(r, c_z));
    auto& vp = plans[i];
    if (tick != open_tick[i]) {
      if (k != 0)
        fail(file, t.where(r, c_k) + ": a plan of vehicle '" + run.vehicles[i] + "' (tick " +
                       std::to_string(tick) + ") starts at k = " + std::to_string(k) + ", not 0");
      if (!vp.empty() && !(time > vp.back().time_s))
        fail(file, t.where(r, c_time) + ": vehicle '" + run.vehicles[i] + "' plans at " +
                       t.text(r, c_time) + " s, not after its previous plan (line " +
                       std::to_string(vp.back().line) + ")");
      vp.push_back(Plan{time, t.line(r), {}, {}});
      open_tick[i] = tick;
    } else {
      if (k != last_k[i] + 1)
        fail(file, t.where(r, c_k) + ": k = " + std::to_string(k) +
                       " follows k = " + std::to_string(last_k[i]) + " in the plan of vehicle '" +
                       run.vehicles[i] + "' at tick " + std::to_string(tick));
      if (time != vp.back().time_s)
        fail(file, t.where(r, c_time) + ": the plan of tick " + std::to_string(tick) +
                       " has time_s " + t.text(r, c_time) + " here, another on its first row");
      if (!(ts > vp.back().t_s.back()))
        fail(file, t.where(r, c_ts) + ": t_s " + t.text(r, c_ts) +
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
  const Table t(file, read_file(file, "the run's position kicks"));
  const std::size_t c_v = t.column("vehicle"), c_n = t.column("name"), c_x = t.column("wx_m"),
                    c_y = t.column("wy_m"), c_z = t.column("wz_m");
  for (std::size_t r = 0; r < t.rows(); ++r) {
    const std::size_t i = vehicle_of(t, r, c_v, c_n, run);
    const double w = Eigen::Vector3d(t.number(r, c_x), t.number(r, c_y), t.number(r, c_z)).norm();
    if (w == 0.0) continue;
    ++out[i].count;
    out[i].max_m = std::max(out[i].max_m, w);
  }
  return out;
}

}  // namespace skein::exporter
