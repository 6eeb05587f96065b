// Segment against convex polytope by clipping the parameter interval against each half-space
// (Cyrus-Beck): exact up to rounding, O(faces), no FCL.
#include "geometry/line_of_sight.h"

#include <algorithm>
#include <cmath>

namespace skein::geometry {

SegmentHit segment_polytope_intersection(const Eigen::Vector3d& a_m, const Eigen::Vector3d& b_m,
                                         const ConvexPolytope& polytope, double margin_m) {
  const Eigen::MatrixXd& A = polytope.A();
  const Eigen::VectorXd& b = polytope.b();
  const Eigen::Vector3d d = b_m - a_m;
  double t0 = 0.0, t1 = 1.0;
  for (Eigen::Index f = 0; f < A.rows(); ++f) {
    const Eigen::Vector3d n = A.row(f).transpose();
    // a + t d inside face f  <=>  n'a + t n'd <= b_f + margin
    const double num = b(f) + margin_m - n.dot(a_m);
    const double den = n.dot(d);
    if (den == 0.0) {
      if (num < 0.0) return {};  // parallel and outside this face
      continue;
    }
    const double t = num / den;
    if (den > 0.0) {
      t1 = std::min(t1, t);
    } else {
      t0 = std::max(t0, t);
    }
    if (t0 > t1) return {};
  }
  return {true, t0, t1};
}

int first_blocking_obstacle(const Eigen::Vector3d& a_m, const Eigen::Vector3d& b_m,
                            const std::vector<ConvexPolytope>& obstacles, double margin_m) {
  for (std::size_t o = 0; o < obstacles.size(); ++o) {
    // cheap rejection on the (grown) bounding box first
    Eigen::AlignedBox3d box = obstacles[o].bounding_box();
    box.min().array() -= std::max(0.0, margin_m);
    box.max().array() += std::max(0.0, margin_m);
    const Eigen::Vector3d lo = a_m.cwiseMin(b_m), hi = a_m.cwiseMax(b_m);
    if ((hi.array() < box.min().array()).any() || (lo.array() > box.max().array()).any()) continue;
    if (segment_polytope_intersection(a_m, b_m, obstacles[o], margin_m).hit)
      return static_cast<int>(o);
  }
  return -1;
}

bool line_of_sight(const Eigen::Vector3d& a_m, const Eigen::Vector3d& b_m,
                   const std::vector<ConvexPolytope>& obstacles, double margin_m) {
  return first_blocking_obstacle(a_m, b_m, obstacles, margin_m) < 0;
}

std::vector<std::vector<bool>> visibility_matrix(const std::vector<Eigen::Vector3d>& points_m,
                                                 const std::vector<ConvexPolytope>& obstacles,
                                                 double margin_m) {
  const std::size_t n = points_m.size();
  std::vector<std::vector<bool>> vis(n, std::vector<bool>(n, true));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const bool v = line_of_sight(points_m[i], points_m[j], obstacles, margin_m);
      vis[i][j] = vis[j][i] = v;
    }
  }
  return vis;
}

}  // namespace skein::geometry
