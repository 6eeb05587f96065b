// Independent exact references for the geometry tests. They use only the polytope's triangle
// mesh and plain Eigen (no FCL, no Qhull, none of ConvexPolytope's own distance code):
//  - point vs polytope: closest point on every boundary triangle (Ericson's region test);
//  - box (or any convex polytope) vs polytope: collision and penetration depth by the separating
//    axis theorem over face normals of both and all edge-edge cross products (the facet normals
//    of the Minkowski difference), distance by enumerating vertex-triangle and edge-edge pairs.
#pragma once

#include <Eigen/Core>
#include <random>
#include <string>
#include <vector>

#include "geometry/mesh.h"

namespace skein::geometry::test {

struct RefShape {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;  // outward
  std::vector<Eigen::Vector3d> face_normals;  // unit, one per triangle (duplicates kept)
  std::vector<std::pair<int, int>> edges;     // unique undirected edges
};
RefShape make_ref_shape(const TriangleMesh& mesh);
RefShape transformed(const RefShape& s, const Eigen::Matrix3d& R, const Eigen::Vector3d& p);

Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);
double segment_segment_distance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                                const Eigen::Vector3d& p2, const Eigen::Vector3d& q2);

// Signed distance of a point to the solid bounded by the (convex, closed) shape.
double ref_point_signed_distance(const RefShape& s, const Eigen::Vector3d& p);
// Signed clearance: distance if disjoint, minus the translational penetration depth otherwise.
double ref_convex_signed_distance(const RefShape& a, const RefShape& b);

Eigen::Matrix3d random_rotation(std::mt19937_64& rng);

// Every asset file shipped in assets/ (recursively), sorted.
std::vector<std::string> asset_files();
std::string asset(const std::string& name);  // SKEIN_SOURCE_DIR/assets/<name>

}  // namespace skein::geometry::test
