// The run viewer and the sweep dashboard (docs/viewer.md).
//
// write_run_viewer reads a run folder (docs/cosim.md "Outputs": scene.json, summary.json,
// trajectory.csv, clearances.csv, solves.csv, plans.csv, disturbances.csv, events.jsonl) and
// writes one self-contained HTML page — three.js and the data inlined, nothing fetched when it is
// opened from disk — showing the obstacles' meshes, the vehicles and their trails, the plans and
// hover boxes at each controller tick, kicks, crashes and collisions, with a time slider, camera
// views and a per-vehicle table. write_sweep_dashboard does the same for a `skein sweep` folder:
// index.html with the report's rates and intervals, the clearance and target-time distributions,
// and a viewer per kept failing run.
//
// Everything is checked before a byte is written: a missing file, a malformed or truncated row, a
// run that does not belong to its sweep throw skein::InputError naming the file, the line and the
// field (the CLI's exit 2), so a page is never written that would fail in the browser.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace skein::view {

struct ViewerInfo {
  std::filesystem::path file;  // the page written
  std::size_t bytes = 0;
  int vehicles = 0, obstacles = 0;
  std::size_t samples = 0;  // trajectory samples (times)
  std::size_t plans = 0;    // plans drawn (plans.csv's solves)
  int crashes = 0, collisions = 0, kicks = 0;
  double t_begin_s = 0.0, t_end_s = 0.0;
};

// The page of the run folder `run_dir` into `out` (run_dir/viewer.html when empty).
ViewerInfo write_run_viewer(const std::filesystem::path& run_dir,
                            const std::filesystem::path& out = {});

struct DashboardInfo {
  std::filesystem::path file;  // index.html
  std::size_t bytes = 0;
  std::size_t groups = 0;               // table rows: variant × grid point
  std::vector<ViewerInfo> run_viewers;  // one per kept run folder (kept/<id>/viewer.html)
};

// index.html of the sweep folder `sweep_dir` (into `out`, default sweep_dir/index.html), from the
// report the sweep wrote (sweep_report.json: sweep/report.h, the same counts and Wilson intervals
// as sweep.md), and a viewer in every kept run folder, each checked to be this sweep's run (its
// record in runs/, the same trajectory hash).
DashboardInfo write_sweep_dashboard(const std::filesystem::path& sweep_dir,
                                    const std::filesystem::path& out = {});

// Whether `dir` is a sweep folder (holds sweep.json) rather than a run folder.
bool is_sweep_folder(const std::filesystem::path& dir);

}  // namespace skein::view
