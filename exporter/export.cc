#include "exporter/export.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "core/input_error.h"

namespace skein::exporter {

namespace fs = std::filesystem;

namespace {

const char* format_name(Format f) { return f == Format::crazyswarm2 ? "crazyswarm2" : "csv"; }
const char* path_name(PathKind p) { return p == PathKind::flown ? "flown" : "planned"; }

std::string num(double v, const char* f = "%.17g") {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// A vehicle's name becomes a file name: refused when it is not one safe path element.
void check_file_name(const std::string& name) {
  const bool bad = name.empty() || name.size() > 100 || name[0] == '.' ||
                   std::any_of(name.begin(), name.end(), [](char c) {
                     return c == '/' || c == '\\' || static_cast<unsigned char>(c) < 0x20;
                   });
  if (bad)
    throw skein::InputError("vehicle name '" + name +
                            "' cannot be a file name (a '/', a leading '.', a control character "
                            "or more than 100 characters)");
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw skein::InputError(file.string() + ": cannot be written");
}

// The output folder, checked before any work and without creating anything: not a file, empty
// unless `overwrite`, and its nearest existing ancestor a folder this process can write in.
void check_out_dir(const fs::path& out, bool overwrite) {
  std::error_code ec;
  if (fs::exists(out, ec)) {
    if (!fs::is_directory(out, ec))
      throw skein::InputError(out.string() + ": --out exists and is not a folder");
    if (!fs::is_empty(out, ec) && !overwrite)
      throw skein::InputError(out.string() +
                              ": --out is not empty (a previous export?); --overwrite replaces it");
  }
  fs::path up = fs::absolute(out, ec).parent_path();
  while (!up.empty() && !fs::exists(up, ec) && up != up.parent_path()) up = up.parent_path();
  if (!fs::is_directory(up, ec))
    throw skein::InputError(out.string() + ": cannot be created (" + up.string() +
                            " is not a folder)");
  if (::access(up.c_str(), W_OK) != 0)
    throw skein::InputError(out.string() + ": cannot be created (" + up.string() +
                            " is not writable)");
}

// Everything is written into `tmp` first; then the old folder (if any) is moved aside, `tmp`
// renamed to `out`, and the old one removed: a reader sees the old export or the new one.
void publish(const fs::path& tmp, const fs::path& out) {
  std::error_code ec;
  const fs::path old = out.string() + ".old-" + std::to_string(::getpid());
  const bool had = fs::exists(out, ec);
  if (had) {
    fs::rename(out, old, ec);
    if (ec) throw skein::InputError(out.string() + ": cannot be replaced: " + ec.message());
  }
  fs::rename(tmp, out, ec);
  if (ec) {
    if (had) fs::rename(old, out, ec);
    throw skein::InputError(out.string() + ": cannot be written: " + ec.message());
  }
  if (had) fs::remove_all(old, ec);
}

std::vector<std::size_t> select_vehicles(const RunInfo& run,
                                         const std::vector<std::string>& names) {
  std::vector<std::size_t> out;
  if (names.empty()) {
    for (std::size_t i = 0; i < run.vehicles.size(); ++i) out.push_back(i);
    return out;
  }
  std::set<std::string> seen;
  for (const auto& n : names) {
    const auto it = std::find(run.vehicles.begin(), run.vehicles.end(), n);
    if (it == run.vehicles.end()) {
      std::string list;
      for (const auto& v : run.vehicles) list += (list.empty() ? "" : ", ") + v;
      throw skein::InputError("--vehicles " + n + ": no such vehicle in " +
                              (run.dir / "summary.json").string() + " (vehicles: " + list + ")");
    }
    if (!seen.insert(n).second) throw skein::InputError("--vehicles " + n + ": given twice");
    out.push_back(static_cast<std::size_t>(it - run.vehicles.begin()));
  }
  return out;
}

nlohmann::json extreme_json(const Extreme& e) {
  nlohmann::json j = {{"value", e.value}, {"piece", e.piece}, {"at_s", e.at_s}};
  if (e.axis >= 0) j["axis"] = std::string(1, "xyz"[e.axis]);
  return j;
}

nlohmann::json report_json(const ExportReport& r) {
  nlohmann::json j;
  j["format"] = format_name(r.options.format);
  j["path"] = path_name(r.options.path);
  j["run"] = r.run.dir.string();
  j["scenario"] = r.run.scenario;
  j["variant"] = r.run.variant;
  j["trajectory_hash"] = r.run.trajectory_hash;  // which run the files belong to
  j["limits"] = {
      {"v_max_mps", r.run.v_max_mps ? nlohmann::json(*r.run.v_max_mps) : nlohmann::json()},
      {"a_max_mps2", r.run.a_max_mps2 ? nlohmann::json(*r.run.a_max_mps2) : nlohmann::json()}};
  if (r.options.format == Format::crazyswarm2) {
    j["tolerance_m"] = r.options.fit.tolerance_m;
    j["max_piece_s"] = r.options.fit.max_piece_s;
    j["allow_over_limits"] = r.options.allow_over_limits;
  }
  j["vehicles"] = nlohmann::json::array();
  for (const auto& v : r.vehicles) {
    nlohmann::json e = {
        {"name", v.name}, {"samples", v.samples}, {"start_s", v.start_s}, {"end_s", v.end_s}};
    if (r.options.format == Format::crazyswarm2) {
      e["file"] = v.file;
      e["pieces"] = v.pieces;
      e["max_deviation_m"] = v.max_deviation_m;
      e["max_deviation_at_s"] = v.max_deviation_at_s;
      if (r.options.path == PathKind::flown)
        e["max_accel_deviation_mps2"] = v.max_accel_deviation_mps2;
      e["max_axis_speed_mps"] = extreme_json(v.rates.axis_speed_mps);
      e["max_speed_mps"] = extreme_json(v.rates.speed_mps);
      e["max_axis_accel_mps2"] = extreme_json(v.rates.axis_accel_mps2);
      e["max_accel_mps2"] = extreme_json(v.rates.accel_mps2);
    }
    j["vehicles"].push_back(e);
  }
  j["tolerance_failures"] = r.tolerance_failures;
  j["limit_violations"] = r.limit_violations;
  j["notes"] = r.notes;
  return j;
}

}  // namespace

std::string crazyswarm2_csv(const PiecewisePolynomial& traj) {
  // the header of Crazyswarm2's own files (crazyflie_examples/data/figure8.csv), which
  // uav_trajectory.py's loadcsv skips (skiprows=1) and then reads 33 columns of
  std::string s = "duration";
  for (const char* axis : {"x", "y", "z", "yaw"})
    for (int k = 0; k < 8; ++k) s += std::string(",") + axis + "^" + std::to_string(k);
  s += "\n";
  for (const auto& p : traj.pieces) {
    s += num(p.duration_s);
    for (int a = 0; a < 4; ++a)
      for (int k = 0; k < 8; ++k) {
        // two appends, not s += "," + num(…): gcc 12 -O3 warns -Wrestrict (a false positive)
        // on the temporary of `"," + std::string`
        s += ',';
        s += num(p.coeffs(k, a));
      }
    s += "\n";
  }
  return s;
}

fs::path default_export_dir(const fs::path& run_dir, Format format, PathKind path) {
  return run_dir / "export" / (std::string(format_name(format)) + "-" + path_name(path));
}

// NOLINTNEXTLINE(readability-function-size): read, fit, check, write: one story, in order
ExportReport export_run(const fs::path& run_dir, const ExportOptions& options) {
  ExportReport rep;
  rep.options = options;
  rep.run = read_run_info(run_dir);
  rep.out_dir =
      options.out.empty() ? default_export_dir(run_dir, options.format, options.path) : options.out;
  const auto selected = select_vehicles(rep.run, options.vehicles);
  for (std::size_t i : selected) check_file_name(rep.run.vehicles[i]);
  {
    // --overwrite replaces the output folder whole: never the run folder or a folder holding it
    std::error_code ec;
    const fs::path out = fs::weakly_canonical(fs::absolute(rep.out_dir), ec);
    const fs::path run = fs::weakly_canonical(fs::absolute(run_dir), ec);
    const auto rel = run.lexically_relative(out);
    if (!rel.empty() && *rel.begin() != "..")
      throw skein::InputError(rep.out_dir.string() +
                              ": --out is the run folder or holds it; choose a folder of its own");
  }
  check_out_dir(rep.out_dir, options.overwrite);
  const std::vector<SampledPath> paths =
      options.path == PathKind::flown ? read_flown_paths(rep.run) : read_planned_paths(rep.run);
  for (std::size_t i : selected)
    if (paths[i].t_s.size() < 2)
      throw skein::InputError((run_dir / "plans.csv").string() + ": vehicle '" +
                              rep.run.vehicles[i] + "' has " + std::to_string(paths[i].t_s.size()) +
                              " planned points (a path needs at least 2; did it ever solve?)");
  if (options.path == PathKind::flown) {
    const std::vector<KickStats> kicks = read_kicks(rep.run);
    for (std::size_t i : selected)
      if (kicks[i].count > 0)
        rep.notes.push_back(
            rep.run.vehicles[i] + " was kicked " + std::to_string(kicks[i].count) +
            " times (disturbances.csv, up to " + num(kicks[i].max_m, "%.3g") +
            " m): a kick moves the simulated vehicle at once, so its flown path jumps there; the "
            "fit smooths across the jumps within the tolerance (or splits around them); for the "
            "path without the simulated disturbance export a run without kicks, or --path "
            "planned");
  }
  if (rep.run.interrupted)
    rep.notes.push_back("the run was interrupted at t = " + num(rep.run.sim_time_s, "%.3f") +
                        " s: the paths end there");

  std::vector<PiecewisePolynomial> fitted(paths.size());
  for (std::size_t i : selected) {
    VehicleExport v;
    v.name = rep.run.vehicles[i];
    v.samples = paths[i].t_s.size();
    v.start_s = paths[i].t_s.front();
    v.end_s = paths[i].t_s.back();
    if (options.format == Format::crazyswarm2) {
      v.file = v.name + ".csv";
      const FitResult fit = fit_path(paths[i], options.fit);
      fitted[i] = fit.trajectory;
      v.pieces = fit.trajectory.pieces.size();
      v.max_deviation_m = fit.max_deviation_m;
      v.max_deviation_at_s = fit.max_deviation_at_s;
      v.max_accel_deviation_mps2 = fit.max_accel_deviation_mps2;
      v.within_tolerance = fit.within_tolerance;
      v.fit_failure = fit.why;
      v.rates = rate_extremes(fit.trajectory);
      if (!fit.within_tolerance)
        rep.tolerance_failures.push_back(v.name + ": not within --tolerance-m " +
                                         num(options.fit.tolerance_m, "%g") + " m: " + fit.why);
      auto check = [&](const Extreme& e, const std::optional<double>& bound, const char* what,
                       const char* limit, const char* unit) {
        if (!bound || !(e.value > *bound)) return;
        char b[320];
        std::snprintf(b, sizeof b,
                      "%s: piece %d (t = %.3f s after the start): |%s_%c| = %.6g %s > %s %g %s",
                      v.name.c_str(), e.piece, e.at_s, what, "xyz"[e.axis], e.value, unit, limit,
                      *bound, unit);
        rep.limit_violations.emplace_back(b);
      };
      check(v.rates.axis_speed_mps, rep.run.v_max_mps, "v", "v_max", "m/s");
      check(v.rates.axis_accel_mps2, rep.run.a_max_mps2, "a", "a_max", "m/s^2");
      if (static_cast<int>(v.pieces) > kCrazyflieMaxPieces)
        rep.notes.push_back(v.name + ": " + std::to_string(v.pieces) + " pieces, more than the " +
                            std::to_string(kCrazyflieMaxPieces) +
                            " a Crazyflie's 4 KiB trajectory memory holds: raise --tolerance-m or "
                            "--accel-tolerance-mps2 (0: off), or split the flight");
    }
    rep.vehicles.push_back(v);
  }
  if (!rep.tolerance_failures.empty() ||
      (!rep.limit_violations.empty() && !options.allow_over_limits))
    return rep;  // nothing written

  // write into a temporary sibling, then rename into place
  // built by appends: `"." + std::string` makes gcc 12 -O3 warn -Wrestrict (a false positive)
  std::string tmp_name = ".";
  tmp_name += rep.out_dir.filename().string();
  tmp_name += ".tmp-" + std::to_string(::getpid());
  const fs::path tmp = rep.out_dir.parent_path() / tmp_name;
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp, ec);  // and the output folder's parents
  if (ec) throw skein::InputError(tmp.string() + ": cannot create the folder: " + ec.message());
  try {
    if (options.format == Format::crazyswarm2) {
      for (std::size_t i : selected)
        write_text(tmp / (rep.run.vehicles[i] + ".csv"), crazyswarm2_csv(fitted[i]));
    } else {
      // one table, rows by vehicle then time (as a per-vehicle groupby reads it)
      std::string s = "time_s,vehicle,name,x_m,y_m,z_m\n";
      for (std::size_t i : selected)
        for (std::size_t r = 0; r < paths[i].t_s.size(); ++r) {
          const auto& p = paths[i].p_W_m[r];
          s += num(paths[i].t_s[r]) + "," + std::to_string(i) + "," + rep.run.vehicles[i] + "," +
               num(p.x()) + "," + num(p.y()) + "," + num(p.z()) + "\n";
        }
      write_text(tmp / "positions.csv", s);
    }
    rep.written = true;
    write_text(tmp / "export.json", report_json(rep).dump(2) + "\n");
    publish(tmp, rep.out_dir);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  return rep;
}

std::string report_text(const ExportReport& r) {
  std::string s;
  char b[400];
  std::snprintf(b, sizeof b, "%s path of %s%s, %s format\n", path_name(r.options.path),
                r.run.scenario.c_str(),
                r.run.variant.empty() ? "" : (" [" + r.run.variant + "]").c_str(),
                format_name(r.options.format));
  s += b;
  if (r.options.format == Format::crazyswarm2) {
    std::snprintf(b, sizeof b,
                  "  tolerance %.4g m; limits (per axis) v_max %s m/s, a_max %s m/s^2; speed and "
                  "acceleration of the polynomials: exact maxima (roots of the derivative)\n",
                  r.options.fit.tolerance_m,
                  r.run.v_max_mps ? num(*r.run.v_max_mps, "%g").c_str() : "none",
                  r.run.a_max_mps2 ? num(*r.run.a_max_mps2, "%g").c_str() : "none");
    s += b;
    std::snprintf(b, sizeof b, "  %-12s %6s %8s %12s %14s %10s %14s %11s\n", "vehicle", "pieces",
                  "dur (s)", "max dev (m)", "max|v_i| (m/s)", "max|v| m/s", "max|a_i| m/s^2",
                  "max|a| m/s^2");
    s += b;
    for (const auto& v : r.vehicles) {
      std::snprintf(b, sizeof b, "  %-12s %6zu %8.2f %12.4f %14.3f %10.3f %14.3f %11.3f\n",
                    v.name.c_str(), v.pieces, v.end_s - v.start_s, v.max_deviation_m,
                    v.rates.axis_speed_mps.value, v.rates.speed_mps.value,
                    v.rates.axis_accel_mps2.value, v.rates.accel_mps2.value);
      s += b;
    }
  } else {
    for (const auto& v : r.vehicles) {
      std::snprintf(b, sizeof b, "  %-12s %zu samples, t = %.3f .. %.3f s\n", v.name.c_str(),
                    v.samples, v.start_s, v.end_s);
      s += b;
    }
  }
  for (const auto& f : r.tolerance_failures) s += "  FIT FAILED: " + f + "\n";
  for (const auto& f : r.limit_violations)
    s += std::string("  ") +
         (r.options.allow_over_limits ? "over the limit (allowed): " : "OVER THE LIMIT: ") + f +
         "\n";
  for (const auto& n : r.notes) s += "  note: " + n + "\n";
  if (r.written)
    s += "  written to " + r.out_dir.string() + "\n";
  else
    s +=
        "  nothing written" +
        std::string(r.tolerance_failures.empty() ? " (--allow-over-limits writes it anyway)" : "") +
        "\n";
  return s;
}

}  // namespace skein::exporter
