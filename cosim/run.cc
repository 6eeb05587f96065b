// One run of a scenario (run.h): the output folder, the checks before the physics, the run with
// its logs streamed, the summary, then the late stages (video, figures, monodromy). The logs'
// writers, the summary's text and the figure are in their own rooms (run_internal.h).
#include "cosim/run.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>

#include "core/input_error.h"
#include "cosim/monodromy.h"
#include "cosim/run_internal.h"
#include "render/renderer.h"
#include "render/video.h"
#include "view/viewer.h"

namespace skein::cosim {

namespace {

// The files a run writes (and that --overwrite may remove).
const char* const kOutputFiles[] = {
    "trajectory.csv", "commands.csv",     "solves.csv",     "disturbances.csv", "events.jsonl",
    "summary.json",   "figure.png",       "video.mp4",      "ffmpeg.log",       "scenario.txt",
    "figure_3d.png",  "summary.json.tmp", "clearances.csv", "figure_side.png",  "plans.csv",
    "scene.json",     "viewer.html",      "viewer.html.tmp"};

}  // namespace

void prepare_output_dir(const std::filesystem::path& dir, bool overwrite) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (dir.empty()) throw skein::InputError("--out: an output folder is required");
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec))
      throw skein::InputError("--out " + dir.string() + ": exists and is not a folder");
    if (!fs::is_empty(dir, ec)) {
      if (!overwrite)
        throw skein::InputError(
            "--out " + dir.string() +
            ": output folder exists and is not empty (pass --overwrite to replace a "
            "previous run's files)");
      for (const char* name : kOutputFiles) fs::remove(dir / name, ec);
      fs::remove_all(dir / "frames", ec);
      fs::remove_all(dir / "plots", ec);  // skein plot's default folder: of the old run
    }
  } else {
    fs::create_directories(dir, ec);
    if (ec)
      throw skein::InputError("--out " + dir.string() +
                              ": cannot create the folder: " + ec.message());
  }
  // the folder must be writable before an hour of physics finds out otherwise
  const fs::path probe = dir / ".skein_write_probe";
  {
    std::ofstream f(probe);
    if (!f) throw skein::InputError("--out " + dir.string() + ": folder is not writable");
  }
  fs::remove(probe, ec);
}

namespace {

// what `skein check` warns of, a run says too (and keeps in the summary)
void scenario_notes(const Scenario& sc, bool quiet, std::vector<std::string>& notes) {
  for (const auto& note : sc.notes) {
    notes.push_back(note);
    if (!quiet) std::cerr << "[skein] note: " << note << "\n";
  }
  for (const auto& o : sc.obstacles)
    for (const auto& w : o.mesh_warnings) {
      notes.push_back("mesh: " + w);
      if (!quiet) std::cerr << "[skein] warning: " << w << "\n";
    }
}

// The video of a run: the renderer (also the figures' when there is one), the encoder, and the
// frame hook's image and camera, alive for the whole run.
struct VideoRecording {
  std::unique_ptr<render::Renderer> renderer;
  std::unique_ptr<render::VideoWriter> writer;
  render::Image image;
  render::CameraSpec cam;
};

render::VideoOptions video_options(const Scenario& sc, const std::filesystem::path& out_dir) {
  render::VideoOptions vo;
  vo.output_dir = out_dir;
  vo.width_px = sc.outputs.width_px;
  vo.height_px = sc.outputs.height_px;
  vo.fps = sc.outputs.fps;
  return vo;
}

// Before the physics: whether the video can be recorded (false: a note, and no video; a video
// that cannot be recorded costs the video, not the run, nothing else is lost).
bool check_video(const render::VideoOptions& vo, bool quiet, std::vector<std::string>& notes) {
  render::VideoCheck vc = render::check_video_output(vo);
  bool ok = true;
  if (!vc.ok()) {
    notes.push_back("video not recorded: " + vc.message());
    if (!quiet) std::cerr << "[skein] warning: video not recorded: " << vc.message() << "\n";
    ok = false;
  }
  for (const auto& n : vc.notices) notes.push_back("video: " + n);
  return ok;
}

// The renderer and the encoder, and the frame hook that feeds them (when both could be made).
void start_video(CoSimulation& sim, const render::VideoOptions& vo, bool quiet, VideoRecording& v,
                 std::vector<std::string>& notes) {
  const Scenario& sc = sim.scenario();
  render::RendererOptions ro;
  ro.width_px = sc.outputs.width_px;
  ro.height_px = sc.outputs.height_px;
  try {
    v.renderer = std::make_unique<render::Renderer>(ro);
    v.writer = std::make_unique<render::VideoWriter>(vo);
  } catch (const std::exception& e) {
    notes.push_back(std::string("video not recorded: ") + e.what());
    if (!quiet) std::cerr << "[skein] warning: video not recorded: " << e.what() << "\n";
    v.writer.reset();
  }
  if (v.writer && !v.writer->notice().empty()) notes.push_back("video: " + v.writer->notice());
  if (v.writer) {
    render::Renderer* r = v.renderer.get();
    render::VideoWriter* w = v.writer.get();
    render::Image* image = &v.image;
    const render::CameraSpec* cam = &v.cam;
    sim.set_frame_hook(
        [r, w, image, cam](const render::SceneSnapshot& s) {
          r->render(s, *cam, image);
          w->write(*image);
        },
        sc.outputs.fps);
  }
}

// The physics, with the logs streamed to disk as it goes (every simulated second) and a stop
// request (SIGINT/SIGTERM in the CLI) honoured at the next step. Returns whether it was stopped.
bool fly(CoSimulation& sim, const RunOptions& opt, OutputStreams* streams) {
  const int64_t flush_every =
      std::max<int64_t>(1, static_cast<int64_t>(std::llround(1.0 / sim.scenario().physics_step_s)));
  bool interrupted = false;
  while (sim.step()) {
    if (opt.stop_requested && opt.stop_requested->load()) {
      interrupted = true;
      break;
    }
    if (streams && sim.physics_step() % flush_every == 0) streams->flush(sim);
  }
  if (interrupted) sim.stop();
  if (streams) {
    streams->flush(sim);
    streams->close();
  }
  return interrupted;
}

// provenance: the validated scenario as run (variant and --set overrides applied)
void write_scenario_txt(const Scenario& sc, const std::filesystem::path& dir,
                        std::vector<std::string>& notes) {
  std::ofstream f(dir / "scenario.txt");
  f << describe(sc);
  if (!f) notes.push_back("could not write " + (dir / "scenario.txt").string());
}

}  // namespace

RunResult run_scenario(const Scenario& scenario, const RunOptions& opt) {
  // the solver polls the same stop request: a long solve ends at its next node (miqp.h)
  Scenario sc = scenario;
  sc.controller.solver.stop = StopToken{opt.stop_requested};
  RunResult res;
  res.out_dir = opt.out_dir;
  const bool files = opt.write_files;
  bool video = files && opt.render && opt.video.value_or(sc.outputs.video);

  // everything that can fail is checked before the physics starts
  if (files) prepare_output_dir(opt.out_dir, opt.overwrite);
  scenario_notes(sc, opt.quiet, res.notes);
  const render::VideoOptions vo = video_options(sc, opt.out_dir);
  if (video) video = check_video(vo, opt.quiet, res.notes);
  CoSimulation sim(sc);

  VideoRecording rec;
  rec.cam.mode = sc.outputs.camera == CameraKind::top ? render::CameraMode::top_down
                                                      : render::CameraMode::perspective;
  if (video) start_video(sim, vo, opt.quiet, rec, res.notes);
  if (!opt.quiet) {
    if (opt.progress)
      sim.set_progress_hook(opt.progress);
    else
      sim.set_progress_hook([](const std::string& line) { std::cerr << line << "\n"; });
  }

  std::vector<std::string> robustness = sim.robustness_lines();
  std::vector<TighteningFigures> tightening = sim.tightening();
  std::optional<SummaryFile> summary;
  std::optional<OutputStreams> streams;
  if (files) {
    summary.emplace(opt.out_dir);
    if (!summary->reserved())
      res.notes.push_back("summary.json: could not reserve its space before the run");
    streams.emplace(opt.out_dir, sim);
  }
  const bool interrupted = fly(sim, opt, streams ? &*streams : nullptr);
  res.metrics = sim.metrics();
  res.metrics.robustness = robustness;
  res.metrics.tightening = tightening;
  res.metrics.interrupted = interrupted;
  if (interrupted)
    res.notes.push_back("interrupted at t = " + std::to_string(sim.time_s()) +
                        " s: outputs hold everything up to then");
  for (const auto& e : sim.events())
    if (e.kind == RunEventKind::notice) res.notes.push_back(e.detail);
  if (streams)
    for (const auto& pbl : streams->problems()) res.notes.push_back(pbl);
  if (files) {
    write_scenario_txt(sc, opt.out_dir, res.notes);
    write_scene_json(sim, opt.out_dir, res.notes);
  }
  // the summary first, then the late stages (video, figures, analysis): a late stage that fails
  // or never ends costs a note, not the run
  auto write_summary = [&] {
    if (!summary) return;
    const std::string err = summary->write(summary_json(sc, res.metrics, res.notes));
    if (!err.empty()) {
      res.notes.push_back("summary.json: " + err);
      if (!opt.quiet) std::cerr << "[skein] summary.json not written: " << err << "\n";
    }
  };
  write_summary();
  auto late = [&](const char* what, auto&& stage) {
    try {
      stage();
    } catch (const std::exception& e) {
      res.notes.push_back(std::string(what) + " failed: " + e.what());
    }
  };
  late("video", [&] {
    if (!rec.writer) return;
    render::VideoResult vr = rec.writer->close();
    res.video_written = vr.ok;
    if (!vr.ok || !vr.mp4) res.notes.push_back("video: " + vr.message);
  });
  late("figure", [&] {
    res.figure = figure_spec(sim);
    if (!opt.render || !files) return;
    res.figure_written =
        write_figures(sim, res.figure, opt.out_dir, rec.renderer, rec.image, res.notes);
  });
  // the browser viewer reads the folder back (view/viewer.h): after the summary, whose seed and
  // verdict it shows; with figures on only, as the PNGs are
  late("viewer", [&] {
    if (!opt.render || !files) return;
    view::write_run_viewer(opt.out_dir);
  });
  // a stop request skips the analysis (the video above is still closed: its frames are on disk
  // and closing only finishes the file; the figure is what the user looks at first, and takes
  // well under a second); the summary then says so
  if (opt.stop_requested && opt.stop_requested->load()) {
    res.metrics.interrupted = true;
    res.notes.push_back(
        "the stop request skipped: monodromy (the logs and the summary are complete)");
  } else {
    late("monodromy", [&] {
      // per vehicle (the formation system is block diagonal): linear in the fleet, 100 vehicles
      // ~0.1 s
      MonodromySummary mono = monodromy_report(sc);
      res.metrics.monodromy_spectral_radius = mono.spectral_radius;
    });
  }
  if (res.metrics.interrupted && opt.stop_reason) res.notes.push_back(opt.stop_reason());
  write_summary();
  if (opt.on_finished) opt.on_finished(sim);
  return res;
}

std::string check_scenario(const std::filesystem::path& file, const LoadOptions& options) {
  // every variant's meshes, read (and decomposed) once
  LoadOptions lo = options;
  if (!lo.mesh_cache) lo.mesh_cache = std::make_shared<MeshCache>();
  Scenario sc = load_scenario(file, lo);
  // what `run` would refuse at start-up (the controller's checks of the initial state, e.g.
  // hover boxes that W makes too large for the spacing) is refused here first, per variant
  std::vector<std::string> to_build{lo.variant};
  if (lo.variant.empty())
    for (const auto& v : sc.variant_names) to_build.push_back(v);
  for (const auto& v : to_build) {
    LoadOptions lv = lo;
    lv.variant = v;
    Scenario sv = v == lo.variant ? sc : load_scenario(file, lv);
    try {
      CoSimulation probe(sv);
    } catch (const std::invalid_argument& e) {
      throw skein::InputError(std::string(e.what()) + (v.empty() ? "" : " (variant '" + v + "')"));
    }
  }
  std::string text = describe(sc);
  for (const auto& note : sc.notes) text += "note: " + note + "\n";
  text += "OK: " + file.string() + " and its " + std::to_string(sc.variant_names.size()) +
          " variant(s) are valid\n";
  return text;
}

std::vector<std::string> write_interrupted_summary(const Scenario& scenario,
                                                   const std::filesystem::path& dir, bool overwrite,
                                                   std::vector<std::string> notes) {
  prepare_output_dir(dir, overwrite);
  RunMetrics m;
  m.interrupted = true;
  m.success = false;
  m.failures.emplace_back("stopped before the physics began");
  SummaryFile summary(dir);
  const std::string err = summary.write(summary_json(scenario, m, notes));
  if (!err.empty()) notes.push_back("summary.json: " + err);
  return notes;
}

std::vector<std::string> write_outputs(const CoSimulation& sim, const RunMetrics& metrics,
                                       std::vector<std::string> notes,
                                       const std::filesystem::path& dir, bool overwrite,
                                       bool render) {
  prepare_output_dir(dir, overwrite);
  SummaryFile summary(dir);
  {
    OutputStreams streams(dir, sim);
    streams.flush(sim);
    streams.close();
    for (const auto& pbl : streams.problems()) notes.push_back(pbl);
  }
  write_scenario_txt(sim.scenario(), dir, notes);
  write_scene_json(sim, dir, notes);
  if (render) {
    std::unique_ptr<render::Renderer> renderer;
    render::Image image;
    write_figures(sim, figure_spec(sim), dir, renderer, image, notes);
  }
  const std::string err = summary.write(summary_json(sim.scenario(), metrics, notes));
  if (!err.empty()) notes.push_back("summary.json: " + err);
  if (render) {
    try {
      view::write_run_viewer(dir);
    } catch (const std::exception& e) {
      notes.push_back(std::string("viewer failed: ") + e.what());
    }
  }
  return notes;
}

}  // namespace skein::cosim
