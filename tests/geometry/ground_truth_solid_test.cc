// The FCL ground truth on an exact non-convex solid (GroundTruth::set_exact_solid, issue 24): a
// ring (torus) whose convex hull is a disc. Against the independent exact signed distance of
// tests/mesh_support.h (point-triangle distances over every triangle, ray parity along random
// directions): FCL's BVH distance signed by the ground truth's own inside test, at random
// points inside, near and far from the ring; a vehicle flown through the opening meets nothing
// (the hull alone would call it a collision), one flown into the tube is caught; bad input named.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "geometry/ground_truth.h"
#include "geometry/polytope.h"
#include "tests/mesh_support.h"

namespace skein::geometry {
namespace {

struct Ring {
  TriangleMesh mesh;
  ConvexPolytope hull;
};

// axis x, major radius 1.2 m, tube 0.2 m, centre (2, 0, 1.5); 48 x 12 quads
Ring ring() {
  Ring r{TriangleMesh{}, ConvexPolytope::box(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones())};
  skein::test::torus(48, 12, 1.2, 0.2, Eigen::Vector3d(2, 0, 1.5), 0, r.mesh.vertices_m,
                     r.mesh.triangles);
  r.hull = ConvexPolytope::from_points(r.mesh.vertices_m);
  return r;
}

TEST(GroundTruthSolid, SignedDistanceAgreesWithTheExactReferenceAtRandomPoints) {
  const Ring R = ring();
  const double radius = 0.05;
  GroundTruth gt({R.hull}, {VehicleShape{radius, std::nullopt}});
  EXPECT_FALSE(gt.has_exact_solid(0));
  gt.set_exact_solid(0, R.mesh);
  EXPECT_TRUE(gt.has_exact_solid(0));
  std::mt19937_64 rng(11), ref_rng(12);
  // points in the ring's box grown by 0.3 m, and points drawn near the tube (within 0.35 m of its
  // centre circle), so that inside, touching and the opening are all sampled
  const Eigen::Vector3d lo(1.5, -1.7, -0.2), hi(2.5, 1.7, 3.2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int inside = 0, overlapping = 0, in_opening = 0, separated = 0;
  double worst = 0.0;
  for (int k = 0; k < 3000; ++k) {
    Eigen::Vector3d p;
    if (k % 2 == 0) {
      p = lo + Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(hi - lo);
    } else {
      const double a = 2 * M_PI * u(rng), rho = 0.35 * u(rng), w = 2 * M_PI * u(rng);
      p = Eigen::Vector3d(2 + rho * std::sin(w), (1.2 + rho * std::cos(w)) * std::cos(a),
                          1.5 + (1.2 + rho * std::cos(w)) * std::sin(a));
    }
    const double ref =
        skein::test::signed_distance_to_solid(R.mesh.vertices_m, R.mesh.triangles, p, ref_rng) -
        radius;
    const double fcl = gt.vehicle_obstacle_clearance(0, p, Eigen::Matrix3d::Identity(), 0);
    ASSERT_TRUE(std::isfinite(fcl)) << p.transpose();
    worst = std::max(worst, std::abs(fcl - ref));
    EXPECT_NEAR(fcl, ref, 1e-9) << p.transpose();
    EXPECT_EQ(fcl < 0, ref < 0) << p.transpose();
    inside += ref < -radius;
    overlapping += ref < 0;
    separated += ref > 0;
    // in the hull but not in the ring: what the hull alone would have called a collision
    in_opening += ref > 0 && (R.hull.A() * p - R.hull.b()).maxCoeff() < -radius;
  }
  std::printf(
      "  ring: max |FCL - reference| %.3g m; %d inside, %d overlapping, %d clear (%d of "
      "them inside the hull)\n",
      worst, inside, overlapping, separated, in_opening);
  // the test has teeth: every kind of point is there
  EXPECT_GT(inside, 200);
  EXPECT_GT(overlapping - inside, 20);
  EXPECT_GT(in_opening, 100);
  // the one-shot query agrees
  const Eigen::Vector3d c(2, 0, 1.5);
  EXPECT_NEAR(fcl_signed_distance(R.mesh, R.hull, c, radius),
              gt.vehicle_obstacle_clearance(0, c, Eigen::Matrix3d::Identity(), 0), 1e-12);
}

TEST(GroundTruthSolid, ThroughTheOpeningIsClearAndIntoTheTubeIsACollision) {
  const Ring R = ring();
  const double radius = 0.06, dt = 0.0025;
  for (bool exact : {true, false}) {
    for (bool into_tube : {false, true}) {
      SCOPED_TRACE(std::string(exact ? "exact ring" : "hull only") +
                   (into_tube ? ", into the tube" : ", through the opening"));
      GroundTruthOptions go;
      go.clearance_cutoff_m = 2.0;  // the opening's clearance (0.94 m) measured, not bounded
      GroundTruth gt({R.hull}, {VehicleShape{radius, std::nullopt}}, go);
      if (exact) gt.set_exact_solid(0, R.mesh);
      // along x at 2 m/s, on the axis (z = 1.5) or at the tube's centre line (z = 2.7)
      const double z = into_tube ? 2.7 : 1.5;
      for (int s = 0; s <= 800; ++s)
        gt.step(s, s * dt, {{Eigen::Vector3d(0.5 + 2.0 * s * dt, 0, z)}, {}}, dt);
      if (!exact || into_tube) {
        ASSERT_FALSE(gt.events().empty());
        // the first contact: the sphere meets the tube's face x = 1.8 at x = 1.74, or the hull's
        const double x_first = 0.5 + 2.0 * gt.events().front().time_s;
        EXPECT_NEAR(x_first, 1.8 - radius, 0.01);
      } else {
        EXPECT_TRUE(gt.events().empty());
        const auto mins = gt.min_clearances();
        ASSERT_EQ(mins.size(), 1u);
        EXPECT_TRUE(mins[0].exact);
        // the tessellated inner circle (radius 1.2 − 0.2, 48 chords) is nearest at its chords'
        // midpoints, 1.0 cos(π/48) from the axis
        EXPECT_NEAR(mins[0].min_clearance_m, std::cos(M_PI / 48) - radius, 1e-9);
      }
    }
  }
}

TEST(GroundTruthSolid, ABoxBodyIsCaughtInsideAndOnTheSurfaceAndClearInTheOpening) {
  const Ring R = ring();
  VehicleShape box;
  box.body = ConvexPolytope::box(Eigen::Vector3d::Constant(-0.03), Eigen::Vector3d::Constant(0.03));
  GroundTruth gt({R.hull}, {box});
  gt.set_exact_solid(0, R.mesh);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  // wholly inside the tube (its centre line at (2, 0, 2.7)): no surface is met, still a collision
  EXPECT_LT(gt.vehicle_obstacle_clearance(0, Eigen::Vector3d(2, 0, 2.7), I, 0), 0.0);
  // across the surface
  EXPECT_LT(gt.vehicle_obstacle_clearance(0, Eigen::Vector3d(2, 0, 2.9), I, 0), 0.0);
  // in the opening: clear by about 1.0 − 0.03 √2 (the box's corner toward the tube)
  const double c = gt.vehicle_obstacle_clearance(0, Eigen::Vector3d(2, 0, 1.5), I, 0);
  EXPECT_GT(c, 0.9);
  EXPECT_LT(c, 1.0);
  // outside the ring, beside it
  EXPECT_NEAR(gt.vehicle_obstacle_clearance(0, Eigen::Vector3d(1.5, 0, 2.7), I, 0),
              0.5 - 0.2 - 0.03, 2e-3);
}

TEST(GroundTruthSolid, RefusesBadInputByName) {
  const Ring R = ring();
  GroundTruth gt({R.hull}, {VehicleShape{0.05, std::nullopt}});
  auto refused = [&](int o, const TriangleMesh& m, const std::string& what) {
    try {
      gt.set_exact_solid(o, m);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  refused(1, R.mesh, "obstacle 1 out of range");
  refused(-1, R.mesh, "out of range");
  refused(0, TriangleMesh{R.mesh.vertices_m, {}}, "has no triangles");
  TriangleMesh outside = R.mesh;
  outside.vertices_m[5].x() += 1.0;
  refused(0, outside, "vertex 5 lies");
  TriangleMesh nan = R.mesh;
  nan.vertices_m[7].y() = std::numeric_limits<double>::quiet_NaN();
  refused(0, nan, "vertex 7 is not finite");
  TriangleMesh bad_index = R.mesh;
  bad_index.triangles[3][1] = static_cast<int>(R.mesh.vertices_m.size());
  refused(0, bad_index, "a triangle names vertex 576 of 576");
  EXPECT_FALSE(gt.has_exact_solid(0));
}

}  // namespace
}  // namespace skein::geometry
