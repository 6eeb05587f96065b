// Line of sight against an exact, independent reference: a segment meets a closed convex solid
// iff an endpoint is inside it or the segment crosses one of its boundary triangles.
#include "geometry/line_of_sight.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/geometry/ground_truth_support.h"

namespace skein::geometry {
namespace {

// Möller-Trumbore, closed triangle and closed segment; returns the segment parameter or -1.
double segment_triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                        const Eigen::Vector3d& p2) {
  const Eigen::Vector3d d = b - a, e1 = p1 - p0, e2 = p2 - p0;
  const Eigen::Vector3d h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-14) return -1;
  const Eigen::Vector3d s = a - p0;
  const double u = s.dot(h) / det;
  if (u < 0 || u > 1) return -1;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = d.dot(q) / det;
  if (v < 0 || u + v > 1) return -1;
  const double t = e2.dot(q) / det;
  return (t >= 0 && t <= 1) ? t : -1;
}

bool ref_blocked(const test::RefShape& s, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  if (test::ref_point_signed_distance(s, a) <= 0 || test::ref_point_signed_distance(s, b) <= 0)
    return true;
  for (const auto& t : s.triangles) {
    if (segment_triangle(a, b, s.vertices[t[0]], s.vertices[t[1]], s.vertices[t[2]]) >= 0)
      return true;
  }
  return false;
}

// how deep the segment gets into the polytope (max over t of the most violated... i.e. the
// min over t of max_f (a_f' x(t) - b_f)), by dense sampling: used only to skip grazing cases
double graze_margin(const ConvexPolytope& P, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  double m = 1e300;
  for (int i = 0; i <= 2000; ++i) {
    const Eigen::Vector3d x = a + (b - a) * (i / 2000.0);
    m = std::min(m, (P.A() * x - P.b()).maxCoeff());
  }
  return m;
}

TEST(LineOfSight, AgreesWithExactSegmentTriangleReference) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (const auto& name : test::obstacle_assets()) {
    const ConvexPolytope P = test::load_obstacle(name);
    const auto ref = test::make_ref_shape(P.mesh());
    int blocked = 0, clear = 0, skipped = 0;
    for (int i = 0; i < 3000; ++i) {
      const Eigen::Vector3d a(u(rng), u(rng), u(rng) * 0.7), b(u(rng), u(rng), u(rng) * 0.7);
      const bool want_blocked = ref_blocked(ref, a, b);
      const bool got_visible = line_of_sight(a, b, {P});
      if (want_blocked == got_visible) {
        // allowed only for grazing segments, within rounding of the boundary
        ASSERT_LT(std::abs(graze_margin(P, a, b)), 1e-6)
            << name << " " << a.transpose() << " -> " << b.transpose();
        ++skipped;
      }
      (want_blocked ? blocked : clear)++;
      // the hit interval lies inside the polytope
      const SegmentHit h = segment_polytope_intersection(a, b, P);
      if (h.hit) {
        EXPECT_LE(h.t_enter, h.t_exit);
        EXPECT_TRUE(P.contains(a + (b - a) * (0.5 * (h.t_enter + h.t_exit)), 1e-9));
      }
    }
    EXPECT_GT(blocked, 300) << name;
    EXPECT_GT(clear, 300) << name;
    EXPECT_LE(skipped, 3) << name;
  }
}

TEST(LineOfSight, MarginGrowsTheObstacleAndVisibilityIsSymmetric) {
  const ConvexPolytope box =
      ConvexPolytope::box(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1));
  const Eigen::Vector3d a(-3, 1.2, 0), b(3, 1.2, 0);
  EXPECT_TRUE(line_of_sight(a, b, {box}));
  EXPECT_FALSE(line_of_sight(a, b, {box}, 0.25));
  EXPECT_EQ(first_blocking_obstacle(a, b, {box, box.inflated(0.5)}), 1);
  EXPECT_FALSE(line_of_sight(Eigen::Vector3d(-3, 1, 0), Eigen::Vector3d(3, 1, 0),
                             {box}));  // touching blocks
  const std::vector<Eigen::Vector3d> pts{{-3, 0, 0}, {3, 0, 0}, {0, 3, 0}, {-3, 3, 0}};
  const auto vis = visibility_matrix(pts, {box});
  EXPECT_FALSE(vis[0][1]);
  EXPECT_TRUE(vis[0][3]);
  EXPECT_TRUE(vis[2][3]);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_TRUE(vis[i][i]);
    for (std::size_t j = 0; j < pts.size(); ++j) EXPECT_EQ(vis[i][j], vis[j][i]);
  }
  // a segment that starts inside is blocked; a degenerate segment (a point) outside is visible
  EXPECT_FALSE(line_of_sight(Eigen::Vector3d::Zero(), Eigen::Vector3d(5, 5, 5), {box}));
  EXPECT_TRUE(line_of_sight(Eigen::Vector3d(2, 2, 2), Eigen::Vector3d(2, 2, 2), {box}));
}

}  // namespace
}  // namespace skein::geometry
