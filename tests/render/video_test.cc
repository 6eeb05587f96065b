// Video: an MP4 that ffprobe reads back with the expected frame count, size and codec; the
// pre-run checks refuse what would fail later; the PNG fallback; the exit status is checked.
#include "render/video.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <string>

#include "render/example_scene.h"
#include "render/renderer.h"
#include "tests/render/render_support.h"

namespace skein::render {
namespace {

namespace fs = std::filesystem;

std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[512];
  while (fgets(buf, sizeof buf, p)) out += buf;
  pclose(p);
  return out;
}

// key=value lines from ffprobe
std::map<std::string, std::string> probe(const fs::path& file) {
  const std::string out =
      run("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
          "stream=codec_name,width,height,nb_read_frames,pix_fmt -of default=nw=1 '" +
          file.string() + "' 2>&1");
  std::map<std::string, std::string> kv;
  size_t start = 0;
  while (start < out.size()) {
    const size_t end = out.find('\n', start);
    const std::string line =
        out.substr(start, end == std::string::npos ? std::string::npos : end - start);
    const size_t eq = line.find('=');
    if (eq != std::string::npos) kv[line.substr(0, eq)] = line.substr(eq + 1);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return kv;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = testing::output_dir() / name;
  fs::remove_all(d);
  return d;
}

TEST(Video, ShortSequenceIsAnH264Mp4ThatFfprobeCounts) {
  RendererOptions ro;
  ro.width_px = 320;
  ro.height_px = 240;
  Renderer renderer(ro);
  VideoOptions vo;
  vo.output_dir = fresh_dir("video_short");
  vo.file_name = "run.mp4";
  vo.width_px = 320;
  vo.height_px = 240;
  vo.fps = 10;
  const VideoCheck check = check_video_output(vo);
  ASSERT_TRUE(check.ok()) << check.message();
  ASSERT_TRUE(check.ffmpeg_found) << check.message();
  EXPECT_NE(check.ffmpeg_version.find("ffmpeg version"), std::string::npos) << check.ffmpeg_version;

  const ExampleScene scene = example_formation_split(23);
  VideoWriter writer(vo);
  EXPECT_TRUE(writer.writing_mp4());
  Image frame;
  for (int k = 0; k < 23; ++k) {
    renderer.render(example_snapshot(scene, k), CameraSpec{}, &frame);
    ASSERT_EQ(writer.write(frame), VideoStatus::ok) << k;
  }
  const VideoResult r = writer.close();
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(r.mp4);
  EXPECT_EQ(r.frames_written, 23);
  EXPECT_EQ(r.ffmpeg_exit_status, 0);
  EXPECT_EQ(r.path, vo.output_dir / "run.mp4");
  const auto kv = probe(r.path);
  EXPECT_EQ(kv.count("codec_name") ? kv.at("codec_name") : "", "h264");
  EXPECT_EQ(kv.count("width") ? kv.at("width") : "", "320");
  EXPECT_EQ(kv.count("height") ? kv.at("height") : "", "240");
  EXPECT_EQ(kv.count("nb_read_frames") ? kv.at("nb_read_frames") : "", "23");
  EXPECT_EQ(kv.count("pix_fmt") ? kv.at("pix_fmt") : "", "yuv420p");
  // ffmpeg's chatter went to the log in the output folder, not the terminal
  EXPECT_TRUE(fs::exists(vo.output_dir / "ffmpeg.log"));
  EXPECT_GT(fs::file_size(vo.output_dir / "ffmpeg.log"), 0u);
  // after close() nothing more is written
  EXPECT_EQ(writer.write(frame), VideoStatus::closed);
}

TEST(Video, WrongFrameSizeIsAStatusNotACrash) {
  VideoOptions vo;
  vo.output_dir = fresh_dir("video_wrong_size");
  vo.width_px = 64;
  vo.height_px = 48;
  VideoWriter writer(vo);
  Image small{32, 32, std::vector<std::uint8_t>(32 * 32 * 3, 0)};
  EXPECT_EQ(writer.write(small), VideoStatus::wrong_frame_size);
  Image right{64, 48, std::vector<std::uint8_t>(64 * 48 * 3, 0)};
  EXPECT_EQ(writer.write(right), VideoStatus::wrong_frame_size);  // sticky
  const VideoResult r = writer.close();
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("wrong_frame_size"), std::string::npos) << r.message;
}

TEST(VideoCheck, MissingFfmpegIsAnErrorWithoutFallbackAndANoticeWithIt) {
  VideoOptions vo;
  vo.output_dir = fresh_dir("video_no_ffmpeg");
  vo.width_px = 64;
  vo.height_px = 48;
  vo.ffmpeg_path = "/nonexistent/bin/ffmpeg";
  vo.png_fallback = false;
  VideoCheck c = check_video_output(vo);
  EXPECT_FALSE(c.ok());
  EXPECT_FALSE(c.ffmpeg_found);
  EXPECT_NE(c.message().find("/nonexistent/bin/ffmpeg"), std::string::npos) << c.message();
  EXPECT_THROW(VideoWriter{vo}, std::invalid_argument);

  vo.ffmpeg_path = "skein-no-such-ffmpeg";  // looked up in PATH
  c = check_video_output(vo);
  EXPECT_FALSE(c.ok());
  EXPECT_NE(c.message().find("in PATH"), std::string::npos) << c.message();

  // with the fallback: a notice, then numbered PNG frames
  vo.png_fallback = true;
  c = check_video_output(vo);
  EXPECT_TRUE(c.ok()) << c.message();
  ASSERT_EQ(c.notices.size(), 1u);
  EXPECT_NE(c.notices[0].find("PNG frames"), std::string::npos);
  VideoWriter writer(vo);
  EXPECT_FALSE(writer.writing_mp4());
  EXPECT_NE(writer.notice().find("PNG frames"), std::string::npos);
  Image f{64, 48, std::vector<std::uint8_t>(64 * 48 * 3, 200)};
  for (int k = 0; k < 3; ++k) EXPECT_EQ(writer.write(f), VideoStatus::ok);
  const VideoResult r = writer.close();
  EXPECT_TRUE(r.ok) << r.message;
  EXPECT_FALSE(r.mp4);
  EXPECT_EQ(r.frames_written, 3);
  EXPECT_TRUE(fs::exists(vo.output_dir / "frames" / "frame_000002.png"));
  const Image back = read_png(vo.output_dir / "frames" / "frame_000000.png");
  EXPECT_EQ(back.rgb, f.rgb);
}

TEST(VideoCheck, UnwritableOutputPathIsRejectedBeforeTheRun) {
  const fs::path base = fresh_dir("video_unwritable");
  fs::create_directories(base);
  std::ofstream(base / "a_file") << "in the way";
  VideoOptions vo;
  vo.width_px = 64;
  vo.height_px = 48;
  vo.output_dir = base / "a_file" / "videos";  // a file where a folder must be
  VideoCheck c = check_video_output(vo);
  EXPECT_FALSE(c.ok());
  EXPECT_NE(c.message().find("video.output_dir"), std::string::npos) << c.message();
  vo.output_dir = "/proc/skein_cannot_be_here";  // not creatable even by root
  c = check_video_output(vo);
  EXPECT_FALSE(c.ok());
  EXPECT_NE(c.message().find("/proc/skein_cannot_be_here"), std::string::npos) << c.message();
  EXPECT_THROW(VideoWriter{vo}, std::invalid_argument);
}

TEST(VideoCheck, OddOrHugeSizesAndBadSettingsAreRejected) {
  VideoOptions vo;
  vo.output_dir = fresh_dir("video_sizes");
  vo.width_px = 321;
  vo.height_px = 240;
  VideoCheck c = check_video_output(vo);
  EXPECT_FALSE(c.ok());
  EXPECT_NE(c.message().find("video.width_px: 321 must be even"), std::string::npos) << c.message();
  vo.width_px = 16384;
  vo.height_px = 16384;
  c = check_video_output(vo);
  EXPECT_EQ(c.errors.size(), 2u) << c.message();
  vo.width_px = 320;
  vo.height_px = 240;
  vo.fps = 0;
  vo.crf = 60;
  vo.preset = "warp";
  vo.file_name = "run.avi";
  c = check_video_output(vo);
  EXPECT_EQ(c.errors.size(), 4u) << c.message();
  vo.fps = 30;
  vo.crf = 20;
  vo.preset = "veryfast";
  vo.file_name = "run.mp4";
  EXPECT_TRUE(check_video_output(vo).ok());
}

TEST(Video, EncoderFailureIsReportedWithItsExitStatusAndLog) {
  // a fake ffmpeg that passes the pre-run checks, then fails like a broken encoder would
  const fs::path dir = fresh_dir("video_fake_ffmpeg");
  fs::create_directories(dir);
  const fs::path fake = dir / "fake-ffmpeg";
  std::ofstream(fake) << "#!/bin/sh\n"
                         "case \"$*\" in *-version*) echo 'ffmpeg version fake'; exit 0;;\n"
                         "  *-encoders*) echo ' V....D libx264 fake'; exit 0;; esac\n"
                         "echo 'fake encoder: broken on purpose' >&2; exit 3\n";
  fs::permissions(fake, fs::perms::owner_all);
  VideoOptions vo;
  vo.output_dir = dir / "out";
  vo.width_px = 64;
  vo.height_px = 48;
  vo.ffmpeg_path = fake.string();
  VideoWriter writer(vo);
  ASSERT_TRUE(writer.writing_mp4());
  Image f{64, 48, std::vector<std::uint8_t>(64 * 48 * 3, 0)};
  VideoStatus st = VideoStatus::ok;
  for (int k = 0; k < 200 && st == VideoStatus::ok; ++k)
    st = writer.write(f);  // no SIGPIPE, a status
  const VideoResult r = writer.close();
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.ffmpeg_exit_status, 3);
  EXPECT_NE(r.message.find("ffmpeg.log"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("broken on purpose"), std::string::npos) << r.message;
}

TEST(FrameSchedule, CountsFramesWithoutDrift) {
  // 30 fps over 10 s with a 1 ms step: frames at 0, 1/30, ..., 10 s = 301 frames
  FrameSchedule a(30.0, 0.001);
  int n = 0;
  for (std::int64_t step = 0; step <= 10000; ++step) n += a.due(step);
  EXPECT_EQ(n, 301);
  // a frame period of exactly 10 steps whose dt is not exact in binary
  FrameSchedule b(30.0, 1.0 / 300.0);
  std::vector<std::int64_t> steps;
  for (std::int64_t step = 0; step <= 3000; ++step) {
    if (b.due(step)) steps.push_back(step);
  }
  ASSERT_EQ(steps.size(), 301u);
  for (size_t i = 0; i < steps.size(); ++i) EXPECT_EQ(steps[i], static_cast<std::int64_t>(10 * i));
  EXPECT_THROW(FrameSchedule(0.0, 0.001), std::invalid_argument);
  EXPECT_THROW(FrameSchedule(30.0, -1.0), std::invalid_argument);
}

}  // namespace
}  // namespace skein::render
