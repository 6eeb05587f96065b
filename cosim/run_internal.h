// Internal to cosim/ (not installed): the parts of a run's output folder (run.h), shared by its
// rooms:
//   run_logs.cc     — the logs streamed as the run goes (OutputStreams), events.jsonl's lines
//   run_summary.cc  — summary.json's text and its atomic file (SummaryFile)
//   run_figure.cc   — the figure: its spec, its formation snapshots, the PNGs (write_figures)
//   run_scene.cc    — scene.json: what the viewer (view/) needs beyond the logs
//   run.cc          — the run: the folder, the checks before the physics, the loop, the late stages
#pragma once

#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cosim/cosim.h"
#include "cosim/scenario.h"
#include "render/figure.h"
#include "render/renderer.h"

namespace skein::cosim {

// what a crash or a collision was with, by name ("ground" for the ground)
std::string body_name(const Scenario& sc, CollisionWith kind, int index);

// The logs, streamed: each file gets the rows that appeared since the last flush, and is flushed,
// so a run that is killed keeps everything up to its last flush. A file that fails (e.g. the disk
// is full) stops being written and is named in the summary; the run goes on.
class OutputStreams {
 public:
  using Writer = void (*)(const CoSimulation&, std::FILE*, std::size_t);
  // opens trajectory.csv, commands.csv, solves.csv, disturbances.csv, events.jsonl, plans.csv and
  // clearances.csv in `dir` and writes their headers
  OutputStreams(const std::filesystem::path& dir, const CoSimulation& sim);
  ~OutputStreams() { close(); }
  OutputStreams(const OutputStreams&) = delete;
  OutputStreams& operator=(const OutputStreams&) = delete;

  void flush(const CoSimulation& sim);
  void close();
  // one line per file that was not written completely
  std::vector<std::string> problems() const;

 private:
  struct Stream {
    std::filesystem::path path;
    std::FILE* f = nullptr;
    Writer write = nullptr;
    std::size_t (*count)(const CoSimulation&) = nullptr;
    std::size_t written = 0;
    std::string error;
  };
  std::vector<Stream> streams_;

  void add(const std::filesystem::path& dir, const char* name, const std::string& header, Writer w,
           std::size_t (*count)(const CoSimulation&));
  static void fail(Stream& s, const std::string& why);
};

// summary.json, atomically: the text goes to summary.json.tmp, which is then renamed. The tmp file
// is reserved before the run (ReserveSummary) so that a disk that fills during the run still has
// room for the summary.
class SummaryFile {
 public:
  explicit SummaryFile(std::filesystem::path dir);
  // Returns an empty string when written, else what went wrong.
  std::string write(const std::string& text) const;
  bool reserved() const { return reserved_; }

 private:
  std::filesystem::path dir_;
  bool reserved_ = false;
  std::filesystem::path tmp() const { return dir_ / "summary.json.tmp"; }
};

// figure.png of a finished simulation and, for 3D scenarios, figure_3d.png (the perspective still
// of the final scene with the whole trails, since the top-down figure hides what happened in z:
// flying over or under an obstacle) and figure_side.png (the figure seen from the side, z with a
// scale). The renderer is the video's when there is one, made here
// when the 3D still needs it. Failures become notes; returns whether figure.png was written.
bool write_figures(const CoSimulation& sim, const render::FigureSpec& spec,
                   const std::filesystem::path& dir, std::unique_ptr<render::Renderer>& renderer,
                   render::Image& image, std::vector<std::string>& notes);

// scene.json (docs/cosim.md "Outputs"): dims, times, the obstacles as world-frame triangle meshes
// (meshes over kSceneMaxTriangles drawn as their bounding box, said in the notes), the vehicles,
// the targets, when each pop-up was first detected. Written after the run (the detections are
// known then); a failure is a note, and so is a mesh drawn as its box (also in scene.json's notes;
// scene_json appends them to `run_notes` when given).
inline constexpr std::size_t kSceneMaxTriangles = 50000;
std::string scene_json(const CoSimulation& sim, std::vector<std::string>* run_notes = nullptr);
void write_scene_json(const CoSimulation& sim, const std::filesystem::path& dir,
                      std::vector<std::string>& notes);

}  // namespace skein::cosim
