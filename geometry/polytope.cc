// Convex polytopes: V- and H-representation kept together (paper App. A). Construction goes
// through one path: extreme points -> Qhull -> facet planes merged into geometric faces ->
// vertices filtered to true corners -> faces ordered counter-clockwise. Everything else
// (transform, inflation) either maps both representations exactly or rebuilds through it. The
// planar views (faces_xy, footprint_xy) are in polytope_footprint.cc.
#include "geometry/polytope.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "geometry/hull_internal.h"
#include "geometry/polytope_internal.h"

namespace skein::geometry {
namespace {

std::string vec_str(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s.precision(17);
  s << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return s.str();
}

void check_points(const std::vector<Eigen::Vector3d>& pts, const char* what) {
  if (pts.size() < 4) {
    throw std::invalid_argument(std::string(what) + ": need at least 4 points, got " +
                                std::to_string(pts.size()));
  }
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!pts[i].allFinite()) {
      throw std::invalid_argument(std::string(what) + ": point " + std::to_string(i) +
                                  " is not finite " + vec_str(pts[i]));
    }
  }
  // Affine rank: the smallest singular value of the centred points against the largest.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::MatrixXd M(pts.size(), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) M.row(i) = (pts[i] - mean).transpose();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(M);
  const Eigen::Vector3d s = svd.singularValues();
  if (!(s(0) > 0.0) || s(2) <= 1e-9 * s(0)) {
    std::ostringstream msg;
    msg << what << ": the " << pts.size()
        << " points span no volume (coplanar or collinear; singular values " << s(0) << ", " << s(1)
        << ", " << s(2) << ")";
    throw std::invalid_argument(msg.str());
  }
}

}  // namespace

namespace internal {

double length_scale(const std::vector<Eigen::Vector3d>& pts) {
  Eigen::AlignedBox3d box;
  for (const auto& p : pts) box.extend(p);
  return std::max(1e-3, box.diagonal().norm());
}

}  // namespace internal

using internal::length_scale;

ConvexPolytope ConvexPolytope::from_points(const std::vector<Eigen::Vector3d>& points_m) {
  check_points(points_m, "ConvexPolytope::from_points");
  return from_hull_points(points_m);
}

ConvexPolytope ConvexPolytope::from_mesh(const TriangleMesh& mesh) {
  check_points(mesh.vertices_m, "ConvexPolytope::from_mesh");
  return from_hull_points(mesh.vertices_m);
}

ConvexPolytope ConvexPolytope::from_mesh_hull(const TriangleMesh& mesh,
                                              const internal::RawHull& raw,
                                              const std::string& qhull_error) {
  check_points(mesh.vertices_m, "ConvexPolytope::from_mesh");
  if (!qhull_error.empty()) throw std::invalid_argument(qhull_error);
  return from_raw_hull(mesh.vertices_m, raw);
}

ConvexPolytope ConvexPolytope::from_hull_points(const std::vector<Eigen::Vector3d>& points_m) {
  return from_raw_hull(points_m, internal::qhull_3d(points_m));
}

bool ConvexPolytope::faces_close() const {
  std::map<std::pair<int, int>, int> count;
  std::vector<char> used(vertices_m_.size(), 0);
  for (const auto& f : faces_)
    for (std::size_t i = 0; i < f.size(); ++i) {
      const int a = f[i], b = f[(i + 1) % f.size()];
      ++count[{std::min(a, b), std::max(a, b)}];
      used[static_cast<std::size_t>(a)] = 1;
    }
  for (const auto& [e, c] : count)
    if (c != 2) return false;
  return std::all_of(used.begin(), used.end(), [](char u) { return u != 0; });
}

ConvexPolytope ConvexPolytope::from_raw_hull(const std::vector<Eigen::Vector3d>& points_m,
                                             const internal::RawHull& raw) {
  if (raw.normals.size() > kScanFacets) return from_hull_adjacency(raw);
  ConvexPolytope P = from_hull_scan(points_m, raw);
  if (!P.faces_close() && raw.facet_vertices.size() == raw.normals.size())
    return from_hull_adjacency(raw);
  return P;
}

ConvexPolytope ConvexPolytope::from_hull_scan(const std::vector<Eigen::Vector3d>& points_m,
                                              const internal::RawHull& raw) {
  const double tol = 1e-9 * length_scale(points_m);

  // merge facets lying in the same plane (Qhull merges within its precision, this catches the
  // rest): same unit normal and same offset.
  ConvexPolytope P;
  std::vector<Eigen::Vector3d> normals;
  std::vector<double> offsets;
  for (std::size_t f = 0; f < raw.normals.size(); ++f) {
    Eigen::Vector3d n = raw.normals[f].normalized();
    const double o = raw.offsets[f] / raw.normals[f].norm();
    bool merged = false;
    for (std::size_t g = 0; g < normals.size(); ++g) {
      if (normals[g].dot(n) > 1.0 - 1e-10 && std::abs(offsets[g] - o) <= tol) {
        merged = true;
        break;
      }
    }
    if (!merged) {
      normals.push_back(n);
      offsets.push_back(o);
    }
  }
  // re-fit each face plane's offset to the support value of the hull vertices, so that every
  // vertex satisfies A v <= b exactly up to rounding and the faces touch the hull.
  for (std::size_t g = 0; g < normals.size(); ++g) {
    double h = -std::numeric_limits<double>::infinity();
    for (const auto& v : raw.vertices) h = std::max(h, normals[g].dot(v));
    offsets[g] = h;
  }

  // keep only true corners (on >= 3 faces with independent normals), deduplicated.
  std::vector<Eigen::Vector3d> corners;
  for (const auto& v : raw.vertices) {
    Eigen::MatrixXd N(0, 3);
    std::vector<Eigen::Vector3d> on;
    for (std::size_t g = 0; g < normals.size(); ++g) {
      if (std::abs(normals[g].dot(v) - offsets[g]) <= tol) on.push_back(normals[g]);
    }
    if (on.size() < 3) continue;
    Eigen::MatrixXd M(on.size(), 3);
    for (std::size_t i = 0; i < on.size(); ++i) M.row(i) = on[i].transpose();
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(M);
    if (svd.singularValues()(2) < 1e-7) continue;  // on an edge or inside a face
    bool dup = false;
    for (const auto& c : corners) {
      if ((c - v).norm() <= tol) {
        dup = true;
        break;
      }
    }
    if (!dup) corners.push_back(v);
  }

  // a solid has at least 4 faces and 4 corners; fewer means Qhull met a (nearly) flat or
  // degenerate point set it did not refuse itself (found by the mesh fuzz target: a prism with
  // coordinates at 7e-17 gave a hull without faces, and signed_distance() then read no rows)
  if (normals.size() < 4 || corners.size() < 4)
    throw std::invalid_argument("ConvexPolytope: the hull of " + std::to_string(points_m.size()) +
                                " points has " + std::to_string(normals.size()) + " faces and " +
                                std::to_string(corners.size()) +
                                " corners; a solid needs at least 4 of each (flat or degenerate "
                                "point set)");
  P.A_.resize(static_cast<Eigen::Index>(normals.size()), 3);
  P.b_.resize(static_cast<Eigen::Index>(normals.size()));
  for (std::size_t g = 0; g < normals.size(); ++g) {
    P.A_.row(static_cast<Eigen::Index>(g)) = normals[g].transpose();
    P.b_(static_cast<Eigen::Index>(g)) = offsets[g];
  }
  P.vertices_m_ = std::move(corners);
  P.finish();
  return P;
}

// A large hull (a scanned rock, a 1 M-triangle export) through Qhull's own adjacency: each
// facet's vertices are Qhull's, so nothing is searched over every vertex or face (the scan of
// from_hull_points is O(F·V): minutes at 10⁵ faces). Qhull has already merged the facets that are
// coplanar within its precision; each offset is re-fitted to its own vertices' support value
// (the face touches the hull), and every Qhull vertex is a corner (it lies on ≥ 3 facets).
ConvexPolytope ConvexPolytope::from_hull_adjacency(const internal::RawHull& raw) {
  ConvexPolytope P;
  const auto F = static_cast<Eigen::Index>(raw.normals.size());
  P.A_.resize(F, 3);
  P.b_.resize(F);
  std::vector<std::vector<int>> faces;
  faces.reserve(raw.normals.size());
  for (Eigen::Index f = 0; f < F; ++f) {
    const auto fi = static_cast<std::size_t>(f);
    const Eigen::Vector3d n = raw.normals[fi].normalized();
    double h = -std::numeric_limits<double>::infinity();
    for (int i : raw.facet_vertices[fi])
      h = std::max(h, n.dot(raw.vertices[static_cast<std::size_t>(i)]));
    P.A_.row(f) = n.transpose();
    P.b_(f) = h;
    faces.push_back(raw.facet_vertices[fi]);
  }
  P.vertices_m_ = raw.vertices;
  P.finish_faces(std::move(faces));
  return P;
}

void ConvexPolytope::finish() {
  const double tol = 1e-9 * length_scale(vertices_m_);
  // faces: the vertices on each plane. Planes touching the hull in fewer than 3 corners are
  // redundant (an edge or a vertex), drop.
  std::vector<std::vector<int>> faces;
  std::vector<Eigen::Index> kept_rows;
  for (Eigen::Index f = 0; f < A_.rows(); ++f) {
    const Eigen::Vector3d n = A_.row(f).transpose();
    std::vector<int> on;
    for (std::size_t i = 0; i < vertices_m_.size(); ++i) {
      if (std::abs(n.dot(vertices_m_[i]) - b_(f)) <= tol) on.push_back(static_cast<int>(i));
    }
    if (on.size() < 3) continue;
    faces.push_back(std::move(on));
    kept_rows.push_back(f);
  }
  Eigen::MatrixXd A(static_cast<Eigen::Index>(kept_rows.size()), 3);
  Eigen::VectorXd b(static_cast<Eigen::Index>(kept_rows.size()));
  for (std::size_t k = 0; k < kept_rows.size(); ++k) {
    A.row(static_cast<Eigen::Index>(k)) = A_.row(kept_rows[k]);
    b(static_cast<Eigen::Index>(k)) = b_(kept_rows[k]);
  }
  A_ = std::move(A);
  b_ = std::move(b);
  finish_faces(std::move(faces));
}

void ConvexPolytope::finish_faces(std::vector<std::vector<int>> faces_on) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& v : vertices_m_) mean += v;
  mean /= static_cast<double>(vertices_m_.size());
  // each face's vertices sorted by angle around the face's mean, seen from +a_f
  for (std::size_t f = 0; f < faces_on.size(); ++f) {
    std::vector<int>& on = faces_on[f];
    const Eigen::Vector3d n = A_.row(static_cast<Eigen::Index>(f)).transpose();
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int i : on) c += vertices_m_[i];
    c /= static_cast<double>(on.size());
    // an orthonormal frame (u, w) in the face plane with u x w = n, so increasing angle is CCW
    // seen from outside.
    Eigen::Vector3d u = (vertices_m_[on[0]] - c);
    u = (u - n * n.dot(u)).normalized();
    const Eigen::Vector3d w = n.cross(u);
    std::vector<std::pair<double, int>> ang;
    ang.reserve(on.size());
    for (int i : on) {
      const Eigen::Vector3d d = vertices_m_[i] - c;
      ang.emplace_back(std::atan2(d.dot(w), d.dot(u)), i);
    }
    std::sort(ang.begin(), ang.end());
    for (std::size_t k = 0; k < ang.size(); ++k) on[k] = ang[k].second;
  }
  faces_ = std::move(faces_on);

  // volume and centroid from tetrahedra (mean, fan triangle): the mean is inside.
  double vol = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (const auto& face : faces_) {
    for (std::size_t k = 1; k + 1 < face.size(); ++k) {
      const Eigen::Vector3d& p0 = vertices_m_[face[0]];
      const Eigen::Vector3d& p1 = vertices_m_[face[k]];
      const Eigen::Vector3d& p2 = vertices_m_[face[k + 1]];
      const double v6 = (p0 - mean).dot((p1 - mean).cross(p2 - mean));
      vol += v6 / 6.0;
      moment += (v6 / 6.0) * (mean + p0 + p1 + p2) / 4.0;
    }
  }
  volume_m3_ = vol;
  centroid_m_ = vol > 0 ? Eigen::Vector3d(moment / vol) : mean;
  bounds_.setEmpty();
  for (const auto& v : vertices_m_) bounds_.extend(v);
}

ConvexPolytope ConvexPolytope::prism(const std::vector<Eigen::Vector2d>& polygon_xy_m,
                                     double z_min_m, double z_max_m) {
  if (!(std::isfinite(z_min_m) && std::isfinite(z_max_m) && z_min_m < z_max_m)) {
    std::ostringstream msg;
    msg << "ConvexPolytope::prism: need finite z_min_m < z_max_m, got z_min_m = " << z_min_m
        << ", z_max_m = " << z_max_m;
    throw std::invalid_argument(msg.str());
  }
  if (polygon_xy_m.size() < 3) {
    throw std::invalid_argument("ConvexPolytope::prism: polygon needs at least 3 points, got " +
                                std::to_string(polygon_xy_m.size()));
  }
  for (std::size_t i = 0; i < polygon_xy_m.size(); ++i) {
    if (!polygon_xy_m[i].allFinite()) {
      throw std::invalid_argument("ConvexPolytope::prism: polygon point " + std::to_string(i) +
                                  " is not finite");
    }
  }
  // 2D hull (monotone chain), then every input point must lie on its boundary: a non-convex
  // polygon is refused here (unlike mesh files, the scenario author typed these numbers).
  std::vector<Eigen::Vector2d> pts = polygon_xy_m;
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  std::size_t k = 0;
  for (const Eigen::Vector2d& p : pts) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k > 0 ? k - 1 : 0);
  double scale = 1e-3;
  for (const auto& p : pts) scale = std::max(scale, (p - pts.front()).norm());
  if (hull.size() < 3) {
    throw std::invalid_argument("ConvexPolytope::prism: polygon points are collinear");
  }
  for (std::size_t i = 0; i < polygon_xy_m.size(); ++i) {
    const Eigen::Vector2d& q = polygon_xy_m[i];
    double dmin = std::numeric_limits<double>::infinity();
    for (std::size_t e = 0; e < hull.size(); ++e) {
      const Eigen::Vector2d a = hull[e], b = hull[(e + 1) % hull.size()];
      const double t = std::clamp((q - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      dmin = std::min(dmin, (a + t * (b - a) - q).norm());
    }
    if (dmin > 1e-9 * scale) {
      std::ostringstream msg;
      msg << "ConvexPolytope::prism: polygon is not convex: point " << i << " (" << q.x() << ", "
          << q.y() << ") lies " << dmin << " m inside the hull of the others";
      throw std::invalid_argument(msg.str());
    }
  }
  std::vector<Eigen::Vector3d> pts3;
  for (const auto& p : hull) {
    pts3.emplace_back(p.x(), p.y(), z_min_m);
    pts3.emplace_back(p.x(), p.y(), z_max_m);
  }
  return from_hull_points(pts3);
}

ConvexPolytope ConvexPolytope::box(const Eigen::Vector3d& lo_m, const Eigen::Vector3d& hi_m) {
  if (!(lo_m.allFinite() && hi_m.allFinite() && (lo_m.array() < hi_m.array()).all())) {
    throw std::invalid_argument(
        "ConvexPolytope::box: need finite lo < hi on every axis, got lo = " + vec_str(lo_m) +
        ", hi = " + vec_str(hi_m));
  }
  std::vector<Eigen::Vector3d> c;
  c.reserve(8);
  for (int i = 0; i < 8; ++i) {
    c.emplace_back((i & 1) ? hi_m.x() : lo_m.x(), (i & 2) ? hi_m.y() : lo_m.y(),
                   (i & 4) ? hi_m.z() : lo_m.z());
  }
  return from_hull_points(c);
}

ConvexPolytope ConvexPolytope::from_halfspaces(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                                               const Eigen::Vector3d& interior_point_m) {
  if (A.cols() != 3 || A.rows() != b.size() || A.rows() < 4) {
    throw std::invalid_argument(
        "ConvexPolytope::from_halfspaces: need A (F x 3, F >= 4) and b (F), got A " +
        std::to_string(A.rows()) + " x " + std::to_string(A.cols()) + ", b " +
        std::to_string(b.size()));
  }
  if (!A.allFinite() || !b.allFinite() || !interior_point_m.allFinite()) {
    throw std::invalid_argument(
        "ConvexPolytope::from_halfspaces: non-finite A, b or interior point");
  }
  // polar duality about the interior point c: face a'p <= b maps to the dual point
  // a / (b - a'c); a facet n'x <= h of the dual hull maps back to the primal vertex c + n / h.
  std::vector<Eigen::Vector3d> dual;
  for (Eigen::Index f = 0; f < A.rows(); ++f) {
    const Eigen::Vector3d a = A.row(f).transpose();
    const double n = a.norm();
    const double slack = (b(f) - a.dot(interior_point_m)) / (n > 0 ? n : 1.0);
    if (!(n > 0) || !(slack > 0)) {
      std::ostringstream msg;
      msg << "ConvexPolytope::from_halfspaces: interior point " << vec_str(interior_point_m)
          << " is not strictly inside row " << f << " (slack " << slack << ")";
      throw std::invalid_argument(msg.str());
    }
    dual.push_back(a / n / slack);
  }
  check_points(dual, "ConvexPolytope::from_halfspaces (dual points; unbounded set?)");
  const internal::RawHull dh = internal::qhull_3d(dual);
  std::vector<Eigen::Vector3d> verts;
  for (std::size_t f = 0; f < dh.normals.size(); ++f) {
    if (!(dh.offsets[f] > 0)) {
      throw std::invalid_argument(
          "ConvexPolytope::from_halfspaces: the half-spaces do not bound a set");
    }
    verts.push_back(interior_point_m + dh.normals[f] / dh.offsets[f]);
  }
  check_points(verts, "ConvexPolytope::from_halfspaces (vertices)");
  return from_hull_points(verts);
}

ConvexPolytope ConvexPolytope::transformed(const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& p_WB,
                                           double scale) const {
  if (!R_WB.allFinite() || !p_WB.allFinite() ||
      (R_WB.transpose() * R_WB - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-9 ||
      std::abs(R_WB.determinant() - 1.0) > 1e-9) {
    throw std::invalid_argument(
        "ConvexPolytope::transformed: R_WB is not a rotation matrix (or p_WB not finite)");
  }
  if (!(scale > 0) || !std::isfinite(scale)) {
    throw std::invalid_argument("ConvexPolytope::transformed: scale must be > 0, got " +
                                std::to_string(scale));
  }
  // both representations map exactly: v' = p + s R v; a' = R a, b' = s b + a'' p.
  ConvexPolytope P = *this;
  for (auto& v : P.vertices_m_) v = p_WB + scale * (R_WB * v);
  P.A_ = A_ * R_WB.transpose();
  P.b_ = scale * b_ + P.A_ * p_WB;
  // renormalise rows against rounding
  for (Eigen::Index f = 0; f < P.A_.rows(); ++f) P.A_.row(f).normalize();
  P.volume_m3_ = volume_m3_ * scale * scale * scale;
  P.centroid_m_ = p_WB + scale * (R_WB * centroid_m_);
  P.bounds_.setEmpty();
  for (const auto& v : P.vertices_m_) P.bounds_.extend(v);
  return P;
}

ConvexPolytope ConvexPolytope::affine_image(const Eigen::Matrix3d& M,
                                            const Eigen::Vector3d& t) const {
  const double det = M.determinant();
  if (!M.allFinite() || !t.allFinite() || !(det > 0)) {
    std::ostringstream msg;
    msg << "ConvexPolytope::affine_image: need a finite M with det M > 0 and a finite t (det "
        << det << ")";
    throw std::invalid_argument(msg.str());
  }
  ConvexPolytope P = *this;
  for (auto& v : P.vertices_m_) v = M * v + t;
  const Eigen::Matrix3d N = M.inverse().transpose();
  for (Eigen::Index f = 0; f < P.A_.rows(); ++f) {
    const Eigen::Vector3d a = (N * A_.row(f).transpose()).normalized();
    double h = -std::numeric_limits<double>::infinity();
    for (int i : P.faces_[static_cast<std::size_t>(f)]) h = std::max(h, a.dot(P.vertices_m_[i]));
    P.A_.row(f) = a.transpose();
    P.b_(f) = h;
  }
  P.volume_m3_ = volume_m3_ * det;
  P.centroid_m_ = M * centroid_m_ + t;  // an affine map keeps the centre of a uniform solid
  P.bounds_.setEmpty();
  for (const auto& v : P.vertices_m_) P.bounds_.extend(v);
  return P;
}

ConvexPolytope ConvexPolytope::inflated(double r_m) const {
  if (!std::isfinite(r_m)) {
    throw std::invalid_argument("ConvexPolytope::inflated: r_m must be finite, got " +
                                std::to_string(r_m));
  }
  if (r_m == 0.0) return *this;
  const Eigen::VectorXd b = b_.array() + r_m;
  ConvexPolytope P = from_halfspaces(A_, b, centroid_m_);
  if (r_m > 0) {
    // outward offsets keep every face a face: keep the exact rows (b + r), recompute the rest
    P.A_ = A_;
    P.b_ = b;
    P.finish();
  }
  return P;
}

double ConvexPolytope::support(const Eigen::Vector3d& c) const { return c.dot(support_point(c)); }

const Eigen::Vector3d& ConvexPolytope::support_point(const Eigen::Vector3d& c) const {
  std::size_t best = 0;
  double h = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < vertices_m_.size(); ++i) {
    const double d = c.dot(vertices_m_[i]);
    if (d > h) {
      h = d;
      best = i;
    }
  }
  return vertices_m_[best];
}

bool ConvexPolytope::contains(const Eigen::Vector3d& p_m, double tol_m) const {
  return ((A_ * p_m - b_).maxCoeff() <= tol_m);
}

Eigen::Vector3d ConvexPolytope::closest_point(const Eigen::Vector3d& p) const {
  if (contains(p, 0.0)) return p;
  // outside: the closest point is on the boundary, on some face polygon (interior, edge or vertex).
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_q = p;
  for (std::size_t f = 0; f < faces_.size(); ++f) {
    const Eigen::Vector3d n = A_.row(static_cast<Eigen::Index>(f)).transpose();
    const double h = n.dot(p) - b_(static_cast<Eigen::Index>(f));
    if (h <= 0) continue;  // p is behind this face: another face (or its edge) is closer
    const Eigen::Vector3d q = p - h * n;
    const auto& face = faces_[f];
    bool inside = true;
    for (std::size_t k = 0; k < face.size(); ++k) {
      const Eigen::Vector3d& a = vertices_m_[face[k]];
      const Eigen::Vector3d& c = vertices_m_[face[(k + 1) % face.size()]];
      if (n.cross(c - a).dot(q - a) < 0) {
        inside = false;
        break;
      }
    }
    if (inside) {
      if (h < best) {
        best = h;
        best_q = q;
      }
      continue;
    }
    for (std::size_t k = 0; k < face.size(); ++k) {
      const Eigen::Vector3d& a = vertices_m_[face[k]];
      const Eigen::Vector3d& c = vertices_m_[face[(k + 1) % face.size()]];
      const double t = std::clamp((p - a).dot(c - a) / (c - a).squaredNorm(), 0.0, 1.0);
      const Eigen::Vector3d e = a + t * (c - a);
      const double d = (p - e).norm();
      if (d < best) {
        best = d;
        best_q = e;
      }
    }
  }
  return best_q;
}

double ConvexPolytope::signed_distance(const Eigen::Vector3d& p_m) const {
  const double m = (A_ * p_m - b_).maxCoeff();
  // inside (or on) a convex polytope the nearest boundary point is the projection on the
  // nearest face plane, so the depth is exactly -max_f (a_f' p - b_f).
  if (m <= 0) return m;
  return (p_m - closest_point(p_m)).norm();
}

TriangleMesh ConvexPolytope::mesh() const {
  TriangleMesh m;
  m.vertices_m = vertices_m_;
  for (const auto& face : faces_) {
    for (std::size_t k = 1; k + 1 < face.size(); ++k)
      m.triangles.push_back({face[0], face[k], face[k + 1]});
  }
  return m;
}

double ConvexPolytope::volume() const { return volume_m3_; }
Eigen::Vector3d ConvexPolytope::centroid() const { return centroid_m_; }
Eigen::AlignedBox3d ConvexPolytope::bounding_box() const { return bounds_; }

double ConvexPolytope::max_radius(const Eigen::Vector3d& origin) const {
  double r = 0.0;
  for (const auto& v : vertices_m_) r = std::max(r, (v - origin).norm());
  return r;
}

}  // namespace skein::geometry
