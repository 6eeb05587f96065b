// Video: raw RGB frames into the stdin of an `ffmpeg` child process (libx264, yuv420p MP4).
// The parent end is a UNIX stream socket rather than a pipe so that send(MSG_NOSIGNAL) reports a
// dead encoder as EPIPE instead of killing the whole simulation with SIGPIPE (no process-wide
// signal handling needed, which a library must not touch).
#include "render/video.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace skein::render {
namespace {

namespace fs = std::filesystem;

constexpr std::array<std::string_view, 10> kPresets{"ultrafast", "superfast", "veryfast", "faster",
                                                    "fast",      "medium",    "slow",     "slower",
                                                    "veryslow",  "placebo"};

// Where `name` runs from: itself if it contains a '/', else the first executable match in PATH.
std::string resolve_program(const std::string& name) {
  if (name.empty()) return {};
  if (name.find('/') != std::string::npos)
    return access(name.c_str(), X_OK) == 0 ? name : std::string();
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/local/bin:/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    // an empty PATH entry means the current folder
    const std::string candidate =
        (fs::path(dir.empty() ? std::string(1, '.') : dir) / name).string();
    struct stat st {};
    if (stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
        access(candidate.c_str(), X_OK) == 0) {
      return candidate;
    }
  }
  return {};
}

// Runs a program with arguments, captures its stdout (stderr discarded), returns the exit code
// (-1 if it could not run or was killed).
int run_capture(const std::string& program, const std::vector<std::string>& args,
                std::string* out) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return -1;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(program.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, program.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    return -1;
  }
  char buf[4096];
  ssize_t n;
  while ((n = read(fds[0], buf, sizeof buf)) > 0 || (n < 0 && errno == EINTR)) {
    if (n > 0 && out->size() < (1u << 20)) out->append(buf, static_cast<size_t>(n));
  }
  close(fds[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string fps_text(double fps) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", fps);
  return buf;
}

// Last lines of a log, for error messages.
std::string tail_of(const fs::path& path, size_t max_lines) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) lines.push_back(line);
  }
  std::string out;
  for (size_t i = lines.size() > max_lines ? lines.size() - max_lines : 0; i < lines.size(); ++i) {
    out += "\n    " + lines[i];
  }
  return out;
}

}  // namespace

// --- FrameSchedule
// ---------------------------------------------------------------------------------
FrameSchedule::FrameSchedule(double fps, double dt) : fps_(fps), dt_s_(dt) {
  if (!std::isfinite(fps) || !(fps > 0.0))
    throw std::invalid_argument("FrameSchedule: fps must be > 0, got " + std::to_string(fps));
  if (!std::isfinite(dt) || !(dt > 0.0)) {
    throw std::invalid_argument("FrameSchedule: physics_dt_s must be > 0, got " +
                                std::to_string(dt));
  }
}

bool FrameSchedule::due(std::int64_t step) {
  // frame index whose time k/fps has been reached at this step; the 1e-9 absorbs the rounding of
  // step*dt*fps when the frame period is a whole number of physics steps
  const auto k =
      static_cast<std::int64_t>(std::floor(static_cast<double>(step) * dt_s_ * fps_ + 1e-9));
  if (k < next_frame_) return false;
  next_frame_ = k + 1;
  return true;
}

// --- pre-run checks
// --------------------------------------------------------------------------------
std::string VideoCheck::message() const {
  std::string m;
  auto add = [&m](const char* kind, const std::string& text) {
    if (!m.empty()) m.push_back('\n');
    m.append(kind);
    m.append(text);
  };
  for (const auto& e : errors) add("error: ", e);
  for (const auto& n : notices) add("note: ", n);
  return m;
}

VideoCheck check_video_output(const VideoOptions& o) {
  VideoCheck c;
  auto size_ok = [&](const char* field, int v) {
    if (v < 16 || v > kMaxVideoSizePx || v % 2 != 0) {
      c.errors.push_back(std::string("video.") + field + ": " + std::to_string(v) +
                         " must be even and within 16.." + std::to_string(kMaxVideoSizePx) +
                         " (H.264 with yuv420p needs even sizes)");
    }
  };
  size_ok("width_px", o.width_px);
  size_ok("height_px", o.height_px);
  if (!std::isfinite(o.fps) || !(o.fps > 0.0) || o.fps > 240.0) {
    c.errors.push_back("video.fps: " + std::to_string(o.fps) + " must be in (0, 240]");
  }
  if (o.crf < 0 || o.crf > 51)
    c.errors.push_back("video.crf: " + std::to_string(o.crf) + " must be within 0..51");
  bool preset_ok = false;
  for (auto p : kPresets) preset_ok = preset_ok || p == o.preset;
  if (!preset_ok)
    c.errors.push_back("video.preset: '" + o.preset +
                       "' is not a libx264 preset (ultrafast ... veryslow)");
  if (o.file_name.empty() || o.file_name.find('/') != std::string::npos || o.file_name == "." ||
      o.file_name == "..") {
    c.errors.push_back("video.file_name: '" + o.file_name +
                       "' must be a plain file name inside output_dir");
  } else if (fs::path(o.file_name).extension() != ".mp4") {
    c.errors.push_back("video.file_name: '" + o.file_name + "' must end in .mp4");
  }

  // the output folder: creatable, a folder, writable (proved by creating a file in it)
  if (o.output_dir.empty()) {
    c.errors.push_back("video.output_dir: empty");
  } else {
    std::error_code ec;
    fs::create_directories(o.output_dir, ec);
    if (!fs::is_directory(o.output_dir)) {
      c.errors.push_back("video.output_dir: '" + o.output_dir.string() + "' cannot be created" +
                         (ec ? " (" + ec.message() + ")" : std::string(" (a file is in the way)")));
    } else {
      const fs::path probe = o.output_dir / (".skein_write_probe_" + std::to_string(getpid()));
      const int fd = open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (fd < 0) {
        c.errors.push_back("video.output_dir: '" + o.output_dir.string() + "' is not writable (" +
                           std::strerror(errno) + ")");
      } else {
        close(fd);
        fs::remove(probe, ec);
      }
      const fs::path target = o.output_dir / o.file_name;
      if (fs::exists(target) && access(target.c_str(), W_OK) != 0) {
        c.errors.push_back("video: '" + target.string() + "' exists and is not writable");
      }
    }
  }

  // ffmpeg: found, runs, and has libx264
  c.ffmpeg_resolved = resolve_program(o.ffmpeg_path);
  if (!c.ffmpeg_resolved.empty()) {
    std::string out;
    const int rc = run_capture(c.ffmpeg_resolved, {"-hide_banner", "-version"}, &out);
    if (rc == 0) {
      c.ffmpeg_found = true;
      c.ffmpeg_version = out.substr(0, out.find('\n'));
      std::string enc;
      run_capture(c.ffmpeg_resolved, {"-hide_banner", "-encoders"}, &enc);
      if (enc.find(" libx264 ") == std::string::npos) {
        c.ffmpeg_found = false;
        c.errors.push_back("video.ffmpeg_path: '" + c.ffmpeg_resolved +
                           "' has no libx264 encoder (Debian's ffmpeg has it)");
      }
    }
  }
  if (!c.ffmpeg_found && c.ffmpeg_version.empty()) {
    const bool missing = c.ffmpeg_resolved.empty();
    {
      const std::string why =
          missing ? "ffmpeg not found ('" + o.ffmpeg_path + "' is not an executable" +
                        (o.ffmpeg_path.find('/') == std::string::npos ? " in PATH" : "") + ")"
                  : "ffmpeg '" + c.ffmpeg_resolved + "' does not run (-version failed)";
      if (o.png_fallback) {
        c.notices.push_back(why + ": PNG frames will be written to '" +
                            (o.output_dir / "frames").string() +
                            "' instead of an MP4 (Debian: apt-get install ffmpeg)");
      } else {
        c.errors.push_back("video.ffmpeg_path: " + why + " (Debian: apt-get install ffmpeg)");
      }
    }
  }
  return c;
}

std::string_view to_string(VideoStatus s) {
  switch (s) {
    case VideoStatus::ok:
      return "ok";
    case VideoStatus::wrong_frame_size:
      return "wrong_frame_size";
    case VideoStatus::encoder_died:
      return "encoder_died";
    case VideoStatus::write_failed:
      return "write_failed";
    case VideoStatus::closed:
      return "closed";
  }
  return "ok";
}

// --- the writer
// --------------------------------------------------------------------------------------
struct VideoWriter::Impl {
  VideoOptions options;
  bool mp4 = false;
  std::string notice;
  pid_t pid = -1;
  int fd = -1;  // our end of ffmpeg's stdin
  std::int64_t frames = 0;
  VideoStatus status = VideoStatus::ok;
  bool closed = false;
  fs::path log_path, video_path, frames_dir;

  void start_ffmpeg(const std::string& program) {
    int sv[2];
    if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) {
      throw std::runtime_error(std::string("VideoWriter: socketpair failed: ") +
                               std::strerror(errno));
    }
    // a larger buffer lets ffmpeg encode while we render the next frame
    const int size = 4 << 20;
    setsockopt(sv[0], SOL_SOCKET, SO_SNDBUF, &size, sizeof size);
    const std::string W = std::to_string(options.width_px), H = std::to_string(options.height_px);
    std::vector<std::string> args{program,
                                  "-hide_banner",
                                  "-loglevel",
                                  "info",
                                  "-y",
                                  "-f",
                                  "rawvideo",
                                  "-pix_fmt",
                                  "rgb24",
                                  "-s",
                                  W + "x" + H,
                                  "-r",
                                  fps_text(options.fps),
                                  "-i",
                                  "-",
                                  "-an",
                                  "-c:v",
                                  "libx264",
                                  "-preset",
                                  options.preset,
                                  "-crf",
                                  std::to_string(options.crf),
                                  "-pix_fmt",
                                  "yuv420p",
                                  "-movflags",
                                  "+faststart",
                                  video_path.string()};
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, sv[1], 0);
    posix_spawn_file_actions_addopen(&fa, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = posix_spawn(&pid, program.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    ::close(sv[1]);
    if (rc != 0) {
      ::close(sv[0]);
      pid = -1;
      throw std::runtime_error("VideoWriter: could not start '" + program +
                               "': " + std::strerror(rc));
    }
    fd = sv[0];
  }

  bool send_all(const std::uint8_t* data, size_t n) {
    while (n > 0) {
      const ssize_t k = send(fd, data, n, MSG_NOSIGNAL);
      if (k < 0) {
        if (errno == EINTR) continue;
        return false;
      }
      data += k;
      n -= static_cast<size_t>(k);
    }
    return true;
  }
};

VideoWriter::VideoWriter(const VideoOptions& options) : impl_(std::make_unique<Impl>()) {
  const VideoCheck check = check_video_output(options);
  if (!check.ok()) throw std::invalid_argument("VideoWriter: " + check.message());
  impl_->options = options;
  impl_->log_path = options.output_dir / "ffmpeg.log";
  impl_->video_path = options.output_dir / options.file_name;
  impl_->frames_dir = options.output_dir / "frames";
  if (check.ffmpeg_found) {
    std::error_code ec;
    fs::remove(impl_->log_path, ec);
    impl_->start_ffmpeg(check.ffmpeg_resolved);
    impl_->mp4 = true;
  } else {
    impl_->notice =
        check.notices.empty() ? "ffmpeg not available: writing PNG frames" : check.notices.front();
    fs::create_directories(impl_->frames_dir);
  }
}

VideoWriter::~VideoWriter() {
  if (impl_ && !impl_->closed) close();
}

VideoStatus VideoWriter::write(const Image& frame) {
  Impl& m = *impl_;
  if (m.closed) return VideoStatus::closed;
  if (m.status != VideoStatus::ok) return m.status;
  if (frame.width_px != m.options.width_px || frame.height_px != m.options.height_px ||
      frame.rgb.size() !=
          3u * static_cast<size_t>(frame.width_px) * static_cast<size_t>(frame.height_px)) {
    return m.status = VideoStatus::wrong_frame_size;
  }
  if (m.mp4) {
    if (!m.send_all(frame.rgb.data(), frame.rgb.size()))
      return m.status = VideoStatus::encoder_died;
  } else {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06lld.png", static_cast<long long>(m.frames));
    try {
      write_png(frame, m.frames_dir / name);
    } catch (const std::exception&) {
      return m.status = VideoStatus::write_failed;
    }
  }
  ++m.frames;
  return VideoStatus::ok;
}

VideoResult VideoWriter::close() {
  Impl& m = *impl_;
  VideoResult r;
  r.mp4 = m.mp4;
  r.frames_written = m.frames;
  if (m.closed) {
    r.message = "already closed";
    return r;
  }
  m.closed = true;
  if (m.mp4) {
    r.path = m.video_path;
    if (m.fd >= 0) {
      ::close(m.fd);
      m.fd = -1;
    }
    int status = 0;
    while (m.pid > 0 && waitpid(m.pid, &status, 0) < 0 && errno == EINTR) {
    }
    r.ffmpeg_exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.ok = r.ffmpeg_exit_status == 0 && m.status == VideoStatus::ok;
    if (r.ok) {
      r.message = std::to_string(m.frames) + " frames encoded to '" + m.video_path.string() + "'";
    } else {
      r.message = "ffmpeg failed (exit status " + std::to_string(r.ffmpeg_exit_status) +
                  ", writer status " + std::string(to_string(m.status)) + "); see '" +
                  m.log_path.string() + "':" + tail_of(m.log_path, 4);
    }
  } else {
    r.path = m.frames_dir;
    r.ok = m.status == VideoStatus::ok;
    r.message = m.notice + " (" + std::to_string(m.frames) + " frames" +
                (r.ok ? "" : ", stopped: " + std::string(to_string(m.status))) + ")";
  }
  return r;
}

bool VideoWriter::writing_mp4() const { return impl_->mp4; }
const std::string& VideoWriter::notice() const { return impl_->notice; }

}  // namespace skein::render
