// Video output: frames at a fixed rate, encoded to H.264 MP4 by piping raw RGB frames to the
// `ffmpeg` program (never linked: Debian's libavcodec is GPL, a separate program keeps Skein's
// licence free of it). If ffmpeg is missing, frames are written as numbered PNGs instead and the
// caller is told so. check_video_output() answers every "will this work?" question BEFORE a run:
// a run must not find out after an hour of physics that the path is read-only.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "render/renderer.h"

namespace skein::render {

// Frame scheduling with integer tick counting (no floating-point drift): with physics step
// dt and frame rate f, frame k is due at the first physics step n with n*dt >= k/f.
class FrameSchedule {
 public:
  // Throws std::invalid_argument if fps or physics_dt_s is not finite and > 0.
  FrameSchedule(double fps, double physics_dt_s);
  // True if a frame is due at physics step `step` (0, 1, 2, ...); call once per step in order.
  bool due(std::int64_t step);
  std::int64_t frames_due() const { return next_frame_; }
  double fps() const { return fps_; }

 private:
  double fps_;
  double dt_s_;
  std::int64_t next_frame_ = 0;
};

struct VideoOptions {
  std::filesystem::path output_dir;     // created if missing; holds the video, ffmpeg.log, frames/
  std::string file_name = "video.mp4";  // inside output_dir
  int width_px = 1280;                  // even, 16..kMaxVideoSizePx
  int height_px = 720;
  double fps = 30.0;                   // (0, 240]
  std::string ffmpeg_path = "ffmpeg";  // a program name looked up in PATH, or a path
  std::string preset = "veryfast";     // libx264 preset: speed against file size
  int crf = 20;                        // libx264 quality, 0..51 (lower is better)
  bool png_fallback = true;            // no ffmpeg: write frames/frame_000000.png ... instead
};

inline constexpr int kMaxVideoSizePx = 8192;  // H.264 level 6.2 tops out near 8192x4320

struct VideoCheck {
  std::vector<std::string> errors;   // each one stops the run before it starts
  std::vector<std::string> notices;  // e.g. "ffmpeg not found ...: PNG frames will be written"
  bool ffmpeg_found = false;
  std::string ffmpeg_resolved;  // absolute path of the ffmpeg program, if found
  std::string ffmpeg_version;   // first line of `ffmpeg -version`, if found
  bool ok() const { return errors.empty(); }
  std::string message() const;  // errors and notices joined, one per line
};

// Checks, without starting a run: the size (even, 16..kMaxVideoSizePx), fps, crf, the output
// folder (creatable and writable: a probe file is created and removed), the file name, and
// whether ffmpeg runs and has libx264. A missing ffmpeg is an error when png_fallback is false,
// else a notice. Never throws.
VideoCheck check_video_output(const VideoOptions& options);

enum class VideoStatus : std::uint8_t { ok, wrong_frame_size, encoder_died, write_failed, closed };
std::string_view to_string(VideoStatus status);

struct VideoResult {
  bool ok = false;
  bool mp4 = false;            // true: an MP4 was written; false: PNG frames (or nothing)
  std::filesystem::path path;  // the MP4 file, or the frames/ folder
  std::int64_t frames_written = 0;
  int ffmpeg_exit_status = -1;  // exit code of ffmpeg, -1 if it did not run
  std::string message;          // what happened, for the user (mentions ffmpeg.log on failure)
};

// Writes frames. The constructor runs check_video_output() and throws std::invalid_argument with
// its message if it fails (so call check_video_output() yourself first to report nicely), or
// std::runtime_error if ffmpeg cannot be started; after
// that nothing throws: write() returns a status, close() a result.
// ffmpeg's stderr goes to <output_dir>/ffmpeg.log, never to the terminal.
class VideoWriter {
 public:
  explicit VideoWriter(const VideoOptions& options);
  ~VideoWriter();  // closes if still open (result discarded)
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Appends one frame (must be width_px x height_px). After a failure every later write
  // returns the same status and close() reports it.
  VideoStatus write(const Image& frame);
  // Finishes the file: closes the pipe, waits for ffmpeg and checks its exit status.
  VideoResult close();
  bool writing_mp4() const;           // false when falling back to PNG frames
  const std::string& notice() const;  // non-empty when falling back (why, and where the PNGs go)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skein::render
