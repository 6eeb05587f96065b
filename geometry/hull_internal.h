// Internal to skein::geometry (not part of the public API): the one place Qhull is called.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace skein::geometry::internal {

struct RawHull {
  std::vector<Eigen::Vector3d> normals;  // unit outward facet normals (facets as Qhull merged them)
  std::vector<double> offsets;           // facet f is {x : normals[f]' x <= offsets[f]}
  std::vector<Eigen::Vector3d> vertices;  // hull vertices
  // facet f's vertices as indices into `vertices` (unordered): the hull's own adjacency, so a
  // large hull's faces need no search over every vertex (ConvexPolytope's adjacency path)
  std::vector<std::vector<int>> facet_vertices;
};

// 3D convex hull of the points (Qhull, default precision merging). Throws std::invalid_argument
// carrying Qhull's message if Qhull fails (e.g. flat input).
RawHull qhull_3d(const std::vector<Eigen::Vector3d>& points);

}  // namespace skein::geometry::internal
