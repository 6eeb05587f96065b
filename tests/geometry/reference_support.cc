#include "tests/geometry/reference_support.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <filesystem>
#include <limits>
#include <set>

namespace skein::geometry::test {

RefShape make_ref_shape(const TriangleMesh& mesh) {
  RefShape s;
  s.vertices = mesh.vertices_m;
  s.triangles = mesh.triangles;
  std::set<std::pair<int, int>> edges;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d n =
        (s.vertices[t[1]] - s.vertices[t[0]]).cross(s.vertices[t[2]] - s.vertices[t[0]]);
    s.face_normals.push_back(n.normalized());
    for (int k = 0; k < 3; ++k) {
      int a = t[k], b = t[(k + 1) % 3];
      if (a > b) std::swap(a, b);
      edges.insert({a, b});
    }
  }
  s.edges.assign(edges.begin(), edges.end());
  return s;
}

RefShape transformed(const RefShape& s, const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  RefShape o = s;
  for (auto& v : o.vertices) v = p + R * v;
  for (auto& n : o.face_normals) n = R * n;
  return o;
}

// Ericson, Real-Time Collision Detection, 5.1.5.
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Ericson 5.1.9, clamped.
double segment_segment_distance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                                const Eigen::Vector3d& p2, const Eigen::Vector3d& q2) {
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  const double eps = 1e-300;
  if (a <= eps && e <= eps) return r.norm();
  if (a <= eps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= eps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      s = denom > 1e-18 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p1 + d1 * s) - (p2 + d2 * t)).norm();
}

double ref_point_signed_distance(const RefShape& s, const Eigen::Vector3d& p) {
  double d = std::numeric_limits<double>::infinity();
  bool inside = true;
  for (std::size_t i = 0; i < s.triangles.size(); ++i) {
    const auto& t = s.triangles[i];
    d = std::min(
        d, (p - closest_point_on_triangle(p, s.vertices[t[0]], s.vertices[t[1]], s.vertices[t[2]]))
               .norm());
    if (s.face_normals[i].dot(p - s.vertices[t[0]]) > 0) inside = false;
  }
  return inside ? -d : d;
}

namespace {
double support(const RefShape& s, const Eigen::Vector3d& u) {
  double h = -std::numeric_limits<double>::infinity();
  for (const auto& v : s.vertices) h = std::max(h, u.dot(v));
  return h;
}
}  // namespace

double ref_convex_signed_distance(const RefShape& a, const RefShape& b) {
  // SAT over the candidate facet normals of the Minkowski difference A - B:
  // overlap(u) = h_A(u) + h_B(-u); the sets intersect iff overlap >= 0 on every candidate, and
  // then the penetration depth is the smallest overlap.
  std::vector<Eigen::Vector3d> axes;
  for (const auto& n : a.face_normals) axes.push_back(n);
  for (const auto& n : b.face_normals) axes.push_back(-n);
  for (const auto& [i, j] : a.edges) {
    const Eigen::Vector3d ea = a.vertices[j] - a.vertices[i];
    for (const auto& [k, l] : b.edges) {
      const Eigen::Vector3d c = ea.cross(b.vertices[l] - b.vertices[k]);
      const double n = c.norm();
      if (n < 1e-12 * ea.norm()) continue;
      axes.push_back(c / n);
      axes.push_back(-c / n);
    }
  }
  double min_overlap = std::numeric_limits<double>::infinity();
  for (const auto& u : axes) min_overlap = std::min(min_overlap, support(a, u) + support(b, -u));
  if (min_overlap >= 0) return -min_overlap;

  // disjoint: the closest pair lies on a vertex-triangle or an edge-edge pair of features
  double d = std::numeric_limits<double>::infinity();
  for (const auto& v : a.vertices) {
    for (const auto& t : b.triangles) {
      d = std::min(d, (v - closest_point_on_triangle(v, b.vertices[t[0]], b.vertices[t[1]],
                                                     b.vertices[t[2]]))
                          .norm());
    }
  }
  for (const auto& v : b.vertices) {
    for (const auto& t : a.triangles) {
      d = std::min(d, (v - closest_point_on_triangle(v, a.vertices[t[0]], a.vertices[t[1]],
                                                     a.vertices[t[2]]))
                          .norm());
    }
  }
  for (const auto& [i, j] : a.edges) {
    for (const auto& [k, l] : b.edges) {
      d = std::min(
          d, segment_segment_distance(a.vertices[i], a.vertices[j], b.vertices[k], b.vertices[l]));
    }
  }
  return d;
}

Eigen::Matrix3d random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return q.toRotationMatrix();
}

std::vector<std::string> asset_files() {
  std::vector<std::string> out;
  for (const auto& e :
       std::filesystem::recursive_directory_iterator(std::string(SKEIN_SOURCE_DIR) + "/assets")) {
    const auto ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".obj" || ext == ".stl" || ext == ".ply"))
      out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string asset(const std::string& name) {
  return std::string(SKEIN_SOURCE_DIR) + "/assets/" + name;
}

}  // namespace skein::geometry::test
