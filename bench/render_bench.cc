// Rendering throughput at 1280x720 on a scene like the paper's Case 2 (5 vehicles, 4 obstacles,
// trails, grid, HUD, labels, legend): render + read back, and render + read back + H.264 encode
// through the ffmpeg pipe, frames per second. Target: >= 60 frames/s for the whole pipeline.
//
//   build-render/bench/bench_render --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
//
// Video frames go to $SKEIN_BENCH_OUT (default: <tmp>/skein_render_bench).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>

#include "render/example_scene.h"
#include "render/renderer.h"
#include "render/video.h"

namespace {

using namespace skein::render;

constexpr int kFrames = 150;  // per encoded video: 5 s at 30 fps

std::filesystem::path out_dir() {
  const char* env = std::getenv("SKEIN_BENCH_OUT");
  return env && *env ? std::filesystem::path(env)
                     : std::filesystem::temp_directory_path() / "skein_render_bench";
}

// CPU seconds used so far by this process (all threads, llvmpipe's included) or by its
// waited-for children (ffmpeg): unlike wall time, this does not depend on what else the
// shared machine is running.
double cpu_s(int who) {
  rusage u{};
  getrusage(who, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

RendererOptions options(int msaa) {
  RendererOptions o;
  o.width_px = 1280;
  o.height_px = 720;
  o.msaa_samples = msaa;
  return o;
}

// args: camera (0 top_down, 1 perspective, 2 chase), msaa samples
void BM_RenderReadback(benchmark::State& state) {
  Renderer renderer(options(static_cast<int>(state.range(1))));
  const ExampleScene scene = example_formation_split(kFrames);
  CameraSpec cam;
  cam.mode = static_cast<CameraMode>(state.range(0));
  Image frame;
  int k = 0;
  const double c0 = cpu_s(RUSAGE_SELF);
  for (auto _ : state) {
    renderer.render(example_snapshot(scene, k), cam, &frame);
    benchmark::DoNotOptimize(frame.rgb.data());
    k = (k + 1) % kFrames;
  }
  state.counters["fps"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["render_cpu_ms"] =
      1e3 * (cpu_s(RUSAGE_SELF) - c0) / static_cast<double>(state.iterations());
  state.SetLabel(std::string(to_string(cam.mode)) + " msaa" + std::to_string(state.range(1)));
}
BENCHMARK(BM_RenderReadback)
    ->Args({0, 1})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Args({0, 4})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// One iteration = a whole 150-frame MP4: open the writer (pre-run checks, start ffmpeg), render,
// read back, pipe to ffmpeg, close (waits for the encoder to finish). args: camera, msaa samples,
// preset (0 veryfast, 1 ultrafast)
void BM_RenderEncodeVideo(benchmark::State& state) {
  Renderer renderer(options(static_cast<int>(state.range(1))));
  const ExampleScene scene = example_formation_split(kFrames);
  CameraSpec cam;
  cam.mode = static_cast<CameraMode>(state.range(0));
  VideoOptions vo;
  vo.output_dir = out_dir();
  vo.width_px = 1280;
  vo.height_px = 720;
  vo.fps = 30;
  vo.preset = state.range(2) == 0 ? "veryfast" : "ultrafast";
  vo.file_name = "bench_" + std::string(to_string(cam.mode)) + "_" + vo.preset + ".mp4";
  const VideoCheck check = check_video_output(vo);
  if (!check.ok() || !check.ffmpeg_found) {
    state.SkipWithError(("video output unavailable: " + check.message()).c_str());
    return;
  }
  Image frame;
  const double self0 = cpu_s(RUSAGE_SELF), child0 = cpu_s(RUSAGE_CHILDREN);
  double loop_s = 0.0;
  for (auto _ : state) {
    VideoWriter writer(vo);
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < kFrames; ++k) {
      renderer.render(example_snapshot(scene, k), cam, &frame);
      if (writer.write(frame) != VideoStatus::ok) {
        state.SkipWithError("ffmpeg stopped accepting frames");
        break;
      }
    }
    loop_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const VideoResult r = writer.close();
    if (!r.ok) state.SkipWithError(r.message.c_str());
  }
  const double frames = static_cast<double>(state.iterations()) * kFrames;
  // fps: the whole video, opening (pre-run checks, ffmpeg start) and closing (x264 flushing its
  // lookahead) included; stream_fps: the frame loop alone, what a long run sees
  state.counters["fps"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
  state.counters["stream_fps"] = frames / loop_s;
  // per frame: our process (render + read back + send), and ffmpeg (decode raw + x264 encode)
  state.counters["render_cpu_ms"] = 1e3 * (cpu_s(RUSAGE_SELF) - self0) / frames;
  state.counters["ffmpeg_cpu_ms"] = 1e3 * (cpu_s(RUSAGE_CHILDREN) - child0) / frames;
  state.SetLabel(std::string(to_string(cam.mode)) + " msaa" + std::to_string(state.range(1)) + " " +
                 vo.preset);
}
BENCHMARK(BM_RenderEncodeVideo)
    ->Args({0, 1, 0})
    ->Args({0, 1, 1})
    ->Args({1, 1, 0})
    ->Args({0, 4, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
