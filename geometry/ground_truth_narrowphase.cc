// The narrowphase of the FCL ground truth (ground_truth.h, step 2): FCL signed distance while two
// bodies are apart, the exact penetration depth when they overlap, and the one-shot
// fcl_signed_distance of the public API.
//
// FCL 0.7 pitfalls handled here (../shared/design/dependencies.md): libccd solver with
// distance_tolerance = 1e-10 (at the default 1e-6 Convex distances are wrong in ~2% of poses);
// signed distance, because unsigned distance returns -1 on overlap; never GST_INDEP (wrong
// penetration depths); fcl::Convex built with throw_if_invalid = true; FCL exceptions caught,
// because nothing may throw inside step().
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/distance.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <memory>
#include <vector>

#include "geometry/ground_truth.h"
#include "geometry/ground_truth_internal.h"

namespace skein::geometry {
namespace internal {
namespace {

std::shared_ptr<fcl::Convexd> make_convex(const ConvexPolytope& P) {
  auto verts = std::make_shared<std::vector<fcl::Vector3d>>();
  for (const auto& v : P.vertices()) verts->push_back(v);
  auto faces = std::make_shared<std::vector<int>>();
  for (const auto& f : P.face_vertices()) {
    faces->push_back(static_cast<int>(f.size()));
    for (int i : f) faces->push_back(i);
  }
  return std::make_shared<fcl::Convexd>(verts, P.num_faces(), faces, /*throw_if_invalid=*/true);
}

fcl::DistanceRequestd distance_request() {
  return fcl::DistanceRequestd(/*enable_nearest_points=*/false, /*enable_signed_distance=*/true,
                               /*rel_err=*/0.0, /*abs_err=*/0.0,
                               /*distance_tolerance=*/1e-10, fcl::GST_LIBCCD);
}

// FCL signed distance; NaN if FCL failed (it throws on some degenerate configurations). With
// `nearest`, also the nearest points (world frame) and primitives there.
double fcl_distance(const fcl::CollisionGeometryd* g1, const fcl::Transform3d& tf1,
                    const fcl::CollisionGeometryd* g2, const fcl::Transform3d& tf2,
                    fcl::DistanceResultd* nearest = nullptr) {
  try {
    fcl::DistanceRequestd req = distance_request();
    req.enable_nearest_points = nearest != nullptr;
    fcl::DistanceResultd res;
    fcl::distance(g1, tf1, g2, tf2, req, res);
    if (nearest) *nearest = res;
    return res.min_distance;
  } catch (const std::exception&) {
    return std::numeric_limits<double>::quiet_NaN();
  }
}

// Each edge's direction once; parallel edges are folded into one by a search over the
// directions so far, which is quadratic: on large polytopes (more faces than the hull's own scan
// threshold) every edge is kept (a parallel pair only repeats a SAT axis, never misses one).
std::vector<Eigen::Vector3d> edge_directions(const ConvexPolytope& P) {
  const bool fold = static_cast<std::size_t>(P.num_faces()) <= ConvexPolytope::kScanFacets;
  std::vector<Eigen::Vector3d> dirs;
  for (const auto& f : P.face_vertices()) {
    for (std::size_t k = 0; k < f.size(); ++k) {
      const int a = f[k], b = f[(k + 1) % f.size()];
      if (a > b)
        continue;  // each edge once (it appears as (a,b) in one face and (b,a) in the other)
      const Eigen::Vector3d d = (P.vertices()[b] - P.vertices()[a]).normalized();
      bool dup = false;
      if (fold)
        for (const auto& e : dirs) dup = dup || std::abs(e.dot(d)) > 1.0 - 1e-12;
      if (!dup) dirs.push_back(d);
    }
  }
  return dirs;
}

// Exact translational penetration depth of two overlapping convex polytopes: the distance from
// the origin to the boundary of the Minkowski difference A - B, i.e. the smallest support
// h_A(u) + h_B(-u) over its facet normals, which are among the face normals of A, of -B and the
// cross products of edge directions. Used instead of FCL's EPA: Debian's FCL aborts in EPA
// (an assert in ComputeVisiblePatch) on touching configurations, and libccd's MPR depth is off
// by decimetres (measured).
double sat_depth(const Body& a, const fcl::Transform3d& Ta, const Body& b,
                 const fcl::Transform3d& Tb) {
  std::vector<Eigen::Vector3d> va, vb;
  for (const auto& v : a.poly->vertices()) va.push_back(Ta * v);
  for (const auto& v : b.poly->vertices()) vb.push_back(Tb * v);
  auto h = [](const std::vector<Eigen::Vector3d>& vs, const Eigen::Vector3d& u) {
    double m = -kInf;
    for (const auto& v : vs) m = std::max(m, u.dot(v));
    return m;
  };
  double depth = kInf;
  auto consider = [&](const Eigen::Vector3d& u) { depth = std::min(depth, h(va, u) + h(vb, -u)); };
  for (Eigen::Index f = 0; f < a.poly->A().rows(); ++f)
    consider(Ta.linear() * a.poly->A().row(f).transpose());
  for (Eigen::Index f = 0; f < b.poly->A().rows(); ++f)
    consider(-(Tb.linear() * b.poly->A().row(f).transpose()));
  for (const auto& ea : a.edge_dirs) {
    const Eigen::Vector3d wa = Ta.linear() * ea;
    for (const auto& eb : b.edge_dirs) {
      Eigen::Vector3d c = wa.cross(Tb.linear() * eb);
      const double n = c.norm();
      if (n < 1e-9) continue;
      c /= n;
      consider(c);
      consider(-c);
    }
  }
  return std::max(0.0, depth);
}

// Whether the ray p + t d (t > 0) crosses triangle (a, b, c): Möller & Trumbore (1997).
bool ray_crosses(const Eigen::Vector3d& p, const Eigen::Vector3d& d, const Eigen::Vector3d& a,
                 const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a, h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-300) return false;  // parallel to the triangle's plane
  const double f = 1.0 / det;
  const Eigen::Vector3d s = p - a;
  const double u = f * s.dot(h);
  if (u < 0.0 || u > 1.0) return false;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = f * d.dot(q);
  if (v < 0.0 || u + v > 1.0) return false;
  return f * e2.dot(q) > 0.0;
}

// The side of the closed surface b.solid that p (b's frame) lies on, from its nearest point q on
// triangle t (FCL's nearest point and primitive, the distance d): +1 outside, -1 inside, when q
// lies inside the triangle (away from its edges by 1e-9 of its size), where the outward normal
// decides exactly; 0 when q is on an edge or a vertex (there the normals of the triangles that
// meet disagree; the caller then takes ray parity) or FCL's answer does not check out.
int side_of_nearest_face(const Body& b, const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                         intptr_t t, double d) {
  const TriangleMesh& m = *b.solid;
  if (t < 0 || static_cast<std::size_t>(t) >= m.triangles.size()) return 0;
  const auto& tri = m.triangles[static_cast<std::size_t>(t)];
  const Eigen::Vector3d& A = m.vertices_m[static_cast<std::size_t>(tri[0])];
  const Eigen::Vector3d& B = m.vertices_m[static_cast<std::size_t>(tri[1])];
  const Eigen::Vector3d& C = m.vertices_m[static_cast<std::size_t>(tri[2])];
  const Eigen::Vector3d n = (B - A).cross(C - A);
  const double area2 = n.norm();
  if (!(area2 > 0.0)) return 0;
  const double size = std::max({(B - A).norm(), (C - A).norm(), (C - B).norm()});
  // q on the triangle's plane and at distance d from p: FCL's nearest point checks out
  if (std::abs(n.dot(q - A)) > 1e-9 * size * area2 ||
      std::abs((p - q).norm() - d) > 1e-9 * (1.0 + d))
    return 0;
  // barycentric coordinates of q (twice the sub-areas over twice the area, signed by n)
  const double u = n.dot((B - q).cross(C - q)) / (area2 * area2);
  const double v = n.dot((C - q).cross(A - q)) / (area2 * area2);
  const double w = 1.0 - u - v;
  if (std::min({u, v, w}) <= 1e-9) return 0;  // on an edge or a vertex
  return n.dot(p - q) > 0.0 ? 1 : -1;
}

// A sphere (its centre) or a convex body against an exact solid (b.solid, frame Tb): FCL's
// distance to the surface, signed by the side of its nearest face (side_of_nearest_face) or,
// where the nearest point is on an edge or a vertex, by the inside test; on overlap the bound's
// depth.
double solid_clearance(const Body& a, const fcl::Transform3d& Ta, const Body& b,
                       const fcl::Transform3d& Tb) {
  if (a.is_sphere) {
    fcl::Transform3d Tpa = Ta;
    Tpa.linear().setIdentity();
    fcl::DistanceResultd res;
    const double d = fcl_distance(a.geom.get(), Tpa, b.geom.get(), Tb, &res);
    if (std::isnan(d)) return d;
    if (!(d > 0.0)) return -a.radius_m;  // the centre on the surface
    const Eigen::Vector3d p = Tb.inverse() * Ta.translation();
    const int side = side_of_nearest_face(b, p, Tb.inverse() * res.nearest_points[1], res.b2, d);
    const bool inside = side != 0 ? side < 0 : inside_solid(b, p);
    return inside ? -d - a.radius_m : d - a.radius_m;
  }
  const double d = fcl_distance(a.geom.get(), Ta, b.geom.get(), Tb);
  if (std::isnan(d)) return d;
  // apart from the surface: outside, unless the whole body is inside the solid (one vertex is)
  if (d > 0.0 && !inside_solid(b, Tb.inverse() * (Ta * a.poly->vertices().front()))) return d;
  return -std::max(sat_depth(a, Ta, b, Tb), 0.0);
}

}  // namespace

bool inside_solid(const Body& b, const Eigen::Vector3d& p) {
  if ((b.poly->A() * p - b.poly->b()).maxCoeff() > 0.0) return false;  // outside the bound
  // three fixed directions no mesh is likely to be aligned with; a ray grazing an edge or a
  // vertex can count a crossing twice or not at all, the other two outvote it
  static const std::array<Eigen::Vector3d, 3> kDirs = {
      Eigen::Vector3d(0.5773502691896258, 0.6123724356957945, 0.5400617248673217).normalized(),
      Eigen::Vector3d(-0.7071067811865476, 0.3162277660168379, 0.6324555320336759).normalized(),
      Eigen::Vector3d(0.2672612419124244, -0.8017837257372732, 0.5345224838248488).normalized()};
  const TriangleMesh& m = *b.solid;
  int votes = 0;
  for (const auto& d : kDirs) {
    int crossings = 0;
    for (const auto& t : m.triangles)
      crossings +=
          ray_crosses(p, d, m.vertices_m[t[0]], m.vertices_m[t[1]], m.vertices_m[t[2]]) ? 1 : 0;
    votes += crossings % 2;
  }
  return votes >= 2;
}

// Signed clearance between two bodies at their poses: FCL distance when apart; when FCL reports
// an overlap (-1) the exact depth (sphere: from the half-spaces; polytopes: sat_depth). An
// obstacle with an exact solid: solid_clearance.
double body_clearance(const Body& a, const fcl::Transform3d& Ta, const Body& b,
                      const fcl::Transform3d& Tb) {
  if (b.solid) return solid_clearance(a, Ta, b, Tb);
  if (a.solid) return solid_clearance(b, Tb, a, Ta);
  if (a.is_sphere && b.is_sphere) {
    return (Ta.translation() - Tb.translation()).norm() - a.radius_m - b.radius_m;
  }
  if (!a.is_sphere && b.is_sphere) return body_clearance(b, Tb, a, Ta);
  fcl::Transform3d Tpa = Ta;
  if (a.is_sphere) Tpa.linear().setIdentity();
  const double d = fcl_distance(a.geom.get(), Tpa, b.geom.get(), Tb);
  if (std::isnan(d)) return d;
  if (d > 0.0) return d - a.radius_m;
  if (a.is_sphere) {
    // centre inside (or on) polytope b: exactly max_f (a_f' c - b_f) <= 0 in b's frame
    const Eigen::Vector3d c = Tb.inverse() * Ta.translation();
    return (b.poly->A() * c - b.poly->b()).maxCoeff() - a.radius_m;
  }
  return -sat_depth(a, Ta, b, Tb);
}

Body make_sphere_body(double r) {
  Body b;
  b.is_sphere = true;
  b.radius_m = r;
  b.geom = std::make_shared<fcl::Sphered>(0.0);
  return b;
}

Body make_poly_body(const ConvexPolytope* P) {
  Body b;
  b.is_sphere = false;
  b.poly = P;
  b.geom = make_convex(*P);
  b.edge_dirs = edge_directions(*P);
  return b;
}

void build_bvh(const TriangleMesh& m, fcl::BVHModel<fcl::OBBRSSd>& bvh) {
  std::vector<fcl::Triangle> tris;
  tris.reserve(m.triangles.size());
  for (const auto& t : m.triangles)
    tris.emplace_back(static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]),
                      static_cast<std::size_t>(t[2]));
  bvh.beginModel(static_cast<int>(tris.size()), static_cast<int>(m.vertices_m.size()));
  bvh.addSubModel(m.vertices_m, tris);
  bvh.endModel();
}

Body make_solid_body(const ConvexPolytope* P, std::shared_ptr<const TriangleMesh> solid) {
  Body b = make_poly_body(P);
  auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  build_bvh(*solid, *bvh);
  b.geom = std::move(bvh);
  b.solid = std::move(solid);
  return b;
}

}  // namespace internal

double fcl_signed_distance(const TriangleMesh& solid, const ConvexPolytope& bound,
                           const Eigen::Vector3d& sphere_center_m, double radius_m) {
  fcl::Transform3d t = fcl::Transform3d::Identity();
  t.translation() = sphere_center_m;
  return internal::body_clearance(
      internal::make_sphere_body(radius_m), t,
      internal::make_solid_body(&bound, std::make_shared<const TriangleMesh>(solid)),
      fcl::Transform3d::Identity());
}

double fcl_signed_distance(const ConvexPolytope& a, const ConvexPolytope& b) {
  return internal::body_clearance(internal::make_poly_body(&a), fcl::Transform3d::Identity(),
                                  internal::make_poly_body(&b), fcl::Transform3d::Identity());
}

double fcl_signed_distance(const ConvexPolytope& a, const Eigen::Vector3d& sphere_center_m,
                           double radius_m) {
  fcl::Transform3d t = fcl::Transform3d::Identity();
  t.translation() = sphere_center_m;
  return internal::body_clearance(internal::make_sphere_body(radius_m), t,
                                  internal::make_poly_body(&a), fcl::Transform3d::Identity());
}

}  // namespace skein::geometry
