// Screen-space geometry built on the CPU: the core profile has no wide lines, so every line,
// dash, marker and glyph becomes triangles in pixel space (with the NDC depth of its ends, so
// that lines in the 3D views are still hidden behind obstacles).
#include <algorithm>
#include <cmath>
#include <numbers>

#include "render/draw_internal.h"

namespace skein::render::detail {
namespace {

constexpr double kPi = std::numbers::pi;

// On/off lengths in units of the line width (at least 1.5 px) for each style.
std::vector<double> dash_pattern(LineStyle style, double width_px) {
  const double b = std::max(width_px, 1.5);
  switch (style) {
    case LineStyle::dashed:
      return {5.0 * b, 3.0 * b};
    case LineStyle::dotted:
      return {1.0 * b, 1.8 * b};
    case LineStyle::dash_dot:
      return {5.0 * b, 2.2 * b, 1.0 * b, 2.2 * b};
    case LineStyle::solid:
      break;
  }
  return {};
}

int circle_segments(double radius_px) {
  return std::clamp(static_cast<int>(std::ceil(radius_px * 1.5)), 10, 96);
}

}  // namespace

void Overlay::reset(int width_px, int height_px) {
  width_px_ = std::max(width_px, 1);
  height_px_ = std::max(height_px, 1);
  vertices.clear();
}

OverlayVertex Overlay::vertex(const Px& p, const Rgba& c, double u, double v) const {
  return OverlayVertex{static_cast<float>(2.0 * p.x() / width_px_ - 1.0),
                       static_cast<float>(1.0 - 2.0 * p.y() / height_px_),
                       static_cast<float>(p.z()),
                       c.r,
                       c.g,
                       c.b,
                       c.a,
                       static_cast<float>(u),
                       static_cast<float>(v)};
}

void Overlay::triangle(const Px& a, const Px& b, const Px& c, const Rgba& color) {
  vertices.push_back(vertex(a, color));
  vertices.push_back(vertex(b, color));
  vertices.push_back(vertex(c, color));
}

void Overlay::quad_px(double x0, double y0, double x1, double y1, double z, const Rgba& color) {
  const Px a(x0, y0, z), b(x1, y0, z), c(x1, y1, z), d(x0, y1, z);
  triangle(a, b, c, color);
  triangle(a, c, d, color);
}

void Overlay::segment(const Px& a, const Px& b, double width_px, const Rgba& color) {
  const Eigen::Vector2d d = (b - a).head<2>();
  const double len = d.norm();
  if (!(len > 1e-9)) return;
  const Eigen::Vector2d unit_n = Eigen::Vector2d(-d.y(), d.x()) / len;
  if (!feather) {
    const Px n(unit_n.x() * 0.5 * width_px, unit_n.y() * 0.5 * width_px, 0.0);
    triangle(a + n, b + n, b - n, color);
    triangle(a + n, b - n, a - n, color);
    return;
  }
  // without multisampling: a solid core and a 1 px fringe fading to transparent on each side,
  // so that lines are antialiased at the cost of a few triangles (thin lines fade instead)
  const double core = std::max(0.5 * width_px - 0.5, 0.0), outer = core + 1.0;
  Rgba c = color;
  if (width_px < 1.0) c.a *= static_cast<float>(width_px);
  Rgba clear = c;
  clear.a = 0.0f;
  const Px nc(unit_n.x() * core, unit_n.y() * core, 0.0),
      no(unit_n.x() * outer, unit_n.y() * outer, 0.0);
  if (core > 0.0) {
    triangle(a + nc, b + nc, b - nc, c);
    triangle(a + nc, b - nc, a - nc, c);
  }
  for (double side : {1.0, -1.0}) {
    const Px ic = nc * side, oc = no * side;
    vertices.push_back(vertex(a + ic, c));
    vertices.push_back(vertex(b + ic, c));
    vertices.push_back(vertex(b + oc, clear));
    vertices.push_back(vertex(a + ic, c));
    vertices.push_back(vertex(b + oc, clear));
    vertices.push_back(vertex(a + oc, clear));
  }
}

void Overlay::polyline(const std::vector<Px>& points, double width_px, const Rgba& color,
                       LineStyle style) {
  if (points.size() < 2) return;
  const std::vector<double> pattern = dash_pattern(style, width_px);
  if (pattern.empty()) {
    // points closer than a pixel to the last kept one add triangles but nothing visible: a trail
    // of thousands of samples costs what its length on screen costs
    std::vector<Px> kept;
    kept.reserve(points.size());
    kept.push_back(points.front());
    for (size_t i = 1; i < points.size(); ++i) {
      if ((points[i] - kept.back()).head<2>().squaredNorm() >= 1.0 || i + 1 == points.size())
        kept.push_back(points[i]);
    }
    for (size_t i = 0; i + 1 < kept.size(); ++i) segment(kept[i], kept[i + 1], width_px, color);
    // round joins where thick polylines turn sharply, so that their corners show no notches
    if (width_px > 2.5) {
      for (size_t i = 1; i + 1 < kept.size(); ++i) {
        const Eigen::Vector2d u = (kept[i] - kept[i - 1]).head<2>(),
                              v = (kept[i + 1] - kept[i]).head<2>();
        if (u.dot(v) < 0.94 * u.norm() * v.norm()) disc(kept[i], 0.5 * width_px, color);
      }
    }
    return;
  }
  // walk the polyline carrying the dash phase across its vertices
  size_t k = 0;              // current pattern entry (even: on, odd: off)
  double left = pattern[0];  // pixels left in that entry
  for (size_t i = 0; i + 1 < points.size(); ++i) {
    const Px& a = points[i];
    const Px& b = points[i + 1];
    const double len = (b - a).head<2>().norm();
    if (!(len > 1e-9)) continue;
    double t = 0.0;
    while (t < len) {
      const double step = std::min(left, len - t);
      if (k % 2 == 0)
        segment(a + (b - a) * (t / len), a + (b - a) * ((t + step) / len), width_px, color);
      t += step;
      left -= step;
      if (left <= 1e-9) {
        k = (k + 1) % pattern.size();
        left = pattern[k];
      }
    }
  }
}

void Overlay::disc(const Px& c, double r, const Rgba& color) {
  const int n = circle_segments(r);
  const double ri = feather ? std::max(r - 0.5, 0.0) : r, ro = r + 0.5;
  Rgba clear = color;
  clear.a = 0.0f;
  for (int i = 0; i < n; ++i) {
    const double a0 = 2.0 * kPi * i / n, a1 = 2.0 * kPi * (i + 1) / n;
    const Px u0(std::cos(a0), std::sin(a0), 0.0), u1(std::cos(a1), std::sin(a1), 0.0);
    triangle(c, c + u0 * ri, c + u1 * ri, color);
    if (feather) {
      vertices.push_back(vertex(c + u0 * ri, color));
      vertices.push_back(vertex(c + u0 * ro, clear));
      vertices.push_back(vertex(c + u1 * ro, clear));
      vertices.push_back(vertex(c + u0 * ri, color));
      vertices.push_back(vertex(c + u1 * ro, clear));
      vertices.push_back(vertex(c + u1 * ri, color));
    }
  }
}

void Overlay::ring(const Px& c, double r, double w, const Rgba& color) {
  const int n = circle_segments(r + w);
  const double f = feather ? 0.5 : 0.0;
  const double ri = std::max(r - 0.5 * w + f, 0.0), ro = r + 0.5 * w - f;
  Rgba clear = color;
  clear.a = 0.0f;
  auto band = [&](double r0, double r1, const Rgba& c0, const Rgba& c1) {
    for (int i = 0; i < n; ++i) {
      const double a0 = 2.0 * kPi * i / n, a1 = 2.0 * kPi * (i + 1) / n;
      const Px u0(std::cos(a0), std::sin(a0), 0.0), u1(std::cos(a1), std::sin(a1), 0.0);
      vertices.push_back(vertex(c + u0 * r0, c0));
      vertices.push_back(vertex(c + u0 * r1, c1));
      vertices.push_back(vertex(c + u1 * r1, c1));
      vertices.push_back(vertex(c + u0 * r0, c0));
      vertices.push_back(vertex(c + u1 * r1, c1));
      vertices.push_back(vertex(c + u1 * r0, c0));
    }
  };
  if (ro > ri) band(ri, ro, color, color);
  if (feather) {
    band(std::max(ri - 1.0, 0.0), ri, clear, color);
    band(ro, ro + 1.0, color, clear);
  }
}

void Overlay::marker(const Px& c, double size, MarkerShape shape, const Rgba& fill, bool outlined,
                     const Rgba& outline) {
  const double h = 0.5 * size;
  const double o = outlined ? std::max(1.0, 0.12 * size) : 0.0;
  auto polygon = [&](const std::vector<Eigen::Vector2d>& unit, double scale, const Rgba& col) {
    for (size_t i = 1; i + 1 < unit.size(); ++i) {
      triangle(c + Px(unit[0].x() * scale, unit[0].y() * scale, 0.0),
               c + Px(unit[i].x() * scale, unit[i].y() * scale, 0.0),
               c + Px(unit[i + 1].x() * scale, unit[i + 1].y() * scale, 0.0), col);
    }
  };
  switch (shape) {
    case MarkerShape::disc:
      if (outlined) disc(c, h + o, outline);
      disc(c, h, fill);
      break;
    case MarkerShape::square: {
      const std::vector<Eigen::Vector2d> sq{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
      if (outlined) polygon(sq, h + o, outline);
      polygon(sq, h, fill);
      break;
    }
    case MarkerShape::diamond: {
      const std::vector<Eigen::Vector2d> dm{{0, -1.3}, {1.3, 0}, {0, 1.3}, {-1.3, 0}};
      if (outlined) polygon(dm, h + 1.4 * o, outline);
      polygon(dm, h, fill);
      break;
    }
    case MarkerShape::triangle: {
      // pointing up on screen (pixel y grows downwards)
      const std::vector<Eigen::Vector2d> tr{{0, -1.25}, {1.1, 0.75}, {-1.1, 0.75}};
      if (outlined) polygon(tr, h + 2.0 * o, outline);
      polygon(tr, h, fill);
      break;
    }
    case MarkerShape::cross: {
      const double w = std::max(1.5, 0.22 * size);
      if (outlined) {
        segment(c + Px(-h - o, -h - o, 0), c + Px(h + o, h + o, 0), w + 2 * o, outline);
        segment(c + Px(-h - o, h + o, 0), c + Px(h + o, -h - o, 0), w + 2 * o, outline);
      }
      segment(c + Px(-h, -h, 0), c + Px(h, h, 0), w, fill);
      segment(c + Px(-h, h, 0), c + Px(h, -h, 0), w, fill);
      break;
    }
  }
}

void Overlay::textured_quad(const std::array<Px, 4>& p, const std::array<Eigen::Vector2d, 4>& uv,
                            const Rgba& color) {
  const int order[6] = {0, 1, 2, 0, 2, 3};
  for (int i : order) vertices.push_back(vertex(p[i], color, uv[i].x(), uv[i].y()));
}

}  // namespace skein::render::detail
