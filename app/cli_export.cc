// `skein export`: a run's flown or planned paths for another flight stack (docs/export.md).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "app/cli.h"
#include "exporter/export.h"

namespace skein::cli {

namespace {

CLI::Validator positive_number(const std::string& what) {
  return CLI::Validator(
      [what](std::string& text) {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0' || !(v > 0) || !std::isfinite(v))
          return "must be " + what + " > 0, got '" + text + "'";
        return std::string();
      },
      "NUMBER > 0");
}

}  // namespace

void add_export(CLI::App& app, ExportCommand& c) {
  auto* ex = app.add_subcommand(
      "export",
      "Write a run's flown or planned paths for real vehicles: Crazyswarm2 trajectory files "
      "(7th-order polynomial pieces, fitted within a tolerance and checked against v_max / "
      "a_max) or a plain CSV table (docs/export.md)");
  c.cmd = ex;
  ex->add_option("RUN", c.run, "Run folder (skein run --out DIR writes one)")->required();
  ex->add_option("--format", c.format,
                 "crazyswarm2: one <vehicle>.csv per vehicle for Crazyswarm2's uploadTrajectory "
                 "(uav_trajectory.Trajectory.loadcsv); csv: positions.csv, "
                 "time_s,vehicle,name,x_m,y_m,z_m")
      ->required()
      ->check(CLI::IsMember({"crazyswarm2", "csv"}));
  ex->add_option("--path", c.path,
                 "flown: trajectory.csv's positions (default); planned: the MPC's plans "
                 "(plans.csv), the head of each plan until the next")
      ->check(CLI::IsMember({"flown", "planned"}));
  ex->add_option("--out", c.out, "Output folder (default RUN/export/<format>-<path>)");
  ex->add_option("--vehicles", c.vehicles, "Only these vehicles, by name (comma-separated)");
  ex->add_option("--tolerance-m", c.tolerance_m,
                 "crazyswarm2: largest distance between polynomial and path at every sample "
                 "(default 0.02 m)")
      ->check(positive_number("a distance in m"));
  ex->add_option("--piece-s", c.piece_s,
                 "crazyswarm2: longest piece; the path is cut into equal pieces no longer than "
                 "this, then pieces that miss the tolerance are halved (default 2 s)")
      ->check(positive_number("a duration in s"));
  ex->add_option("--accel-tolerance-mps2", c.accel_tolerance_mps2,
                 "crazyswarm2, flown path: also halve a piece while its acceleration misses the "
                 "flown one (differenced velocities) by more than this (default 3; 0: off)")
      ->check(CLI::Validator(
          [](std::string& text) {
            char* end = nullptr;
            const double v = std::strtod(text.c_str(), &end);
            if (end == text.c_str() || *end != '\0' || !(v >= 0) || !std::isfinite(v))
              return "must be an acceleration in m/s^2 >= 0, got '" + text + "'";
            return std::string();
          },
          "NUMBER >= 0"));
  ex->add_flag("--allow-over-limits", c.allow_over_limits,
               "crazyswarm2: write the files even when a polynomial exceeds the run's v_max or "
               "a_max (reported either way)");
  ex->add_flag("--overwrite", c.overwrite, "Replace a non-empty output folder");
}

int export_main(const ExportCommand& c) {
  exporter::ExportOptions o;
  o.format = c.format == "csv" ? exporter::Format::csv : exporter::Format::crazyswarm2;
  o.path = c.path == "planned" ? exporter::PathKind::planned : exporter::PathKind::flown;
  o.out = c.out;
  o.fit.tolerance_m = c.tolerance_m;
  o.fit.max_piece_s = c.piece_s;
  o.fit.accel_tolerance_mps2 = c.accel_tolerance_mps2;
  o.vehicles = split_commas(c.vehicles);
  o.allow_over_limits = c.allow_over_limits;
  o.overwrite = c.overwrite;
  const exporter::ExportReport r = exporter::export_run(c.run, o);
  std::printf("%s", exporter::report_text(r).c_str());
  // a failed check is a verdict on the run's path, not bad input: exit 1, as --strict's is
  return r.written ? 0 : 1;
}

}  // namespace skein::cli
