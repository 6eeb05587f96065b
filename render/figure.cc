// Paper-style still figures (Figs. 7-12 of Zhao & Go 2011): an axes box with equal metres per
// pixel on x and y, labelled metre ticks, light gridlines, obstacles as filled top-down outlines
// of their real meshes, trajectories with start/end markers, targets, a legend placed where it
// covers the least data. Drawn with the same GL machinery as the video frames.
#include "render/figure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>

#include "render/draw_internal.h"
#include "render/ticks.h"

namespace skein::render {
namespace {

using detail::finer_tick_step;
using detail::HAlign;
using detail::nice_tick_step;
using detail::Overlay;
using detail::Px;
using detail::PxRect;
using detail::tick_label;
using detail::VAlign;

Rgba mix(const Rgba& a, const Rgba& b, float t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t,
          a.a + (b.a - a.a) * t};
}
Rgba darker(const Rgba& c, float k) { return {c.r * k, c.g * k, c.b * k, c.a}; }

// Area centroid of a simple polygon (counter-clockwise); the vertex mean if it has no area.
Eigen::Vector2d polygon_centroid(const std::vector<Eigen::Vector2d>& poly) {
  double a2 = 0.0;
  Eigen::Vector2d c = Eigen::Vector2d::Zero(), mean = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& p = poly[i];
    const Eigen::Vector2d& q = poly[(i + 1) % poly.size()];
    const double w = p.x() * q.y() - q.x() * p.y();
    a2 += w;
    c += w * (p + q);
    mean += p;
  }
  if (std::abs(a2) < 1e-12) return mean / static_cast<double>(std::max<size_t>(poly.size(), 1));
  return c / (3.0 * a2);
}

Eigen::Vector3d apply(const Pose& p, const Eigen::Vector3d& v) {
  return p.p_WB_m + p.R_WB * p.scale.cwiseProduct(v);
}

void check_spec(const FigureSpec& s) {
  if (s.width_px < 64 || s.width_px > 8192 || s.height_px < 64 || s.height_px > 8192) {
    throw std::invalid_argument("figure: size " + std::to_string(s.width_px) + "x" +
                                std::to_string(s.height_px) +
                                " must be within 64..8192 on each side");
  }
  for (size_t i = 0; i < s.trajectories.size(); ++i) {
    const auto& t = s.trajectories[i];
    for (size_t k = 0; k < t.positions_m.size(); ++k) {
      if (!t.positions_m[k].allFinite()) {
        throw std::invalid_argument("figure.trajectories[" + std::to_string(i) + "] ('" + t.name +
                                    "').positions_m[" + std::to_string(k) + "] is not finite");
      }
    }
    if (!(t.width_px > 0.0)) {
      throw std::invalid_argument("figure.trajectories[" + std::to_string(i) +
                                  "].width_px must be > 0");
    }
  }
  for (size_t i = 0; i < s.obstacles.size(); ++i) {
    const auto& o = s.obstacles[i];
    if (!o.mesh)
      throw std::invalid_argument("figure.obstacles[" + std::to_string(i) + "].mesh: null");
    const int n = static_cast<int>(o.mesh->vertices_m.size());
    for (const auto& t : o.mesh->triangles) {
      for (int idx : t) {
        if (idx < 0 || idx >= n) {
          throw std::invalid_argument("figure.obstacles[" + std::to_string(i) + "].mesh: index " +
                                      std::to_string(idx) + " out of range (" + std::to_string(n) +
                                      " vertices)");
        }
      }
    }
    if (!o.pose.R_WB.allFinite() || !o.pose.p_WB_m.allFinite() ||
        (o.pose.scale.array() <= 0.0).any()) {
      throw std::invalid_argument("figure.obstacles[" + std::to_string(i) +
                                  "].pose: non-finite or non-positive scale");
    }
  }
  for (size_t i = 0; i < s.targets.size(); ++i) {
    if (!s.targets[i].position_m.allFinite()) {
      throw std::invalid_argument("figure.targets[" + std::to_string(i) +
                                  "].position_m is not finite");
    }
  }
  for (size_t i = 0; i < s.snapshots.size(); ++i) {
    const auto& sn = s.snapshots[i];
    const std::string at = "figure.snapshots[" + std::to_string(i) + "]";
    if (sn.colors.size() != sn.positions_m.size())
      throw std::invalid_argument(at + ": " + std::to_string(sn.colors.size()) + " colors for " +
                                  std::to_string(sn.positions_m.size()) + " positions");
    for (size_t k = 0; k < sn.positions_m.size(); ++k)
      if (!sn.positions_m[k].allFinite())
        throw std::invalid_argument(at + ".positions_m[" + std::to_string(k) + "] is not finite");
    for (const auto& l : sn.links)
      for (int v : l)
        if (v < 0 || v >= static_cast<int>(sn.positions_m.size()))
          throw std::invalid_argument(at + ".links: index " + std::to_string(v) + " out of range");
    if (!sn.positions_m.empty() &&
        (sn.label_at < 0 || sn.label_at >= static_cast<int>(sn.positions_m.size())))
      throw std::invalid_argument(at + ".label_at " + std::to_string(sn.label_at) +
                                  " out of range");
  }
  for (size_t i = 0; i < s.marks.size(); ++i)
    if (!s.marks[i].position_m.allFinite() || !(s.marks[i].size_px > 0.0))
      throw std::invalid_argument("figure.marks[" + std::to_string(i) +
                                  "]: position not finite or size not > 0");
  if (s.extent_m) {
    const auto& e = *s.extent_m;
    if (!e.min_m.allFinite() || !e.max_m.allFinite() || !(e.max_m.x() > e.min_m.x()) ||
        !(e.max_m.y() > e.min_m.y())) {
      throw std::invalid_argument("figure.extent_m: needs finite min < max in x and y");
    }
  }
}

struct Row {
  LegendEntry entry;
  bool start_end = false;  // the "start / end" marker row
};

}  // namespace

Image render_figure(Renderer& renderer, const FigureSpec& spec) {
  check_spec(spec);
  Renderer::Impl& R = *renderer.impl_;
  const int W = spec.width_px, H = spec.height_px;
  // text and line sizes follow the picture's area (1600x1000 is the reference)
  // (never below 0.75 of it: small figures keep readable text and lines)
  const double s = std::max(0.75, std::sqrt(static_cast<double>(W) * H / (1600.0 * 1000.0)));
  const double tick_px = std::max(10.0, 19.0 * s), label_px = std::max(11.0, 22.0 * s);
  const double title_px = std::max(12.0, 25.0 * s), legend_px = std::max(10.0, 19.0 * s);
  const Rgba ink{0.1f, 0.1f, 0.1f, 1.0f};

  // --- data extent --------------------------------------------------------------------------
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  auto grow = [&](const Eigen::Vector3d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  for (const auto& t : spec.trajectories) {
    for (const auto& p : t.positions_m) grow(p);
  }
  for (const auto& o : spec.obstacles) {
    for (const auto& v : o.mesh->vertices_m) grow(apply(o.pose, v));
  }
  for (const auto& t : spec.targets) grow(t.position_m);
  for (const auto& sn : spec.snapshots)
    for (const auto& p : sn.positions_m) grow(p);
  for (const auto& m : spec.marks) grow(m.position_m);
  for (const auto& c : spec.circles) {
    grow(c.center_m - Eigen::Vector3d(c.radius_m, c.radius_m, 0));
    grow(c.center_m + Eigen::Vector3d(c.radius_m, c.radius_m, 0));
  }
  for (const auto& l : spec.lines) {
    for (const auto& p : l.points_m) {
      if (p.allFinite()) grow(p);
    }
  }
  if (lo.x() > hi.x()) {
    lo = Eigen::Vector3d(-5, -5, 0);
    hi = Eigen::Vector3d(5, 5, 1);
  }
  double x0, x1, y0, y1;
  if (spec.extent_m) {
    x0 = spec.extent_m->min_m.x();
    x1 = spec.extent_m->max_m.x();
    y0 = spec.extent_m->min_m.y();
    y1 = spec.extent_m->max_m.y();
  } else {
    const double pad = std::max(0.04 * std::max(hi.x() - lo.x(), hi.y() - lo.y()), 0.5);
    x0 = lo.x() - pad;
    x1 = hi.x() + pad;
    y0 = lo.y() - pad;
    y1 = hi.y() + pad;
  }
  // one tick step for both axes (equal metres per pixel), or one per axis (a chart)
  const double step = nice_tick_step(std::max(x1 - x0, y1 - y0), 11.0);
  const double step_x = spec.equal_axes ? step : nice_tick_step(x1 - x0, 11.0);
  const double step_y = spec.equal_axes ? step : nice_tick_step(y1 - y0, 8.0);
  if (!spec.extent_m) {
    // whole ticks at the limits, as a plotting program would choose them
    x0 = std::floor(x0 / step_x + 1e-9) * step_x;
    x1 = std::ceil(x1 / step_x - 1e-9) * step_x;
    y0 = std::floor(y0 / step_y + 1e-9) * step_y;
    y1 = std::ceil(y1 / step_y - 1e-9) * step_y;
  }

  // --- legend rows (sized first: the layout depends on where the legend goes)
  // ---------------------------------------------------------------------------------------
  std::vector<Row> rows;
  for (const auto& t : spec.trajectories) {
    if (t.in_legend && !t.name.empty())
      rows.push_back({LegendEntry{t.name, t.color, LegendEntry::Kind::line, t.style}});
  }
  for (const auto& e : spec.extra_legend) rows.push_back({e});
  bool any_obstacle = false, any_popup = false;
  Rgba obstacle_color = kObstacleRed, popup_color = kObstacleRed;
  for (const auto& o : spec.obstacles) {
    if (o.popup) {
      if (!any_popup) popup_color = o.color;
      any_popup = true;
    } else {
      if (!any_obstacle) obstacle_color = o.color;
      any_obstacle = true;
    }
  }
  if (any_obstacle)
    rows.push_back({LegendEntry{"Obstacle", obstacle_color, LegendEntry::Kind::patch}});
  if (any_popup)
    rows.push_back(
        {LegendEntry{"Pop-up obstacle", popup_color, LegendEntry::Kind::patch, LineStyle::dashed}});
  if (!spec.targets.empty())
    rows.push_back({LegendEntry{"Target", spec.targets.front().color, LegendEntry::Kind::marker}});
  if (spec.start_end_markers && !spec.trajectories.empty()) {
    rows.push_back(
        {LegendEntry{"start / end", Rgba{0.35f, 0.35f, 0.35f, 1}, LegendEntry::Kind::marker},
         true});
  }
  const double row_h = std::round(1.5 * legend_px), pad = 12 * s, sample = 46 * s;
  double legend_text_w = 0.0;
  for (const auto& r : rows)
    legend_text_w = std::max(legend_text_w, R.text_width(r.entry.text, legend_px));
  const double bw = pad * 3 + sample + legend_text_w, bh = pad * 2 + row_h * rows.size();
  const bool want_legend = spec.legend && !rows.empty();

  // --- layout: margins for labels, then equal metres per pixel ----------------------------------
  double ytick_w = 0.0;
  // margins fit the labels of this step and of the next finer one (chosen after the layout)
  for (double st : {step_y, finer_tick_step(step_y)}) {
    for (const auto& label : detail::axis_ticks(y0, y1, st).labels)
      ytick_w = std::max(ytick_w, R.text_width(label, tick_px));
  }
  const double left = 18 * s + label_px + 14 * s + ytick_w + 10 * s;
  const double bottom = 10 * s + tick_px + 16 * s + label_px + 16 * s;
  const double top = spec.title.empty() ? 24 * s : 30 * s + title_px * 1.4;
  struct Layout {
    double x0, x1, y0, y1, mppx, mppy;  // metres (data units) per pixel, per axis
    PxRect plot;
    Eigen::Vector2d px(const Eigen::Vector3d& p) const {
      return Eigen::Vector2d(plot.x0 + (p.x() - x0) / mppx, plot.y1 - (p.y() - y0) / mppy);
    }
  };
  const double dx0 = x0, dx1 = x1, dy0 = y0, dy1 = y1;
  auto make_layout = [&](double right) {
    const double aw = W - left - right, ah = H - top - bottom;
    if (aw < 20 || ah < 20) throw std::invalid_argument("figure: size too small for its labels");
    Layout L;
    if (spec.equal_axes) {
      const double mpp = std::max((dx1 - dx0) / aw, (dy1 - dy0) / ah);
      // the shorter side is widened (axis equal) so that the plot fills the space
      const double cx = 0.5 * (dx0 + dx1), cy = 0.5 * (dy0 + dy1);
      L.mppx = L.mppy = mpp;
      L.x0 = cx - 0.5 * aw * mpp;
      L.x1 = cx + 0.5 * aw * mpp;
      L.y0 = cy - 0.5 * ah * mpp;
      L.y1 = cy + 0.5 * ah * mpp;
    } else {
      L.mppx = (dx1 - dx0) / aw;
      L.mppy = (dy1 - dy0) / ah;
      L.x0 = dx0;
      L.x1 = dx1;
      L.y0 = dy0;
      L.y1 = dy1;
    }
    L.plot = PxRect{left, top, left + aw, top + ah};
    return L;
  };
  Layout L = make_layout(30 * s);

  // legend placement: the inside corner that covers the least data ("best"); if every corner
  // covers some, the legend moves outside, to the right of the plot
  const double inset = 14 * s;
  auto corners_of = [&](const Layout& l) {
    return std::array<Eigen::Vector2d, 4>{
        Eigen::Vector2d(l.plot.x1 - inset - bw, l.plot.y0 + inset),
        Eigen::Vector2d(l.plot.x0 + inset, l.plot.y0 + inset),
        Eigen::Vector2d(l.plot.x1 - inset - bw, l.plot.y1 - inset - bh),
        Eigen::Vector2d(l.plot.x0 + inset, l.plot.y1 - inset - bh)};
  };
  Eigen::Vector2d legend_at(0, 0);
  if (want_legend) {
    const auto corners = corners_of(L);
    std::array<long, 4> covered{0, 0, 0, 0};
    auto count = [&](const Eigen::Vector3d& p_W, long weight) {
      const Eigen::Vector2d p = L.px(p_W);
      for (int c = 0; c < 4; ++c) {
        if (p.x() >= corners[c].x() - 10 && p.x() <= corners[c].x() + bw + 10 &&
            p.y() >= corners[c].y() - 10 && p.y() <= corners[c].y() + bh + 10) {
          covered[c] += weight;
        }
      }
    };
    for (const auto& t : spec.trajectories) {
      // resampled so that every trajectory weighs about the same
      for (size_t k = 0; k < t.positions_m.size();
           k += std::max<size_t>(1, t.positions_m.size() / 400))
        count(t.positions_m[k], 1);
      if (!t.positions_m.empty()) count(t.positions_m.back(), 50);  // never hide an end marker
    }
    for (const auto& o : spec.obstacles) {
      for (const auto& v : o.mesh->vertices_m) count(apply(o.pose, v), 20);
    }
    for (const auto& t : spec.targets) count(t.position_m, 50);
    int best = 0;
    for (int c = 1; c < 4; ++c) {
      if (covered[c] < covered[best]) best = c;
    }
    if (covered[best] == 0 || W - left - (30 * s + bw + 30 * s) < 0.55 * W) {
      legend_at = corners[best];
    } else {
      L = make_layout(30 * s + bw + 24 * s);
      legend_at = Eigen::Vector2d(L.plot.x1 + 24 * s, L.plot.y0);
    }
  }
  x0 = L.x0;
  x1 = L.x1;
  y0 = L.y0;
  y1 = L.y1;
  const double mppx = L.mppx, mppy = L.mppy;
  const PxRect plot = L.plot;
  const double aw = plot.x1 - plot.x0, ah = plot.y1 - plot.y0;
  // at least 4 ticks on the shorter axis (a long, flat run would otherwise get 2 or 3)
  double tick_x = step, tick_y = step;
  if (spec.equal_axes) {
    if (std::min(x1 - x0, y1 - y0) / step < 4.0) tick_x = tick_y = finer_tick_step(step);
  } else {
    tick_x = (x1 - x0) / step_x < 4.0 ? finer_tick_step(step_x) : step_x;
    tick_y = (y1 - y0) / step_y < 4.0 ? finer_tick_step(step_y) : step_y;
  }

  // --- camera: top-down orthographic onto the plot rectangle ------------------------------------
  const double ztop = hi.z() + 1.0;
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();
  view(2, 3) = -ztop;
  Eigen::Matrix4d proj = Eigen::Matrix4d::Identity();
  const double n = 0.5, f = hi.z() - std::min(lo.z(), 0.0) + 2.0;
  proj(0, 0) = 2.0 / (x1 - x0);
  proj(1, 1) = 2.0 / (y1 - y0);
  proj(2, 2) = -2.0 / (f - n);
  proj(0, 3) = -(x1 + x0) / (x1 - x0);
  proj(1, 3) = -(y1 + y0) / (y1 - y0);
  proj(2, 3) = -(f + n) / (f - n);

  R.begin(W, H, Rgba{1, 1, 1, 1});
  R.set_camera(view, proj, plot, Eigen::Vector3d(0.5 * (x0 + x1), 0.5 * (y0 + y1), ztop), true);
  Overlay ov;
  ov.reset(W, H);
  ov.feather = R.fbo_samples <= 1;

  // gridlines at every tick
  const Rgba grid{0.88f, 0.88f, 0.88f, 1.0f};
  const detail::AxisTicks xt = detail::axis_ticks(x0, x1, tick_x),
                          yt = detail::axis_ticks(y0, y1, tick_y);
  for (double x : xt.values) {
    const double px = plot.x0 + (x - x0) / mppx;
    ov.segment(Px(px, plot.y0, 0), Px(px, plot.y1, 0), std::max(1.0, s), grid);
  }
  for (double y : yt.values) {
    const double py = plot.y1 - (y - y0) / mppy;
    ov.segment(Px(plot.x0, py, 0), Px(plot.x1, py, 0), std::max(1.0, s), grid);
  }
  R.flush(&ov, false, plot);

  // obstacles: the mesh seen from above, filled flat (its top-down silhouette), and only the
  // boundary of that silhouette outlined (the 2D hull of its vertices: obstacles are convex), so
  // the triangulation of its faces never shows
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_SCISSOR_TEST);
  glScissor(static_cast<int>(plot.x0), static_cast<int>(H - plot.y1), static_cast<int>(aw),
            static_cast<int>(ah));
  for (const auto& o : spec.obstacles)
    R.mesh_flat(o.mesh, o.pose, mix(o.color, Rgba{1, 1, 1, 1}, o.popup ? 0.45f : 0.12f));
  glDisable(GL_SCISSOR_TEST);
  std::vector<std::vector<Eigen::Vector2d>> outlines;
  for (const auto& o : spec.obstacles) {
    outlines.push_back(
        R.convex_outline_top_down(*o.mesh, o.pose, std::max(1.5, 2.0 * s), darker(o.color, 0.6f),
                                  o.popup ? LineStyle::dashed : LineStyle::solid, &ov));
  }
  R.flush(&ov, false, plot);

  // circles, extra lines, trajectories, markers
  for (const auto& c : spec.circles) {
    std::vector<Eigen::Vector3d> pts;
    for (int k = 0; k <= 128; ++k) {
      const double a = 2.0 * 3.14159265358979323846 * k / 128;
      pts.push_back(c.center_m + c.radius_m * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0));
    }
    if (c.filled) {
      if (auto pc = R.project(c.center_m)) {
        for (int k = 0; k < 128; ++k) {
          const auto a = R.project(pts[k]), b = R.project(pts[k + 1]);
          if (a && b) ov.triangle(*pc, *a, *b, c.color);
        }
      }
    }
    for (const auto& run : R.project_polyline(pts))
      ov.polyline(run, c.width_px * s, Rgba{c.color.r, c.color.g, c.color.b, 1.0f}, c.style);
  }
  for (const auto& l : spec.lines) {
    for (const auto& run : R.project_polyline(l.points_m))
      ov.polyline(run, l.width_px * s, l.color, l.style);
  }
  for (const auto& t : spec.trajectories) {
    for (const auto& run : R.project_polyline(t.positions_m))
      ov.polyline(run, t.width_px * s, t.color, t.style);
  }
  const double marker_px = std::max(7.0, 13.0 * s);
  if (spec.start_end_markers) {
    for (const auto& t : spec.trajectories) {
      if (t.positions_m.empty()) continue;
      if (auto p = R.project(t.positions_m.front())) {
        ov.disc(*p, 0.5 * marker_px + 1.0, t.color);
        ov.disc(*p, 0.5 * marker_px - 1.2 * std::max(1.0, s), Rgba{1, 1, 1, 1});
      }
      if (auto p = R.project(t.positions_m.back())) {
        ov.marker(*p, marker_px, MarkerShape::square, t.color, true, Rgba{1, 1, 1, 1});
      }
    }
  }
  // formation snapshots: links, then the vehicles as discs; then the marks (time ticks, events)
  for (const auto& sn : spec.snapshots) {
    for (const auto& l : sn.links) {
      const auto a = R.project(sn.positions_m[l[0]]), b = R.project(sn.positions_m[l[1]]);
      if (a && b)
        ov.polyline({*a, *b}, std::max(1.2, 1.8 * s), Rgba{0.25f, 0.25f, 0.25f, 1}, sn.link_style);
    }
    for (size_t k = 0; k < sn.positions_m.size(); ++k) {
      if (auto p = R.project(sn.positions_m[k])) {
        ov.disc(*p, 0.45 * marker_px + 1.4 * std::max(1.0, s), Rgba{0.1f, 0.1f, 0.1f, 1});
        ov.disc(*p, 0.45 * marker_px, sn.colors[k]);
      }
    }
  }
  for (const auto& m : spec.marks) {
    if (auto p = R.project(m.position_m))
      ov.marker(*p, m.size_px * std::max(s, 0.75), m.shape, m.color, true, Rgba{1, 1, 1, 1});
  }
  for (const auto& t : spec.targets) {
    if (auto p = R.project(t.position_m)) {
      const double r = 1.1 * marker_px;
      ov.ring(*p, r, std::max(2.0, 2.5 * s), t.color);
      ov.segment(*p + Px(-0.5 * r, 0, 0), *p + Px(0.5 * r, 0, 0), std::max(1.2, 1.6 * s), t.color);
      ov.segment(*p + Px(0, -0.5 * r, 0), *p + Px(0, 0.5 * r, 0), std::max(1.2, 1.6 * s), t.color);
    }
  }
  R.flush(&ov, false, plot);

  // text inside the plot: target labels and free labels, on a faint white halo
  const Rgba halo{1, 1, 1, 0.75f};
  auto boxed_text = [&](const Px& p, const std::string& text, double size, const Rgba& col) {
    const double w = R.text_width(text, size);
    ov.quad_px(p.x() - 3, p.y() - 0.85 * size, p.x() + w + 3, p.y() + 0.3 * size, 0, halo);
    R.text(&ov, p.x(), p.y(), text, size, col, HAlign::left, VAlign::baseline);
  };
  for (const auto& t : spec.targets) {
    if (t.label.empty()) continue;
    if (auto p = R.project(t.position_m))
      boxed_text(*p + Px(1.3 * marker_px, -0.9 * marker_px, 0), t.label, tick_px,
                 darker(t.color, 0.8f));
  }
  // each obstacle's name at the centre of its outline (the area centroid of the hull)
  for (size_t i = 0; i < spec.obstacles.size(); ++i) {
    const auto& o = spec.obstacles[i];
    const auto& hull = outlines[i];
    if (o.name.empty() || hull.size() < 3) continue;
    const Eigen::Vector2d c = polygon_centroid(hull);
    if (auto p = R.project(Eigen::Vector3d(c.x(), c.y(), 0.0))) {
      const double size = 0.85 * tick_px;
      const double w = R.text_width(o.name, size);
      boxed_text(Px(p->x() - 0.5 * w, p->y() + 0.3 * size, 0), o.name, size,
                 darker(o.color, 0.45f));
    }
  }
  for (const auto& sn : spec.snapshots) {
    if (sn.positions_m.empty() || !sn.labelled) continue;
    char t[48];
    std::snprintf(t, sizeof(t), "t = %g s", std::round(sn.time_s * 100.0) / 100.0);
    if (auto p = R.project(sn.positions_m[sn.label_at]))
      boxed_text(*p + Px(0.9 * marker_px, 1.6 * marker_px, 0), sn.label.empty() ? t : sn.label,
                 0.85 * tick_px, ink);
  }
  for (const auto& m : spec.marks) {
    if (m.text.empty()) continue;
    if (auto p = R.project(m.position_m))
      boxed_text(*p + Px(0.6 * m.size_px * std::max(s, 0.75) + 3, -0.4 * m.size_px, 0), m.text,
                 0.75 * tick_px, darker(m.color, 0.7f));
  }
  for (const auto& l : spec.labels) {
    if (auto p = R.project(l.anchor_m))
      boxed_text(*p + Px(l.offset_px.x() * s, -l.offset_px.y() * s, 0), l.text,
                 l.size_px * std::max(s, 0.7), l.color);
  }
  R.flush(&ov, false, plot);

  // --- axes: box, inward ticks, labels
  // ------------------------------------------------------------
  const double lw = std::max(1.0, 1.6 * s), tl = 8 * s;
  ov.segment(Px(plot.x0, plot.y0, 0), Px(plot.x1, plot.y0, 0), lw, ink);
  ov.segment(Px(plot.x0, plot.y1, 0), Px(plot.x1, plot.y1, 0), lw, ink);
  ov.segment(Px(plot.x0, plot.y0 - 0.5 * lw, 0), Px(plot.x0, plot.y1 + 0.5 * lw, 0), lw, ink);
  ov.segment(Px(plot.x1, plot.y0 - 0.5 * lw, 0), Px(plot.x1, plot.y1 + 0.5 * lw, 0), lw, ink);
  for (size_t i = 0; i < xt.values.size(); ++i) {
    const double px = plot.x0 + (xt.values[i] - x0) / mppx;
    ov.segment(Px(px, plot.y1, 0), Px(px, plot.y1 - tl, 0), lw, ink);
    ov.segment(Px(px, plot.y0, 0), Px(px, plot.y0 + tl, 0), lw, ink);
    R.text(&ov, px, plot.y1 + 10 * s, xt.labels[i], tick_px, ink, HAlign::center, VAlign::top);
  }
  for (size_t i = 0; i < yt.values.size(); ++i) {
    const double py = plot.y1 - (yt.values[i] - y0) / mppy;
    ov.segment(Px(plot.x0, py, 0), Px(plot.x0 + tl, py, 0), lw, ink);
    ov.segment(Px(plot.x1, py, 0), Px(plot.x1 - tl, py, 0), lw, ink);
    R.text(&ov, plot.x0 - 10 * s, py, yt.labels[i], tick_px, ink, HAlign::right, VAlign::middle);
  }
  R.text(&ov, 0.5 * (plot.x0 + plot.x1), plot.y1 + 10 * s + tick_px + 16 * s, spec.x_label,
         label_px, ink, HAlign::center, VAlign::top);
  // the y label reads bottom to top; its glyphs' tops face the left edge
  R.text(&ov, 18 * s + 0.78 * label_px, 0.5 * (plot.y0 + plot.y1), spec.y_label, label_px, ink,
         HAlign::center, VAlign::baseline, true);
  if (!spec.title.empty()) {
    R.text(&ov, 0.5 * (plot.x0 + plot.x1), 20 * s, spec.title, title_px, ink, HAlign::center,
           VAlign::top);
  }

  if (want_legend) {
    const double bx = legend_at.x(), by = legend_at.y();
    ov.quad_px(bx - lw, by - lw, bx + bw + lw, by + bh + lw, 0, Rgba{0.45f, 0.45f, 0.45f, 1});
    ov.quad_px(bx, by, bx + bw, by + bh, 0, Rgba{1, 1, 1, 0.96f});
    for (size_t i = 0; i < rows.size(); ++i) {
      const auto& e = rows[i].entry;
      const double yc = by + pad + row_h * (i + 0.5);
      const double sx0 = bx + pad, sx1 = bx + pad + sample, sxm = 0.5 * (sx0 + sx1);
      if (rows[i].start_end) {
        ov.disc(Px(sx0 + 0.25 * sample, yc, 0), 0.5 * marker_px + 1.0, e.color);
        ov.disc(Px(sx0 + 0.25 * sample, yc, 0), 0.5 * marker_px - 1.2 * std::max(1.0, s),
                Rgba{1, 1, 1, 1});
        ov.marker(Px(sx0 + 0.75 * sample, yc, 0), marker_px, MarkerShape::square, e.color, true,
                  Rgba{1, 1, 1, 1});
      } else if (e.kind == LegendEntry::Kind::line) {
        ov.polyline({Px(sx0, yc, 0), Px(sx1, yc, 0)}, 2.5 * s, e.color, e.style);
      } else if (e.kind == LegendEntry::Kind::patch) {
        const double hh = 0.38 * row_h;
        ov.quad_px(sx0 + 6 * s, yc - hh, sx1 - 6 * s, yc + hh, 0,
                   mix(e.color, Rgba{1, 1, 1, 1}, e.style == LineStyle::solid ? 0.12f : 0.45f));
        ov.polyline(
            {Px(sx0 + 6 * s, yc - hh, 0), Px(sx1 - 6 * s, yc - hh, 0), Px(sx1 - 6 * s, yc + hh, 0),
             Px(sx0 + 6 * s, yc + hh, 0), Px(sx0 + 6 * s, yc - hh, 0)},
            std::max(1.5, 2.0 * s), darker(e.color, 0.6f), e.style);
      } else {
        const double r = 1.1 * marker_px;
        ov.ring(Px(sxm, yc, 0), r, std::max(2.0, 2.5 * s), e.color);
        ov.segment(Px(sxm - 0.5 * r, yc, 0), Px(sxm + 0.5 * r, yc, 0), std::max(1.2, 1.6 * s),
                   e.color);
        ov.segment(Px(sxm, yc - 0.5 * r, 0), Px(sxm, yc + 0.5 * r, 0), std::max(1.2, 1.6 * s),
                   e.color);
      }
      R.text(&ov, sx1 + pad, yc, e.text, legend_px, ink, HAlign::left, VAlign::middle);
    }
  }
  R.flush(&ov, false);
  Image image;
  R.finish(&image);
  return image;
}

void write_figure_png(const FigureSpec& spec, const std::filesystem::path& path) {
  check_spec(spec);
  RendererOptions o;
  o.msaa_samples = 4;  // a still is drawn once: multisample it
  o.width_px = 64;  // the context's own buffer is unused: the figure has its own offscreen buffer
  o.height_px = 64;
  Renderer renderer(o);
  write_png(render_figure(renderer, spec), path);
}

FigureSpec figure_from_snapshot(const SceneSnapshot& snap) {
  FigureSpec f;
  const bool named = snap.trails.size() == snap.vehicles.size();
  for (size_t i = 0; i < snap.trails.size(); ++i) {
    Trajectory t;
    t.name = named && !snap.vehicles[i].name.empty() ? snap.vehicles[i].name
                                                     : "trail " + std::to_string(i);
    t.color = named ? snap.vehicles[i].color : snap.trails[i].color;
    t.style = snap.trails[i].style;
    for (const auto& p : snap.trails[i].points_m) {
      if (p.allFinite()) t.positions_m.push_back(p);
    }
    f.trajectories.push_back(std::move(t));
  }
  for (const auto& o : snap.obstacles) {
    if (o.mesh) f.obstacles.push_back(FigureObstacle{o.name, o.mesh, o.pose, o.color, o.popup});
  }
  for (const auto& t : snap.targets) {
    if (t.position_m.allFinite()) f.targets.push_back(FigureTarget{t.position_m, t.color, t.label});
  }
  f.circles = snap.circles;
  f.lines = snap.lines;
  f.labels = snap.labels;
  if (snap.framing_m) f.extent_m = snap.framing_m;
  if (!snap.heads_up.scenario.empty()) {
    f.title = snap.heads_up.scenario +
              (snap.heads_up.scheme.empty() ? "" : " (" + snap.heads_up.scheme + ")");
  }
  return f;
}

FigureSpec compare_figure(const FigureSpec& base, const std::vector<CompareVariant>& variants) {
  FigureSpec out = base;
  std::vector<std::pair<std::string, Rgba>> vehicles;
  std::set<std::string> seen;
  for (const auto& t : base.trajectories) {
    if (t.in_legend && seen.insert(t.name).second) vehicles.emplace_back(t.name, t.color);
  }
  for (auto& t : out.trajectories) t.in_legend = false;
  for (size_t v = 0; v < variants.size(); ++v) {
    if (variants[v].name.empty())
      throw std::invalid_argument("compare_figure: variants[" + std::to_string(v) +
                                  "].name is empty");
    for (auto sn : variants[v].snapshots) {
      sn.link_style = variants[v].style;
      sn.labelled = sn.labelled && v == 0;
      out.snapshots.push_back(std::move(sn));
    }
    for (auto m : variants[v].marks) {
      if (m.role != FigureMark::Role::event) {
        if (v > 0) m.text.clear();
      } else if (!m.text.empty()) {
        m.text = variants[v].name + ": " + m.text;
      }
      out.marks.push_back(std::move(m));
    }
    for (const auto& t : variants[v].trajectories) {
      Trajectory copy = t;
      copy.style = variants[v].style;
      copy.in_legend = false;
      copy.name = variants[v].name + ": " + t.name;
      out.trajectories.push_back(std::move(copy));
      if (seen.insert(t.name).second) vehicles.emplace_back(t.name, t.color);
    }
  }
  // legend: colours are vehicles (solid), line styles are variants (neutral grey)
  std::vector<LegendEntry> legend;
  for (const auto& [name, color] : vehicles)
    legend.push_back(LegendEntry{name, color, LegendEntry::Kind::line, LineStyle::solid});
  for (const auto& v : variants) {
    legend.push_back(
        LegendEntry{v.name, Rgba{0.3f, 0.3f, 0.3f, 1.0f}, LegendEntry::Kind::line, v.style});
  }
  legend.insert(legend.end(), base.extra_legend.begin(), base.extra_legend.end());
  out.extra_legend = std::move(legend);
  return out;
}

FigureSpec side_view(const FigureSpec& top) {
  FigureSpec f = top;
  Eigen::Matrix3d M;
  M << 1, 0, 0, 0, 0, 1, 0, -1, 0;  // a rotation (det 1): x stays, z becomes the plot's y
  auto map = [&](Eigen::Vector3d& p) { p = M * p; };
  for (auto& t : f.trajectories)
    for (auto& p : t.positions_m) map(p);
  for (auto& o : f.obstacles) {
    o.pose.R_WB = M * o.pose.R_WB;
    o.pose.p_WB_m = M * o.pose.p_WB_m;
  }
  for (auto& t : f.targets) map(t.position_m);
  for (auto& c : f.circles) map(c.center_m);
  for (auto& l : f.lines)
    for (auto& p : l.points_m) map(p);
  for (auto& l : f.labels) map(l.anchor_m);
  for (auto& sn : f.snapshots)
    for (auto& p : sn.positions_m) map(p);
  for (auto& m : f.marks) map(m.position_m);
  f.circles.clear();  // horizontal circles (detection ranges) are lines from the side
  f.extent_m.reset();
  f.y_label = "Z position (m)";
  if (!f.title.empty()) f.title += "  (side view)";
  return f;
}

}  // namespace skein::render
