// Test meshes made in code (issue 24's tests in geometry/, sim/, controller/ and cosim/): points on
// an ellipsoid (a Fibonacci lattice), a UV sphere (convex, fast to make at 10⁶ triangles), a torus
// (a ring gate: curved and not convex), a binary STL writer, and the independent exact references
// the tests hold FCL to: point-triangle distance (Ericson), ray parity inside a closed surface and
// the signed distance to a closed surface from the two. Header only; plain Eigen.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace skein::test {

// n points on the ellipsoid centre + diag(semi_axes) · unit sphere, each coordinate rounded to
// float when `as_float` (what a binary STL stores).
inline std::vector<Eigen::Vector3d> ellipsoid_points(int n, const Eigen::Vector3d& semi_axes,
                                                     const Eigen::Vector3d& centre,
                                                     bool as_float = true) {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n;
    const double r = std::sqrt(1.0 - z * z);
    const double phi = M_PI * (1.0 + std::sqrt(5.0)) * (i + 0.5);
    Eigen::Vector3d q =
        centre + Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z).cwiseProduct(semi_axes);
    if (as_float) q = q.cast<float>().cast<double>();
    p.push_back(q);
  }
  return p;
}

// A UV sphere of radius 0.5 m (rings × segments, convex: the vertices lie on one sphere and every
// quad between two rings is planar): about 2·rings·segments triangles, outward.
inline void uv_sphere(int rings, int segments, std::vector<Eigen::Vector3d>& v,
                      std::vector<std::array<int, 3>>& t) {
  v.assign(1, Eigen::Vector3d(0, 0, 0.5));
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double th = M_PI * i / rings, ph = 2 * M_PI * j / segments;
      v.emplace_back(0.5 * std::sin(th) * std::cos(ph), 0.5 * std::sin(th) * std::sin(ph),
                     0.5 * std::cos(th));
    }
  v.emplace_back(0, 0, -0.5);
  const int south = static_cast<int>(v.size()) - 1;
  auto at = [&](int i, int j) { return 1 + (i - 1) * segments + (j % segments); };
  t.clear();
  for (int j = 0; j < segments; ++j) {
    t.push_back({0, at(1, j), at(1, j + 1)});
    t.push_back({south, at(rings - 1, j + 1), at(rings - 1, j)});
  }
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      t.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      t.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
}

// A binary STL of the triangles (float coordinates, zero normals); with `alternate_winding` every
// other triangle is written reversed (a CAD export whose faces are not consistently wound).
inline void write_binary_stl(const std::filesystem::path& file,
                             const std::vector<Eigen::Vector3d>& v,
                             const std::vector<std::array<int, 3>>& t,
                             bool alternate_winding = false) {
  std::ofstream f(file, std::ios::binary);
  const std::string header(80, ' ');
  f.write(header.data(), 80);
  const auto n = static_cast<uint32_t>(t.size());
  f.write(reinterpret_cast<const char*>(&n), 4);
  std::vector<char> buf(t.size() * 50, 0);
  char* p = buf.data();
  for (std::size_t k = 0; k < t.size(); ++k) {
    std::array<int, 3> tr = t[k];
    if (alternate_winding && k % 2 == 1) std::swap(tr[1], tr[2]);
    float rec[12] = {0, 0, 0};
    for (int c = 0; c < 3; ++c)
      for (int d = 0; d < 3; ++d)
        rec[3 + 3 * c + d] = static_cast<float>(v[static_cast<std::size_t>(tr[c])](d));
    std::memcpy(p, rec, sizeof rec);
    p += 50;  // 48 bytes of floats, 2 attribute bytes (zero)
  }
  f.write(buf.data(), static_cast<std::streamsize>(buf.size()));
}

// A torus of m × k quads (2 triangles each), outward: major radius R about the axis through
// `centre` along `axis` (0 = x, 1 = y, 2 = z), tube radius r.
inline void torus(int m, int k, double R, double r, const Eigen::Vector3d& centre, int axis,
                  std::vector<Eigen::Vector3d>& v, std::vector<std::array<int, 3>>& t) {
  v.clear();
  t.clear();
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < k; ++b) {
      const double u = 2 * M_PI * a / m, w = 2 * M_PI * b / k;
      // in the frame where the axis is z: ((R + r cos w) cos u, (R + r cos w) sin u, r sin w)
      const Eigen::Vector3d q((R + r * std::cos(w)) * std::cos(u),
                              (R + r * std::cos(w)) * std::sin(u), r * std::sin(w));
      // a cyclic permutation keeps the orientation: the axis coordinate goes to `axis`
      Eigen::Vector3d p;
      for (int c = 0; c < 3; ++c) p((axis + 1 + c) % 3) = q(c);
      v.push_back(centre + p);
    }
  auto id = [&](int a, int b) { return (a % m) * k + (b % k); };
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < k; ++b) {
      t.push_back({id(a, b), id(a + 1, b), id(a + 1, b + 1)});
      t.push_back({id(a, b), id(a + 1, b + 1), id(a, b + 1)});
    }
}

// Exact distance from p to the triangle (a, b, c) (Ericson, Real-Time Collision Detection
// §5.1.5).
inline double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                      const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

// Does the ray from o along d cross triangle (a, b, c)? (Möller–Trumbore, t > 0)
inline bool ray_hits(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& a,
                     const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a, p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-300) return false;
  const Eigen::Vector3d s = o - a;
  const double u = s.dot(p) / det;
  if (u < 0 || u > 1) return false;
  const Eigen::Vector3d q = s.cross(e1);
  const double w = d.dot(q) / det;
  if (w < 0 || u + w > 1) return false;
  return e2.dot(q) / det > 0;
}

// Point in a closed surface by the parity of crossings along three random directions (majority,
// so a ray through an edge cannot decide alone).
inline bool inside_by_parity(const std::vector<Eigen::Vector3d>& v,
                             const std::vector<std::array<int, 3>>& t, const Eigen::Vector3d& p,
                             std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  int votes = 0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    int hits = 0;
    for (const auto& tr : t) hits += ray_hits(p, d, v[tr[0]], v[tr[1]], v[tr[2]]) ? 1 : 0;
    votes += hits % 2;
  }
  return votes >= 2;
}

// Unsigned distance from p to the surface: the nearest of every triangle.
inline double distance_to_surface(const std::vector<Eigen::Vector3d>& v,
                                  const std::vector<std::array<int, 3>>& t,
                                  const Eigen::Vector3d& p) {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& tr : t)
    d = std::min(d, point_triangle_distance(p, v[tr[0]], v[tr[1]], v[tr[2]]));
  return d;
}

// Signed distance from p to the solid a closed surface bounds (negative inside).
inline double signed_distance_to_solid(const std::vector<Eigen::Vector3d>& v,
                                       const std::vector<std::array<int, 3>>& t,
                                       const Eigen::Vector3d& p, std::mt19937_64& rng) {
  const double d = distance_to_surface(v, t, p);
  return inside_by_parity(v, t, p, rng) ? -d : d;
}

}  // namespace skein::test
