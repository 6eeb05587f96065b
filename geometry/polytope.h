// Convex polytopes in both representations (paper App. A: "we can either use the half-space
// form or vertex form"): V = the extreme points, H = {p : A p <= b} with unit-norm rows a_f
// (one row per geometric face: coplanar hull facets are merged). The MPC's obstacle
// constraint (25) uses the rows directly: p is safe iff  OR_f  a_f' p >= b_f + r_v.
// Values are immutable after construction; every operation returns a new polytope.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "geometry/mesh.h"

namespace skein::geometry {

namespace internal {
struct RawHull;
}  // namespace internal

// A convex polygon in the xy plane, {p_xy : A p_xy <= b}, rows unit norm in 2D, with its corners.
// faces_xy(): the side faces of a vertical prism (top and bottom reported as z bounds);
// footprint_xy(): the projection of a horizontal slab of any convex polytope.
struct FacesXY {
  Eigen::MatrixXd A;     // k x 2, rows unit norm
  Eigen::VectorXd b;     // k, metres
  double z_min_m = 0.0;  // faces_xy: the polytope's z extent; footprint_xy: that of P ∩ slab
  double z_max_m = 0.0;
  // Corners, counter-clockwise, each the projection of a point of the polytope (of P ∩ slab for
  // a footprint). One or two corners when the slab only touches a vertex or an edge.
  std::vector<Eigen::Vector2d> vertices_xy_m;
};

class ConvexPolytope {
 public:
  // Convex hull of the points (Qhull). Throws std::invalid_argument for fewer than 4 points,
  // non-finite coordinates, or points that span no volume (coplanar / collinear).
  static ConvexPolytope from_points(const std::vector<Eigen::Vector3d>& points_m);
  // Convex hull of a mesh's vertices (the triangles are ignored).
  static ConvexPolytope from_mesh(const TriangleMesh& mesh);
  // The same from Qhull's output for those vertices, computed elsewhere (the mesh loader runs
  // Qhull in its reader process, where a stop can end it); `qhull_error` non-empty: Qhull
  // refused them, thrown as from_mesh would. The mesh's vertices are checked as from_mesh does.
  static ConvexPolytope from_mesh_hull(const TriangleMesh& mesh, const internal::RawHull& raw,
                                       const std::string& qhull_error);
  // Vertical prism over a convex polygon (either orientation; collinear points are dropped)
  // between z_min_m < z_max_m. Throws std::invalid_argument if the polygon is not convex,
  // has fewer than 3 non-collinear points, or z_min_m >= z_max_m.
  static ConvexPolytope prism(const std::vector<Eigen::Vector2d>& polygon_xy_m, double z_min_m,
                              double z_max_m);
  // Axis-aligned box [lo, hi].
  static ConvexPolytope box(const Eigen::Vector3d& lo_m, const Eigen::Vector3d& hi_m);
  // Intersection of half-spaces {p : A p <= b} (rows need not be normalised; redundant rows are
  // removed), given a point strictly inside (A x < b). Throws std::invalid_argument if the
  // point is not strictly inside, or the set is unbounded or flat.
  static ConvexPolytope from_halfspaces(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                                        const Eigen::Vector3d& interior_point_m);

  // p_W = p_WB + scale * R_WB * p_B applied to the polytope given in frame B. R_WB must be a
  // rotation (orthonormal, det +1, checked to 1e-9) and scale > 0; both representations follow.
  ConvexPolytope transformed(const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& p_WB,
                             double scale = 1.0) const;
  // p_W = M p_B + t for any M with det M > 0 (a rotation times a per-axis scale: a scenario's
  // placement). Faces map to faces, so the combinatorics are kept and nothing is re-hulled
  // (linear in the size): normals by M^{-T} (renormalised), offsets by each face's own vertices,
  // volume by det M. Throws std::invalid_argument for a non-finite M or t or det M <= 0.
  ConvexPolytope affine_image(const Eigen::Matrix3d& M, const Eigen::Vector3d& t) const;
  // {p : a_f' p <= b_f + r} for every face (the MPC's conservative face inflation; r may be
  // negative as long as the result keeps volume). Note: this is a superset of the Minkowski sum
  // with a ball of radius r (corners are sharp, not rounded). Vertices are recomputed.
  ConvexPolytope inflated(double r_m) const;

  const Eigen::MatrixXd& A() const { return A_; }  // F x 3, unit rows
  const Eigen::VectorXd& b() const { return b_; }  // F, metres
  int num_faces() const { return static_cast<int>(b_.size()); }
  const std::vector<Eigen::Vector3d>& vertices() const { return vertices_m_; }  // extreme points
  // Vertex indices of face f, counter-clockwise seen from outside (along +a_f).
  const std::vector<std::vector<int>>& face_vertices() const { return faces_; }

  // Hulls with more Qhull facets than this are built from Qhull's adjacency (linear in the size)
  // rather than by the exact scan of every vertex against every plane (which also re-merges
  // planes Qhull left apart); below it the scan is cheap and its results are what every shipped
  // scenario was measured with. Other quadratic folds (ground truth's edge directions) use it too.
  // When the scan's result does not close up (float-rounded curved input, e.g. a part cut from a
  // scanned or tessellated body: Qhull merges nearly coplanar facets whose vertices lie off the
  // merged plane by more than the scan's tolerance, so corners are lost), the hull is built from
  // Qhull's adjacency instead, at any size.
  static constexpr std::size_t kScanFacets = 512;

  // Every edge of the face lists is in exactly two faces and every vertex in some face: the
  // topology FCL's Convex requires (fcl::Convex::ValidateTopology).
  bool faces_close() const;

  // h(c) = max_{p in P} c' p.
  double support(const Eigen::Vector3d& c) const;
  // A vertex attaining the support value (ties broken by lowest index).
  const Eigen::Vector3d& support_point(const Eigen::Vector3d& c) const;
  // max_f (a_f' p - b_f) <= tol_m.
  bool contains(const Eigen::Vector3d& p_m, double tol_m = 0.0) const;
  // Exact Euclidean signed distance: > 0 outside (distance to the closest boundary point),
  // < 0 inside (minus the distance to the nearest face), 0 on the boundary.
  double signed_distance(const Eigen::Vector3d& p_m) const;
  // The closest point of the polytope to p (p itself if inside).
  Eigen::Vector3d closest_point(const Eigen::Vector3d& p_m) const;

  // Faces fanned into triangles, outward orientation (for rendering and FCL).
  TriangleMesh mesh() const;
  double volume() const;             // m^3
  Eigen::Vector3d centroid() const;  // centre of mass of the solid (uniform density)
  Eigen::AlignedBox3d bounding_box() const;
  // Largest distance of a vertex from `origin` (bounding radius about a body origin).
  double max_radius(const Eigen::Vector3d& origin = Eigen::Vector3d::Zero()) const;

  // For vertical prisms (planar cases): non-horizontal faces projected on xy and normalised in
  // 2D, plus the z extent. Throws std::invalid_argument if a face is neither vertical nor
  // horizontal (within 1e-9), i.e. the polytope is not a vertical prism.
  FacesXY faces_xy() const;
  bool is_vertical_prism(double tol = 1e-9) const;

  // Footprint of the slab {z_lo_m <= z <= z_hi_m} for planar cases with any convex polytope:
  // the 2D convex hull of the xy projection of P ∩ slab (the region a vehicle flying anywhere in
  // the altitude band must avoid, so using it is conservative). Corners are the projected
  // vertices of P inside the slab and the crossings of P's edges with the two planes; each row's
  // offset is the support value over all of them, so the polygon contains the whole projection.
  // std::nullopt when the slab misses P. A vertical prism returns faces_xy()'s rows bit for bit
  // (z bounds clipped to the slab). A slab touching P only in a vertex (an edge) gives a point
  // (a segment) as four rows: ±x, ±y (±along, ±across). Throws std::invalid_argument for
  // non-finite bounds or z_lo_m > z_hi_m. z_lo_m == z_hi_m is the plain horizontal cut.
  std::optional<FacesXY> footprint_xy(double z_lo_m, double z_hi_m) const;

 private:
  ConvexPolytope() = default;
  static ConvexPolytope from_hull_points(const std::vector<Eigen::Vector3d>& points_m);
  static ConvexPolytope from_raw_hull(const std::vector<Eigen::Vector3d>& points_m,
                                      const internal::RawHull& raw);
  static ConvexPolytope from_hull_adjacency(const internal::RawHull& raw);
  static ConvexPolytope from_hull_scan(const std::vector<Eigen::Vector3d>& points_m,
                                       const internal::RawHull& raw);
  void finish();  // the faces from (vertices, A, b) by scan, then finish_faces
  // faces_on[f]: the vertices on row f (any order): ordering, volume, centroid, bounds
  void finish_faces(std::vector<std::vector<int>> faces_on);

  Eigen::MatrixXd A_;
  Eigen::VectorXd b_;
  std::vector<Eigen::Vector3d> vertices_m_;
  std::vector<std::vector<int>> faces_;
  double volume_m3_ = 0.0;
  Eigen::Vector3d centroid_m_ = Eigen::Vector3d::Zero();
  Eigen::AlignedBox3d bounds_;
};

}  // namespace skein::geometry
