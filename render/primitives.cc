// Built-in meshes: the box and prism builders of primitives.h, and the quadrotor drawn for a
// vehicle without a mesh of its own (declared in draw_internal.h).
#include "render/primitives.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

#include "render/draw_internal.h"

namespace skein::render {

geometry::TriangleMesh box_mesh(const Eigen::Vector3d& h) {
  if (!h.allFinite() || (h.array() <= 0.0).any()) {
    throw std::invalid_argument("box_mesh: half_extents_m must be finite and > 0");
  }
  geometry::TriangleMesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices_m.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                              (i & 4) ? h.z() : -h.z());
  }
  // counter-clockwise seen from outside
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

namespace {
double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
}
}  // namespace

geometry::TriangleMesh prism_mesh(const std::vector<Eigen::Vector2d>& poly_in, double z0,
                                  double z1) {
  if (poly_in.size() < 3) {
    throw std::invalid_argument("prism_mesh: outline_xy_m needs >= 3 points, got " +
                                std::to_string(poly_in.size()));
  }
  if (!std::isfinite(z0) || !std::isfinite(z1) || !(z1 > z0)) {
    throw std::invalid_argument("prism_mesh: need z_top_m > z_bottom_m, got " + std::to_string(z0) +
                                ".." + std::to_string(z1));
  }
  std::vector<Eigen::Vector2d> poly = poly_in;
  double area2 = 0.0;
  for (size_t i = 0; i < poly.size(); ++i) {
    if (!poly[i].allFinite())
      throw std::invalid_argument("prism_mesh: outline_xy_m[" + std::to_string(i) +
                                  "] is not finite");
    const auto& a = poly[i];
    const auto& b = poly[(i + 1) % poly.size()];
    area2 += a.x() * b.y() - b.x() * a.y();
  }
  if (std::abs(area2) < 1e-12)
    throw std::invalid_argument("prism_mesh: outline_xy_m has zero area");
  if (area2 < 0.0) std::reverse(poly.begin(), poly.end());  // accept either orientation
  const int n = static_cast<int>(poly.size());
  geometry::TriangleMesh m;
  for (const auto& p : poly) m.vertices_m.emplace_back(p.x(), p.y(), z0);
  for (const auto& p : poly) m.vertices_m.emplace_back(p.x(), p.y(), z1);
  // ear clipping of the cap (O(n^2), outlines are small)
  std::vector<int> idx(n);
  for (int i = 0; i < n; ++i) idx[i] = i;
  std::vector<std::array<int, 3>> cap;
  int guard = 0;
  while (idx.size() > 3 && guard++ < 10 * n * n) {
    bool clipped = false;
    for (size_t k = 0; k < idx.size(); ++k) {
      const int ia = idx[(k + idx.size() - 1) % idx.size()], ib = idx[k],
                ic = idx[(k + 1) % idx.size()];
      if (cross2(poly[ia], poly[ib], poly[ic]) <= 1e-15) continue;  // reflex or flat
      bool empty = true;
      for (int j : idx) {
        if (j == ia || j == ib || j == ic) continue;
        if (cross2(poly[ia], poly[ib], poly[j]) >= 0 && cross2(poly[ib], poly[ic], poly[j]) >= 0 &&
            cross2(poly[ic], poly[ia], poly[j]) >= 0) {
          empty = false;
          break;
        }
      }
      if (!empty) continue;
      cap.push_back({ia, ib, ic});
      idx.erase(idx.begin() + static_cast<long>(k));
      clipped = true;
      break;
    }
    if (!clipped) break;  // degenerate outline: fall back to a fan of what is left
  }
  for (size_t k = 1; k + 1 < idx.size(); ++k) cap.push_back({idx[0], idx[k], idx[k + 1]});
  for (const auto& t : cap) {
    m.triangles.push_back({t[0] + n, t[1] + n, t[2] + n});  // top, facing +z
    m.triangles.push_back({t[0], t[2], t[1]});              // bottom, facing -z
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    m.triangles.push_back({i, j, j + n});
    m.triangles.push_back({i, j + n, i + n});
  }
  return m;
}

namespace detail {
namespace {

constexpr double kPi = std::numbers::pi;

// the built-in quadrotor's parts
void add_box(geometry::TriangleMesh* m, const Eigen::Vector3d& c, const Eigen::Vector3d& half,
             double yaw) {
  const int base = static_cast<int>(m->vertices_m.size());
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d s((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
    m->vertices_m.push_back(c + R * s.cwiseProduct(half));
  }
  const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& f : faces) m->triangles.push_back({base + f[0], base + f[1], base + f[2]});
}

void add_disc(geometry::TriangleMesh* m, const Eigen::Vector3d& c, double r, double h, int n) {
  const int base = static_cast<int>(m->vertices_m.size());
  m->vertices_m.push_back(c + Eigen::Vector3d(0, 0, -0.5 * h));
  m->vertices_m.push_back(c + Eigen::Vector3d(0, 0, 0.5 * h));
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * kPi * i / n;
    m->vertices_m.push_back(c + Eigen::Vector3d(r * std::cos(a), r * std::sin(a), -0.5 * h));
    m->vertices_m.push_back(c + Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.5 * h));
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    const int b0 = base + 2 + 2 * i, t0 = b0 + 1, b1 = base + 2 + 2 * j, t1 = b1 + 1;
    m->triangles.push_back({base, b1, b0});
    m->triangles.push_back({base + 1, t0, t1});
    m->triangles.push_back({b0, b1, t1});
    m->triangles.push_back({b0, t1, t0});
  }
}

}  // namespace

std::shared_ptr<const geometry::TriangleMesh> quadrotor_mesh() {
  auto m = std::make_shared<geometry::TriangleMesh>();
  add_box(m.get(), {0, 0, 0}, {0.09, 0.07, 0.04}, 0.0);
  add_box(m.get(), {0.03, 0, 0.035}, {0.05, 0.035, 0.012}, 0.0);  // a raised nose plate: heading
  for (int k = 0; k < 2; ++k)
    add_box(m.get(), {0, 0, 0.01}, {0.2, 0.014, 0.01}, kPi / 4 + k * kPi / 2);
  for (int k = 0; k < 4; ++k) {
    const double a = kPi / 4 + k * kPi / 2;
    add_disc(m.get(), {0.2 * std::cos(a), 0.2 * std::sin(a), 0.03}, 0.095, 0.012, 20);
  }
  return m;
}

}  // namespace detail

}  // namespace skein::render
