// The public Renderer: checks its options (naming the field and value), owns the GL state
// (Renderer::Impl, gl_backend.cc), and draws a snapshot without ever throwing inside a run.
// What a frame shows is decided in scene_layout.cc; cameras in camera.cc.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "render/draw_internal.h"

namespace skein::render {

namespace {
RendererOptions checked(const RendererOptions& o) {
  auto bad = [](const std::string& field, const std::string& value, const std::string& why) {
    throw std::invalid_argument("RendererOptions." + field + ": " + value + " " + why);
  };
  if (o.width_px < 16 || o.width_px > 8192 || o.width_px % 2 != 0) {
    bad("width_px", std::to_string(o.width_px), "must be even and within 16..8192");
  }
  if (o.height_px < 16 || o.height_px > 8192 || o.height_px % 2 != 0) {
    bad("height_px", std::to_string(o.height_px), "must be even and within 16..8192");
  }
  if (o.msaa_samples != 1 && o.msaa_samples != 2 && o.msaa_samples != 4 && o.msaa_samples != 8) {
    bad("msaa_samples", std::to_string(o.msaa_samples), "must be 1, 2, 4 or 8");
  }
  if (!(o.grid_spacing_m >= 0.0) || !std::isfinite(o.grid_spacing_m)) {
    bad("grid_spacing_m", std::to_string(o.grid_spacing_m), "must be >= 0 (0: automatic)");
  }
  if (!(o.text_scale > 0.0) || o.text_scale > 10.0)
    bad("text_scale", std::to_string(o.text_scale), "must be in (0, 10]");
  return o;
}
}  // namespace

Renderer::Renderer(const RendererOptions& options)
    : impl_(std::make_unique<Impl>(checked(options))) {
  GLint max_samples = 0;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  if (impl_->options.msaa_samples > max_samples)
    impl_->options.msaa_samples = std::max(1, max_samples);
}

Renderer::~Renderer() = default;

RenderStats Renderer::render(const SceneSnapshot& snapshot, const CameraSpec& camera,
                             Image* image) {
  RenderStats stats;
  try {
    impl_->draw_scene(snapshot, camera, &stats);
    impl_->finish(image);
  } catch (const std::exception& e) {
    // make_current failing mid-run, or allocation failure: report, do not throw in the loop
    ++stats.items_skipped;
    stats.first_problem = std::string("render failed: ") + e.what();
  }
  return stats;
}

const CameraProjection& Renderer::last_projection() const { return impl_->last; }
const RendererOptions& Renderer::options() const { return impl_->options; }
OsMesaContext& Renderer::context() { return impl_->context; }

}  // namespace skein::render
