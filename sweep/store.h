// The sweep folder (docs/sweep.md): what lands where, written so that nothing is lost.
//   sweep.json        the definition (spec.h definition_json); a re-run compares it
//   runs/<id>.json    one record per finished run, written atomically (temp file + rename) as the
//                     run completes, so a sweep killed at any moment keeps every finished run
//   work/             run folders while their runs go (emptied at start: a killed run reruns)
//   kept/<id>/        the run folders --keep-runs keeps (failing runs by default)
//   sweep.csv, sweep_timing.csv, sweep.md, *.png: the report (report.h), rewritten at the end
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

#include "sweep/spec.h"

namespace skein::sweep {

// How a run ended. ok / criteria_not_met: the run finished (summary.json's "success");
// error: `skein run` refused or failed (exit 2/3); crashed: killed by a signal; timed_out: still
// running after --run-timeout.
enum class RunStatus : std::uint8_t { ok, criteria_not_met, error, crashed, timed_out };
const char* to_string(RunStatus s);

// One finished run as stored in runs/<id>.json.
struct RunRecord {
  std::string id;
  int index = 0;
  std::string variant;
  std::vector<std::string> grid;  // "key=value" per axis
  std::uint64_t seed = 0;
  RunStatus status = RunStatus::error;
  int exit_code = 0;         // or the signal number (crashed)
  std::string error;         // the end of the run's log when it did not finish
  std::string summary_json;  // summary.json's text ("" when the run wrote none)
  double elapsed_s = 0.0;    // process wall time seen by the sweep (timing, not a result)
  bool failing() const { return status != RunStatus::ok; }
};

std::string record_to_json(const RunRecord& r);
// Throws std::invalid_argument naming the file for a record that cannot be read back.
RunRecord record_from_json(const std::string& text, const std::filesystem::path& file);

// Creates the folder (and its sweep.json) or accepts it when it holds this very sweep; refuses
// (std::invalid_argument naming the folder and what differs) a folder holding another sweep's
// results or files that are not a sweep's. Empties work/.
void prepare_sweep_dir(const std::filesystem::path& dir, const std::string& definition);

// The records already in runs/ (by id). A half-written temp file is ignored and removed.
std::map<std::string, RunRecord> load_records(const std::filesystem::path& dir);

// runs/<id>.json, atomically.
void write_record(const std::filesystem::path& dir, const RunRecord& record);

// Writes `text` to `path` atomically (temp file in the same folder, then rename).
void write_file_atomic(const std::filesystem::path& path, const std::string& text);

}  // namespace skein::sweep
