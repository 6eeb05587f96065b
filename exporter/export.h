// `skein export` (docs/export.md): a run's flown or planned paths as files another flight stack
// reads. Crazyswarm2: one trajectory CSV per vehicle for `uploadTrajectory` (one row per piece:
// duration, then 8 coefficients each of x, y, z, yaw), fitted within a tolerance and checked
// against the vehicle's limits; csv: the sampled positions as one plain table.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "exporter/polynomial.h"
#include "exporter/run_folder.h"

namespace skein::exporter {

enum class Format { crazyswarm2, csv };
enum class PathKind { flown, planned };

// Pieces of one poly4d trajectory a Crazyflie holds: its trajectory memory is 4096 bytes and a
// piece (4 × 8 float coefficients + a float duration) 132 (crazyflie-firmware,
// src/modules/src/crtp_commander_high_level.c: "4k allows us to store 31 poly4d pieces").
inline constexpr int kCrazyflieMaxPieces = 31;

struct ExportOptions {
  Format format = Format::crazyswarm2;
  PathKind path = PathKind::flown;
  std::filesystem::path out;          // empty: RUN/export/<format>-<path>
  FitSettings fit;                    // crazyswarm2: tolerance and piece lengths
  std::vector<std::string> vehicles;  // empty: every vehicle of the run
  bool allow_over_limits = false;     // write even when a polynomial exceeds v_max / a_max
  bool overwrite = false;             // replace a non-empty output folder
};

struct VehicleExport {
  std::string name;
  std::string file;  // written file name (crazyswarm2), inside the output folder
  std::size_t samples = 0;
  double start_s = 0.0, end_s = 0.0;  // the path's time range in the run
  // crazyswarm2 only
  std::size_t pieces = 0;
  double max_deviation_m = 0.0, max_deviation_at_s = 0.0;
  double max_accel_deviation_mps2 = 0.0;  // flown: against the differenced velocities
  bool within_tolerance = true;
  std::string fit_failure;
  RateExtremes rates;
};

struct ExportReport {
  RunInfo run;
  ExportOptions options;
  std::filesystem::path out_dir;
  std::vector<VehicleExport> vehicles;
  // checks that failed, one line each, naming the vehicle, the piece, the value and the bound
  std::vector<std::string> tolerance_failures, limit_violations;
  std::vector<std::string> notes;  // e.g. more pieces than a Crazyflie holds
  bool written = false;
};

// The default output folder: RUN/export/<format>-<path>.
std::filesystem::path default_export_dir(const std::filesystem::path& run_dir, Format format,
                                         PathKind path);

// Reads the run folder, fits and checks (crazyswarm2), and writes the files and export.json into
// a temporary folder next to the output folder, renamed into place only when everything was
// written: an error leaves nothing half-written. Bad input (the folder, its files, an unknown
// vehicle, an occupied output folder without `overwrite`) throws skein::InputError before anything
// is written. A failed check (a vehicle not fitted within the tolerance, or beyond its limits
// without `allow_over_limits`) is returned in the report with `written` false and nothing written.
ExportReport export_run(const std::filesystem::path& run_dir, const ExportOptions& options);

// The report as a table for stdout (one row per vehicle) followed by the checks and notes.
std::string report_text(const ExportReport& report);

// Writes a trajectory in Crazyswarm2's CSV layout (header row, then per piece: duration and the
// coefficients of x, y, z, yaw in increasing power), numbers with 17 significant digits.
std::string crazyswarm2_csv(const PiecewisePolynomial& traj);

}  // namespace skein::exporter
