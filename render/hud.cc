// The heads-up display: the legend of vehicle colours (top right) and the heads-up line (time,
// scenario, scheme, collisions so far) across the top band. Screen-space only: it goes into the
// overlay batch after everything in the world, so it is always on top.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "render/draw_internal.h"

namespace skein::render {

using detail::HAlign;
using detail::Px;
using detail::VAlign;

void Renderer::Impl::draw_legend(const SceneSnapshot& s, detail::Overlay* overlay, double text_px,
                                 double hud_band_px) {
  if (s.vehicles.empty()) return;
  const double W = options.width_px;
  // a large fleet lists its first vehicles and how many more there are
  const size_t max_rows = 12;
  const size_t shown = s.vehicles.size() > max_rows ? max_rows - 1 : s.vehicles.size();
  const std::string more = "+ " + std::to_string(s.vehicles.size() - shown) + " more";
  double wmax = s.vehicles.size() > shown ? text_width(more, text_px) : 0.0;
  for (size_t i = 0; i < shown; ++i) {
    wmax = std::max(
        wmax, text_width(s.vehicles[i].name.empty() ? "vehicle" : s.vehicles[i].name, text_px));
  }
  const double row = std::round(1.45 * text_px), pad = 8.0, swatch = 22.0;
  const size_t rows = shown + (s.vehicles.size() > shown ? 1 : 0);
  const double bw = pad * 3 + swatch + wmax, bh = pad * 2 + row * rows;
  const double x0 = W - bw - 10.0, y0 = hud_band_px + 8.0;
  overlay->quad_px(x0 - 1, y0 - 1, x0 + bw + 1, y0 + bh + 1, -1.0, Rgba{0.6f, 0.6f, 0.6f, 1.0f});
  overlay->quad_px(x0, y0, x0 + bw, y0 + bh, -1.0, Rgba{1.0f, 1.0f, 1.0f, 0.92f});
  if (s.vehicles.size() > shown) {
    text(overlay, x0 + 2 * pad + swatch, y0 + pad + row * (shown + 0.5), more, text_px,
         Rgba{0.3f, 0.3f, 0.3f, 1.0f}, HAlign::left, VAlign::middle);
  }
  for (size_t i = 0; i < shown; ++i) {
    const double yc = y0 + pad + row * (i + 0.5);
    overlay->segment(Px(x0 + pad, yc, -1), Px(x0 + pad + swatch, yc, -1), 3.0, s.vehicles[i].color);
    overlay->disc(Px(x0 + pad + 0.5 * swatch, yc, -1), 4.0, s.vehicles[i].color);
    text(overlay, x0 + 2 * pad + swatch, yc,
         s.vehicles[i].name.empty() ? "vehicle" : s.vehicles[i].name, text_px,
         Rgba{0.1f, 0.1f, 0.1f, 1.0f}, HAlign::left, VAlign::middle);
  }
}

void Renderer::Impl::draw_heads_up(const HeadsUp& h, detail::Overlay* overlay, double text_px,
                                   double hud_band_px) {
  if (!h.visible) return;
  const double W = options.width_px;
  char tbuf[64];
  std::snprintf(tbuf, sizeof tbuf, "t = %.2f s", std::isfinite(h.time_s) ? h.time_s : 0.0);
  std::vector<std::pair<std::string, Rgba>> parts;
  const Rgba ink{0.08f, 0.08f, 0.08f, 1.0f};
  parts.emplace_back(tbuf, ink);
  if (!h.scenario.empty()) parts.emplace_back(h.scenario, ink);
  if (!h.scheme.empty()) parts.emplace_back(h.scheme, ink);
  parts.emplace_back("collisions: " + std::to_string(h.collisions),
                     h.collisions > 0 ? Rgba{0.8f, 0.05f, 0.05f, 1.0f} : ink);
  if (!h.extra.empty()) parts.emplace_back(h.extra, ink);
  overlay->quad_px(0, 0, W, hud_band_px, -1.0, Rgba{0.95f, 0.95f, 0.95f, 0.94f});
  overlay->quad_px(0, hud_band_px - 1, W, hud_band_px, -1.0, Rgba{0.7f, 0.7f, 0.7f, 1.0f});
  double x = 12.0;
  for (size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) {
      overlay->quad_px(x + 10, 0.28 * hud_band_px, x + 11, 0.72 * hud_band_px, -1.0,
                       Rgba{0.6f, 0.6f, 0.6f, 1.0f});
      x += 22.0;
    }
    text(overlay, x, 0.5 * hud_band_px, parts[i].first, text_px, parts[i].second, HAlign::left,
         VAlign::middle);
    x += text_width(parts[i].first, text_px);
  }
}

}  // namespace skein::render
