// The OSMesa core-profile context (RAII): the offscreen GL context every Renderer draws in.
#include <GL/osmesa.h>

#include <cstdio>
#include <stdexcept>

#include "render/draw_internal.h"

namespace skein::render {

struct OsMesaContext::Impl {
  OSMesaContext ctx = nullptr;
  std::vector<std::uint8_t> buffer;  // OSMesa's default framebuffer; we draw into FBOs instead
};

OsMesaContext::OsMesaContext(int width_px, int height_px)
    : impl_(std::make_unique<Impl>()), width_px_(width_px), height_px_(height_px) {
  if (width_px < 1 || height_px < 1 || width_px > 16384 || height_px > 16384) {
    throw std::invalid_argument("OsMesaContext: size " + std::to_string(width_px) + "x" +
                                std::to_string(height_px) + " is outside 1..16384");
  }
  // Core profile 3.3: the fixed-function pipeline is gone, which keeps the drawing code honest
  // (and identical to what a GPU context would run).
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_ACCUM_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  impl_->ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!impl_->ctx) {
    throw std::runtime_error(
        "OsMesaContext: OSMesaCreateContextAttribs failed to create an OpenGL 3.3 core-profile "
        "context "
        "(is libosmesa6 from Mesa >= 12 installed, and is LIBGL_ALWAYS_SOFTWARE/GALLIUM_DRIVER "
        "sane?)");
  }
  impl_->buffer.assign(4u * static_cast<size_t>(width_px) * static_cast<size_t>(height_px), 0);
  make_current();
}

OsMesaContext::~OsMesaContext() {
  if (impl_ && impl_->ctx) OSMesaDestroyContext(impl_->ctx);
}

void OsMesaContext::make_current() {
  if (OSMesaGetCurrentContext() == impl_->ctx) return;
  if (!OSMesaMakeCurrent(impl_->ctx, impl_->buffer.data(), GL_UNSIGNED_BYTE, width_px_,
                         height_px_)) {
    throw std::runtime_error("OsMesaContext: OSMesaMakeCurrent failed for " +
                             std::to_string(width_px_) + "x" + std::to_string(height_px_));
  }
}

std::string OsMesaContext::renderer_name() const {
  const auto* s = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return s ? s : "";
}
std::string OsMesaContext::version() const {
  const auto* s = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return s ? s : "";
}

}  // namespace skein::render
