// One run of a scenario with its outputs in one folder (docs/cosim.md):
//   trajectory.csv  per vehicle every outputs.trajectory_every_steps physics steps, full precision
//   commands.csv    every new position command (tick, vehicle, command)
//   solves.csv      every MPC solve (vehicle, tick, status, nodes, times, cost)
//   disturbances.csv every position kick (tick, vehicle, kick)
//   clearances.csv  at the trajectory samples: FCL clearance to every obstacle and the nearest
//                   vehicle, formation error (what `skein plot` draws)
//   events.jsonl    collisions (with depth), infeasible solves, fallbacks, pop-up detections,
//                   task events, targets reached, notices — one JSON object per line
//   summary.json    the metrics (cosim.h RunMetrics) with the scenario's identity and the verdict
//   figure.png      always (unless rendering is off): the top-down trajectories (render/figure.h)
//   video.mp4       when asked (render/video.h; PNG frames if ffmpeg is missing)
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cosim/cosim.h"
#include "cosim/scenario.h"
#include "render/figure.h"

namespace skein::cosim {

struct RunOptions {
  std::filesystem::path out_dir;  // required unless write_files is false
  // false: nothing is written and no folder is needed (the Python binding's skein.run(out=None)
  // keeps the logs in memory); video and figures are then off, the monodromy is still computed.
  bool write_files = true;
  bool overwrite = false;     // allow a non-empty out_dir (our own files are replaced)
  std::optional<bool> video;  // unset: the scenario's outputs.video
  bool render = true;         // false (--no-render): no video, no figure
  bool quiet = false;         // no progress lines
  ProgressHook progress;      // unset and !quiet: progress lines to stderr
  // Set (e.g. by a SIGINT/SIGTERM handler) to stop the run at the next physics step: the outputs
  // then hold everything up to that step and summary.json says "interrupted": true.
  // The solver polls it too (a long solve ends at its next node, miqp.h), and so do the late
  // stages (the rest are skipped, the summary says which).
  const std::atomic<bool>* stop_requested = nullptr;
  // When the run was stopped: why, as a note for the summary (e.g. "stopped by --max-wall-s 60");
  // unset: no note beyond "interrupted".
  std::function<std::string()> stop_reason;
  // Called once at the end, after the late stages, with the finished simulation: its in-memory
  // logs (trajectory, commands, solves, kicks, events) for a caller that wants more than the
  // folder (the Python binding copies them into arrays here). Must not throw.
  std::function<void(const CoSimulation&)> on_finished;
};

struct RunResult {
  RunMetrics metrics;
  std::filesystem::path out_dir;
  std::vector<std::string> notes;  // e.g. "video: ffmpeg not found, PNG frames written"
  bool figure_written = false;
  bool video_written = false;
  render::FigureSpec figure;  // what figure.png shows (compare overlays reuse it)
};

// Refuses (std::invalid_argument naming the folder) to use an existing non-empty folder unless
// `overwrite`; creates it otherwise. With overwrite, removes only the files a run writes.
void prepare_output_dir(const std::filesystem::path& dir, bool overwrite);

// Checks everything that could fail before the physics starts (the output folder, the video
// path and encoder), then runs with the logs streamed to the folder as it goes, writes
// summary.json (atomically: temp file + rename, its space reserved before the run), and only then
// the late stages (video, figures, monodromy), after which the summary is written again. Throws
// std::invalid_argument before the run for bad options; after the run starts failures are notes in
// the result and summary.
RunResult run_scenario(const Scenario& scenario, const RunOptions& options);

// What `skein check` does: loads the file with `lo` and every variant it defines (or only
// lo.variant), builds each one's simulation once (so the controller's start-up checks
// refuse here what `run` would refuse), and returns the text `skein check` prints (description,
// notes, the OK line). Throws std::invalid_argument with the message `skein check` prints.
std::string check_scenario(const std::filesystem::path& file, const LoadOptions& options);

// A run stopped before its physics began (SIGTERM while its meshes load): `dir` gets a
// summary.json for `scenario` (its fields as loaded without meshes) with "interrupted": true, no
// steps, and the notes (the stage, the reason). The folder is prepared as for a run (refused as
// by prepare_output_dir). Returns the notes written.
std::vector<std::string> write_interrupted_summary(const Scenario& scenario,
                                                   const std::filesystem::path& dir, bool overwrite,
                                                   std::vector<std::string> notes);

// The folder of a simulation that was not run by run_scenario (the step API's, python/): the logs,
// scenario.txt, figure.png (figure_3d.png in 3D) when `render`, and summary.json from `metrics`
// and `notes`, as run_scenario writes them (no video). The folder is refused as by
// prepare_output_dir (std::invalid_argument); later failures are added to the notes, which are
// returned (the summary written holds them).
std::vector<std::string> write_outputs(const CoSimulation& sim, const RunMetrics& metrics,
                                       std::vector<std::string> notes,
                                       const std::filesystem::path& dir, bool overwrite,
                                       bool render);

// One event as a line of events.jsonl (JSON without the newline; bodies by name).
std::string event_json(const Scenario& scenario, const RunEvent& event);

// The summary as JSON text (what summary.json holds).
std::string summary_json(const Scenario& scenario, const RunMetrics& metrics,
                         const std::vector<std::string>& notes);

// The formation snapshot of the fleet now (render::FigureSnapshot: positions, colours, each
// wingman linked to its parent in its group's tree), for the figure.
render::FigureSnapshot formation_snapshot(const CoSimulation& sim);
render::FigureSnapshot formation_snapshot(double time_s,
                                          const std::vector<sim::VehicleState>& states,
                                          const std::vector<controller::FormationTree>& groups);

// The times of the figure's snapshots: outputs.snapshots_s, or 1/4, 1/2, 3/4 of the run.
std::vector<double> snapshot_times(const Scenario& scenario);

// The figure of a finished simulation: trajectories with time marks, obstacles with names,
// targets, the formation snapshots the simulation took (CoSimulation::figure_snapshots), where
// task events, collisions and arrivals happened.
render::FigureSpec figure_spec(const CoSimulation& sim);

}  // namespace skein::cosim
