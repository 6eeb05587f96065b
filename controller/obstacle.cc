#include "controller/obstacle.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "controller/errors.h"

namespace skein::controller {

namespace {

// The axis-aligned supporting halfspaces the face list lacks (obstacle.h, bevel_faces); the
// vertices are the shape's (3D) or its footprint's (2D), fixed-size vectors of the spec's dims.
template <class Vertices>
void add_bevel_faces(ObstacleSpec& o, const Vertices& vertices) {
  const int d = static_cast<int>(o.A.cols());
  if (vertices.empty()) return;
  for (int k = 0; k < d; ++k) {
    for (const double sign : {1.0, -1.0}) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(d);
      e(k) = sign;
      bool have = false;
      for (int r = 0; r < o.A.rows() && !have; ++r) have = o.A.row(r).dot(e) > 1.0 - 1e-9;
      if (have) continue;
      double h = -std::numeric_limits<double>::infinity();
      for (const auto& v : vertices) h = std::max(h, e.dot(v));
      o.A.conservativeResize(o.A.rows() + 1, Eigen::NoChange);
      o.b.conservativeResize(o.b.size() + 1);
      o.A.row(o.A.rows() - 1) = e.transpose();
      o.b(o.b.size() - 1) = h;
    }
  }
}

// Weighted spherical k-means of the unit rows of N (weights w ≥ 0) into K unit directions:
// farthest-point seeds (the heaviest normal first, then each time the normal least aligned with
// the chosen ones), then Lloyd passes (each normal to its most aligned direction, each direction
// the normalised weighted sum of its normals). O(passes · K · rows), the alignments taken a block
// of rows at a time (no m × K matrix, no temporary per row).
Eigen::MatrixXd kmeans_directions(const Eigen::MatrixXd& N, const Eigen::VectorXd& w, int K) {
  const Eigen::Index m = N.rows(), d = N.cols();
  Eigen::MatrixXd C(K, d);
  Eigen::Index first = 0;
  w.maxCoeff(&first);
  C.row(0) = N.row(first);
  Eigen::VectorXd best = N * C.row(0).transpose();
  for (int k = 1; k < K; ++k) {
    Eigen::Index far = 0;
    best.minCoeff(&far);
    C.row(k) = N.row(far);
    best = best.cwiseMax(N * C.row(k).transpose());
  }
  constexpr int kPasses = 6;
  constexpr Eigen::Index kBlock = 4096;
  Eigen::MatrixXd aligned;  // kBlock × K
  for (int pass = 0; pass < kPasses; ++pass) {
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(K, d);
    for (Eigen::Index i0 = 0; i0 < m; i0 += kBlock) {
      const Eigen::Index n = std::min(kBlock, m - i0);
      aligned.noalias() = N.middleRows(i0, n) * C.transpose();
      for (Eigen::Index r = 0; r < n; ++r) {
        Eigen::Index k = 0;
        aligned.row(r).maxCoeff(&k);
        sum.row(k) += w(i0 + r) * N.row(i0 + r);
      }
    }
    for (int k = 0; k < K; ++k)
      if (sum.row(k).norm() > 0) C.row(k) = sum.row(k).normalized();  // an empty cluster stays
  }
  return C;
}

// The directions once each (two clusters may converge on one).
Eigen::MatrixXd distinct_rows(const Eigen::MatrixXd& C) {
  std::vector<Eigen::Index> keep;
  for (Eigen::Index k = 0; k < C.rows(); ++k) {
    bool dup = false;
    for (Eigen::Index j : keep) dup = dup || C.row(j).dot(C.row(k)) > 1.0 - 1e-12;
    if (!dup) keep.push_back(k);
  }
  Eigen::MatrixXd out(static_cast<Eigen::Index>(keep.size()), C.cols());
  for (std::size_t i = 0; i < keep.size(); ++i)
    out.row(static_cast<Eigen::Index>(i)) = C.row(keep[i]);
  return out;
}

// Exact support values h(a_k) = max over the points (rows of P) of a_k' p.
Eigen::VectorXd support_values(const Eigen::MatrixXd& A, const Eigen::MatrixXd& P) {
  Eigen::VectorXd b(A.rows());
  for (Eigen::Index k = 0; k < A.rows(); ++k) b(k) = (P * A.row(k).transpose()).maxCoeff();
  return b;
}

// The axis directions ±e_k and K − 2d clustered ones: bounded whatever the clusters.
Eigen::MatrixXd with_axes(const Eigen::MatrixXd& N, const Eigen::VectorXd& w, int K) {
  const Eigen::Index d = N.cols();
  Eigen::MatrixXd C(K, d);
  C.topRows(2 * d).setZero();
  for (Eigen::Index k = 0; k < d; ++k) {
    C(2 * k, k) = 1.0;
    C(2 * k + 1, k) = -1.0;
  }
  if (K > 2 * d) C.bottomRows(K - 2 * d) = kmeans_directions(N, w, K - 2 * d);
  return C;
}

// A planar polygon's corners (CCW) from supporting half-planes that bound it: each row supports
// the same convex set, so consecutive rows by angle meet in its corners (a row between two others
// cuts their corner or passes through it, never misses it). std::nullopt if a gap is ≥ π.
std::optional<std::vector<Eigen::Vector2d>> halfplane_polygon(const Eigen::MatrixXd& A,
                                                              const Eigen::VectorXd& b) {
  std::vector<std::pair<double, Eigen::Index>> by_angle;
  for (Eigen::Index k = 0; k < A.rows(); ++k)
    by_angle.emplace_back(std::atan2(A(k, 1), A(k, 0)), k);
  std::sort(by_angle.begin(), by_angle.end());
  const std::size_t n = by_angle.size();
  std::vector<Eigen::Vector2d> out;
  for (std::size_t i = 0; i < n; ++i) {
    const auto [t0, r0] = by_angle[i];
    const auto [t1, r1] = by_angle[(i + 1) % n];
    double gap = t1 - t0;
    if (gap <= 0) gap += 2 * M_PI;
    if (gap >= M_PI - 1e-9) return std::nullopt;
    Eigen::Matrix2d M;
    M << A(r0, 0), A(r0, 1), A(r1, 0), A(r1, 1);
    out.push_back(M.inverse() * Eigen::Vector2d(b(r0), b(r1)));
  }
  return out;
}

double polygon_area(const std::vector<Eigen::Vector2d>& v) {
  double a2 = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Eigen::Vector2d& p = v[i];
    const Eigen::Vector2d& q = v[(i + 1) % v.size()];
    a2 += p.x() * q.y() - p.y() * q.x();
  }
  return 0.5 * std::abs(a2);
}

// Distance from q to a convex polygon (CCW corners): 0 inside.
double polygon_distance(const std::vector<Eigen::Vector2d>& v, const Eigen::Vector2d& q) {
  bool inside = v.size() >= 3;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Eigen::Vector2d& a = v[i];
    const Eigen::Vector2d e = v[(i + 1) % v.size()] - a;
    const double cross = e.x() * (q - a).y() - e.y() * (q - a).x();
    if (cross < 0) inside = false;
    const double len2 = e.squaredNorm();
    const double t = len2 > 0 ? std::clamp((q - a).dot(e) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (a + t * e - q).norm());
  }
  return inside ? 0.0 : best;
}

// 3D: the outer approximation of `shape` with ≤ K faces (obstacle.h, max_faces).
void bound_faces_3d(ObstacleSpec& o, const geometry::ConvexPolytope& shape, int K) {
  const Eigen::Index F = shape.A().rows();
  Eigen::VectorXd w(F);
  for (Eigen::Index f = 0; f < F; ++f) {
    const auto& face = shape.face_vertices()[static_cast<std::size_t>(f)];
    Eigen::Vector3d area2 = Eigen::Vector3d::Zero();
    for (std::size_t k = 1; k + 1 < face.size(); ++k)
      area2 += (shape.vertices()[face[k]] - shape.vertices()[face[0]])
                   .cross(shape.vertices()[face[k + 1]] - shape.vertices()[face[0]]);
    w(f) = 0.5 * area2.norm();
  }
  Eigen::MatrixXd P(static_cast<Eigen::Index>(shape.vertices().size()), 3);
  for (std::size_t i = 0; i < shape.vertices().size(); ++i)
    P.row(static_cast<Eigen::Index>(i)) = shape.vertices()[i].transpose();
  std::optional<geometry::ConvexPolytope> outer;
  for (const bool axes : {false, true}) {
    o.A = distinct_rows(axes ? with_axes(shape.A(), w, K) : kmeans_directions(shape.A(), w, K));
    o.b = support_values(o.A, P);
    try {
      // bounded iff the half-spaces' intersection is a solid around the shape's centroid
      outer = geometry::ConvexPolytope::from_halfspaces(o.A, o.b, shape.centroid());
      break;
    } catch (const std::invalid_argument&) {
      if (axes) throw;  // the box rows always bound: not reached for a solid shape
    }
  }
  FaceBound fb;
  fb.exact_faces = static_cast<int>(F);
  fb.faces = static_cast<int>(o.A.rows());
  fb.exact_size = shape.volume();
  fb.size = outer->volume();
  for (const auto& v : outer->vertices())
    fb.clearance_given_m = std::max(fb.clearance_given_m, shape.signed_distance(v));
  o.bounded = fb;
}

// 2D: the outer approximation of the footprint (CCW corners) with ≤ K edges.
void bound_faces_2d(ObstacleSpec& o, const std::vector<Eigen::Vector2d>& corners, int K) {
  const std::size_t n = corners.size();
  Eigen::MatrixXd N(static_cast<Eigen::Index>(n), 2);
  Eigen::VectorXd w(static_cast<Eigen::Index>(n));
  Eigen::MatrixXd P(static_cast<Eigen::Index>(n), 2);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d e = corners[(i + 1) % n] - corners[i];
    const auto r = static_cast<Eigen::Index>(i);
    w(r) = e.norm();
    N.row(r) =
        w(r) > 0 ? Eigen::RowVector2d(e.y() / w(r), -e.x() / w(r)) : Eigen::RowVector2d(1, 0);
    P.row(r) = corners[i].transpose();
  }
  std::optional<std::vector<Eigen::Vector2d>> outer;
  for (const bool axes : {false, true}) {
    o.A = distinct_rows(axes ? with_axes(N, w, K) : kmeans_directions(N, w, K));
    o.b = support_values(o.A, P);
    outer = halfplane_polygon(o.A, o.b);
    if (outer) break;
  }
  FaceBound fb;
  fb.exact_faces = static_cast<int>(n);
  fb.faces = static_cast<int>(o.A.rows());
  fb.exact_size = polygon_area(corners);
  fb.size = polygon_area(*outer);
  for (const auto& v : *outer)
    fb.clearance_given_m = std::max(fb.clearance_given_m, polygon_distance(corners, v));
  o.bounded = fb;
}

}  // namespace

ObstacleSpec obstacle_from_polytope(std::string name, const geometry::ConvexPolytope& shape,
                                    int dims, bool known_in_advance, double altitude_m,
                                    double band_half_height_m, bool bevel_faces, int max_faces) {
  const std::string where = "obstacle_from_polytope('" + name + "')";
  if (dims != 2 && dims != 3) throw_invalid(where + ".dims", dims, "must be 2 or 3");
  if (max_faces != 0 && max_faces < 2 * dims)
    throw_invalid(where + ".max_faces", max_faces,
                  "must be 0 (no bound) or at least " + std::to_string(2 * dims) +
                      " (a box: the fallback that always bounds)");
  ObstacleSpec o;
  o.name = std::move(name);
  o.known_in_advance = known_in_advance;
  if (dims == 3) {
    if (max_faces > 0 && shape.num_faces() > max_faces) {
      bound_faces_3d(o, shape, max_faces);
    } else {
      o.A = shape.A();
      o.b = shape.b();
    }
    if (bevel_faces) add_bevel_faces(o, shape.vertices());
    return o;
  }
  if (!std::isfinite(altitude_m))
    throw_invalid(where + ".altitude_m", altitude_m, "must be finite");
  if (!(band_half_height_m >= 0.0) || !std::isfinite(band_half_height_m))
    throw_invalid(where + ".band_half_height_m", band_half_height_m, "must be finite and >= 0");
  // planar: every point of the obstacle a vehicle centred in [alt − h, alt + h] could reach is in
  // the footprint's projection, so avoiding the footprint (inflated by the radius) avoids the
  // solid.
  const std::optional<geometry::FacesXY> f =
      shape.footprint_xy(altitude_m - band_half_height_m, altitude_m + band_half_height_m);
  if (!f) {
    o.present = false;
    o.A.resize(0, 2);
    o.b.resize(0);
    return o;
  }
  if (max_faces > 0 && f->A.rows() > max_faces && f->vertices_xy_m.size() >= 3) {
    bound_faces_2d(o, f->vertices_xy_m, max_faces);
  } else {
    o.A = f->A;
    o.b = f->b;
  }
  if (bevel_faces) add_bevel_faces(o, f->vertices_xy_m);
  return o;
}

ControllerObstacle to_controller_obstacle(const ObstacleSpec& s, int dims, double /*altitude*/,
                                          size_t index) {
  const std::string where = "obstacles[" + std::to_string(index) + "] ('" + s.name + "')";
  ControllerObstacle o;
  o.name = s.name;
  o.known_in_advance = s.known_in_advance;
  if (!s.present) {
    // outside the altitude band: nothing to avoid (the rows, if any, are not used)
    o.present = false;
    o.A.resize(0, dims);
    o.b.resize(0);
    return o;
  }
  if (s.A.rows() == 0 || s.A.rows() != s.b.size() || !s.A.allFinite() || !s.b.allFinite())
    throw_invalid(where + ".A",
                  std::to_string(s.A.rows()) + "×" + std::to_string(s.A.cols()) + ", b " +
                      std::to_string(s.b.size()),
                  "A must be faces×dims and b faces, finite");
  if (s.A.cols() != dims) {
    std::string hint;
    if (dims == 2 && s.A.cols() == 3)
      hint =
          " (a planar run needs the obstacle's 2D footprint over the altitude band: build the spec "
          "with "
          "obstacle_from_polytope(name, polytope, 2, known, altitude_m, band_half_height_m))";
    throw_invalid(where + ".A.cols()", s.A.cols(),
                  "controller dims = " + std::to_string(dims) + hint);
  }
  o.A = s.A;
  o.b = s.b;
  for (int r = 0; r < o.A.rows(); ++r) {
    const double nr = o.A.row(r).norm();
    if (std::abs(nr - 1.0) > 1e-6)
      throw_invalid(where + ".A.row(" + std::to_string(r) + ").norm()", nr, "must be 1");
  }
  return o;
}

}  // namespace skein::controller
