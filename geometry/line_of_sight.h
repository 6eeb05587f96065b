// Line of sight for the "visible neighbours" graph (controller.md §5, P4): the segment between
// two points is blocked iff it meets an obstacle. Exact for convex polytopes: the segment is
// clipped against every half-space of the obstacle (Cyrus-Beck); no FCL needed.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "geometry/polytope.h"

namespace skein::geometry {

// Parameter interval [t_enter, t_exit] ⊂ [0, 1] of the segment a + t (b - a) inside the polytope
// grown by margin_m (face offset), or empty.
struct SegmentHit {
  bool hit = false;
  double t_enter = 0.0;
  double t_exit = 0.0;
};
SegmentHit segment_polytope_intersection(const Eigen::Vector3d& a_m, const Eigen::Vector3d& b_m,
                                         const ConvexPolytope& polytope, double margin_m = 0.0);

// true iff the closed segment a-b meets none of the obstacles (each grown by margin_m; touching
// counts as blocked).
bool line_of_sight(const Eigen::Vector3d& a_m, const Eigen::Vector3d& b_m,
                   const std::vector<ConvexPolytope>& obstacles, double margin_m = 0.0);

// Index of the first obstacle blocking the segment (lowest index), or -1.
int first_blocking_obstacle(const Eigen::Vector3d& a_m, const Eigen::Vector3d& b_m,
                            const std::vector<ConvexPolytope>& obstacles, double margin_m = 0.0);

// visible[i][j] for all pairs of points (symmetric, visible[i][i] = true).
std::vector<std::vector<bool>> visibility_matrix(const std::vector<Eigen::Vector3d>& points_m,
                                                 const std::vector<ConvexPolytope>& obstacles,
                                                 double margin_m = 0.0);

}  // namespace skein::geometry
