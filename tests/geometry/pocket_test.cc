// pocket_depth (geometry/decompose.h) and the approximate decomposition's concavity threshold,
// against references the test computes itself: the analytic pocket of an L and of a torus, and a
// brute-force maximum over random points of the hull of the exact point-to-mesh distance
// (Ericson's point-triangle distance over every triangle, ray-parity inside test:
// tests/mesh_support.h), independent of FCL, the grid and its column parity.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "geometry/decompose.h"
#include "geometry/mesh.h"
#include "geometry/polytope.h"
#include "tests/geometry/reference_support.h"
#include "tests/mesh_support.h"

namespace skein::geometry {
namespace {

using Vec3 = Eigen::Vector3d;

TriangleMesh torus(int m, int k, double R, double r) {
  TriangleMesh t;
  skein::test::torus(m, k, R, r, Vec3::Zero(), 2, t.vertices_m, t.triangles);
  return t;
}

// The largest distance to `part` over `n` random points of `hull` outside the part: a lower
// bound on the pocket depth h, by exact distances.
double sampled_depth(const TriangleMesh& part, const ConvexPolytope& hull, int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  Vec3 lo = hull.vertices().front(), hi = lo;
  for (const auto& v : hull.vertices()) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double best = 0.0;
  for (int i = 0; i < n; ++i) {
    const Vec3 p = lo + Vec3(u(rng), u(rng), u(rng)).cwiseProduct(hi - lo);
    if ((hull.A() * p - hull.b()).maxCoeff() > 0) continue;
    const double d = skein::test::signed_distance_to_solid(part.vertices_m, part.triangles, p, rng);
    best = std::max(best, d);
  }
  return best;
}

TEST(PocketDepth, AnLsPocketIsAQuarterOfItsSide) {
  // 1 x 1 m minus a 0.5 x 0.5 m quadrant: the hull adds the triangle (0.5, 0), (0, 0.5), (0, 0),
  // whose farthest point from the L is (0.25, 0.25), 0.25 m from both arms
  const auto r = load_mesh(test::asset("l_shape.obj"));
  const ConvexPolytope hull = ConvexPolytope::from_points(r.source_mesh.vertices_m);
  for (double s : {0.1, 0.02}) {
    const PocketDepth pd = pocket_depth(r.source_mesh, hull, s);
    const double err = 0.5 * std::sqrt(3.0) * pd.spacing_m;
    EXPECT_LE(pd.spacing_m, std::max(s, 1.0 / kPocketMaxCells) + 1e-12);  // the L is 1 m across
    EXPECT_GT(pd.samples, 0);
    EXPECT_NEAR(pd.depth_m, 0.25, err) << "spacing " << s;
  }
  // a convex body has no pocket: only the grid points just outside it (half a cell) are measured
  const auto box = load_mesh(test::asset("box.stl"));
  const PocketDepth pb = pocket_depth(box.source_mesh, *box.hull, 0.05);
  EXPECT_LE(pb.depth_m, 0.5 * std::sqrt(3.0) * pb.spacing_m);
}

TEST(PocketDepth, ATorusPocketAgreesWithTheAnalyticValueAndABruteForceReference) {
  // torus R 0.7, r 0.3 (the benchmark's at scale 2): the hull's farthest points from it are the
  // centres of its flat lids, sqrt(R² + r²) - r = 0.4616 m away (of a smooth torus; this one is
  // 96 x 24 quads, within ~0.003 m of it)
  const double R = 0.7, r = 0.3;
  const TriangleMesh t = torus(96, 24, R, r);
  const ConvexPolytope hull = ConvexPolytope::from_points(t.vertices_m);
  const PocketDepth pd = pocket_depth(t, hull, 0.02);
  const double err = 0.5 * std::sqrt(3.0) * pd.spacing_m;
  EXPECT_NEAR(pd.depth_m, std::hypot(R, r) - r, err + 0.005);
  // the reference: exact distances at random points of the hull never exceed the estimate by
  // more than its error (the estimate is within err of the true maximum)
  const double ref = sampled_depth(t, hull, 400, 3);
  EXPECT_GT(ref, 0.3);  // the test has teeth: the points found the pocket
  EXPECT_LE(ref, pd.depth_m + err);
  // stop_above: returns as soon as the estimate passes it
  const PocketDepth early = pocket_depth(t, hull, 0.02, 0.1);
  EXPECT_GT(early.depth_m, 0.1);
  EXPECT_LT(early.samples, pd.samples);
}

TEST(PocketDepth, ConcavityFillsShallowPocketsAndCutsDeepOnes) {
  const auto l = load_mesh(test::asset("l_shape.obj"));
  ConvexDecompositionOptions o;
  o.most_concave_first = true;
  o.concavity_m = 0.4;  // above the L's 0.25 m pocket: not cut, its hull
  ConvexDecomposition d = decompose_convex(l.source_mesh, o);
  ASSERT_EQ(d.pieces.size(), 1u);
  EXPECT_EQ(d.filled, 1);
  EXPECT_FALSE(d.complete);
  EXPECT_NEAR(d.filled_depth_m, 0.25, 0.5 * std::sqrt(3.0) * 0.2);
  o.concavity_m = 0.1;  // below: cut, exactly (two convex pieces)
  d = decompose_convex(l.source_mesh, o);
  EXPECT_EQ(d.pieces.size(), 2u);
  EXPECT_EQ(d.filled, 0);
  EXPECT_TRUE(d.complete);

  // a ring (R 2.5 m, tube 0.25 m, the ring gate's): with a vehicle's 0.36 m the opening is cut
  // (its hull's centre is 2.25 m from the ring) and the arcs are not cut past where their hulls
  // stay within the threshold; far fewer pieces than without it, the opening still open
  const TriangleMesh ring = torus(64, 12, 2.5, 0.25);
  o.max_pieces = 32;
  o.concavity_m = 0.0;
  const ConvexDecomposition all = decompose_convex(ring, o);
  o.concavity_m = 0.36;
  const ConvexDecomposition few = decompose_convex(ring, o);
  std::printf("  ring: %zu pieces without concavity, %zu with 0.36 m (%d filled, deepest %.3f m)\n",
              all.pieces.size(), few.pieces.size(), few.filled, few.filled_depth_m);
  EXPECT_LT(few.pieces.size(), all.pieces.size());
  EXPECT_GE(few.pieces.size(), 4u);
  int convex = 0;
  for (const auto& p : few.pieces) convex += p.convex;
  EXPECT_EQ(few.filled + convex, static_cast<int>(few.pieces.size()));  // none left by the limit
  EXPECT_LE(few.filled_depth_m, 0.36);
  // every piece within the threshold of the ring, by the brute-force reference (sampled: a lower
  // bound, so within the threshold plus the grid's error)
  for (const auto& p : few.pieces)
    EXPECT_LE(sampled_depth(ring, *p.hull, 300, 5), 0.36 + 0.5 * std::sqrt(3.0) * 0.18);
  // the opening: a disc of radius 1.5 m about the axis is in no piece
  for (int k = 0; k < 36; ++k)
    for (double rho : {0.0, 0.75, 1.5}) {
      const Vec3 q(rho * std::cos(k * M_PI / 18), rho * std::sin(k * M_PI / 18), 0.0);
      for (const auto& p : few.pieces)
        EXPECT_GT((p.hull->A() * q - p.hull->b()).maxCoeff(), 0.0) << q.transpose();
    }
}

}  // namespace
}  // namespace skein::geometry
