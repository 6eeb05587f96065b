// controller/obstacle: what the planar controller sees of a 3D obstacle. Prisms (the paper's
// cases) are unchanged bit for bit; any other convex shape is its footprint over the altitude
// band; an obstacle outside the band is absent; a planar spec with 3 columns is refused.
#include "controller/obstacle.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "geometry/ground_truth.h"
#include "tests/controller/scripted_harness.h"
#include "tests/mesh_support.h"

namespace skein::controller {
namespace {

using geometry::ConvexPolytope;
using namespace skein::controller::testing;

bool same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}

ConvexPolytope skewed_octahedron() {
  return ConvexPolytope::from_points(
      {{1, 0, 1}, {-1, 0, 1}, {0, 1, 1}, {0, -1, 1}, {1.2, 0.6, 2}, {-0.4, 0, 0}});
}

std::string refusal(const ObstacleSpec& s, int dims) {
  try {
    to_controller_obstacle(s, dims, 0.0, 4);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// Bevel faces: the axis-aligned supporting halfspaces a shape lacks, nothing for a box; each
// valid (every vertex inside, one on it); and they cut the spike a sharp corner makes when the
// faces are inflated one at a time (robust_design.md §1.3: a hover box b costs b‖a‖₁ per face).
TEST(Obstacle, BevelFacesAreSupportingHalfspacesAndCutTheCornerSpike) {
  // a box: it has all four axis faces already
  const auto box = ConvexPolytope::prism({{0, 0}, {2, 0}, {2, 1}, {0, 1}}, 0, 3);
  const ObstacleSpec sb = obstacle_from_polytope("box", box, 2, true, 1.0, 0.2, true);
  EXPECT_TRUE(same_bits(sb.A, box.faces_xy().A));
  // a thin wedge whose 20-degree tip at the origin points to -x
  const double half = 10.0 * M_PI / 180.0;
  const std::vector<Eigen::Vector2d> wedge = {
      {0, 0}, {6 * std::cos(half), -6 * std::sin(half)}, {6 * std::cos(half), 6 * std::sin(half)}};
  const auto W = ConvexPolytope::prism(wedge, 0, 3);
  const ObstacleSpec plain = obstacle_from_polytope("wedge", W, 2, true, 1.0, 0.2);
  const ObstacleSpec bev = obstacle_from_polytope("wedge", W, 2, true, 1.0, 0.2, true);
  ASSERT_EQ(plain.A.rows(), 3);
  ASSERT_EQ(bev.A.rows(), 3 + 3);  // -x, +y, -y (the +x face exists)
  for (int r = 3; r < bev.A.rows(); ++r) {
    EXPECT_NEAR(bev.A.row(r).norm(), 1.0, 0.0);
    double worst = -1e9;
    for (const auto& v : wedge) worst = std::max(worst, bev.A.row(r).dot(v) - bev.b(r));
    EXPECT_NEAR(worst, 0.0, 1e-9) << "row " << r << " is not a supporting halfspace";
  }
  EXPECT_NO_THROW(to_controller_obstacle(bev, 2, 1.0, 0));
  // a point 2.5 m in front of the tip, with a hover box b = 1.5 m and r_v = 0.2 m: no face of the
  // wedge clears it by r_v + b‖a‖₁ (the spike), the -x bevel does (2.5 >= 1.7)
  const double b_box = 1.5, r_v = 0.2;
  const Eigen::Vector2d q(-2.5, 0.0);
  auto best_clearance = [&](const ObstacleSpec& o) {
    double best = -1e9;
    for (int r = 0; r < o.A.rows(); ++r)
      best = std::max(best, o.A.row(r).dot(q) - o.b(r) - r_v - b_box * o.A.row(r).lpNorm<1>());
    return best;
  };
  EXPECT_LT(best_clearance(plain), 0.0);
  EXPECT_NEAR(best_clearance(bev), 2.5 - r_v - b_box, 1e-9);
  // 3D: the skewed octahedron gets the axis faces it lacks, each supporting
  const auto oct = skewed_octahedron();
  const ObstacleSpec s3 = obstacle_from_polytope("oct", oct, 3, true, 0.0, 0.0, true);
  EXPECT_GT(s3.A.rows(), oct.A().rows());
  for (int r = static_cast<int>(oct.A().rows()); r < s3.A.rows(); ++r) {
    double worst = -1e9;
    for (const auto& v : oct.vertices()) worst = std::max(worst, s3.A.row(r).dot(v) - s3.b(r));
    EXPECT_NEAR(worst, 0.0, 1e-9);
  }
}

TEST(Obstacle, PrismIsFacesXYBitForBitWithOrWithoutABand) {
  const auto P = ConvexPolytope::prism({{10, -3}, {14, -3}, {12, 1.5}}, 0, 3);
  const geometry::FacesXY f = P.faces_xy();
  for (const double h : {0.0, 0.35, 2.0}) {
    const ObstacleSpec s = obstacle_from_polytope("tri", P, 2, true, 1.0, h);
    EXPECT_TRUE(s.present);
    EXPECT_TRUE(same_bits(s.A, f.A)) << h;
    EXPECT_TRUE(same_bits(s.b, f.b)) << h;
  }
  // today's call (no band): the same
  const ObstacleSpec s = obstacle_from_polytope("tri", P, 2, false, 1.0);
  EXPECT_TRUE(same_bits(s.A, f.A));
  EXPECT_FALSE(s.known_in_advance);
  const ControllerObstacle c = to_controller_obstacle(s, 2, 1.0, 0);
  EXPECT_TRUE(c.present);
  EXPECT_TRUE(same_bits(c.A, f.A));
  // 3D: the polytope's own rows
  const ObstacleSpec s3 = obstacle_from_polytope("tri", P, 3);
  EXPECT_TRUE(same_bits(s3.A, P.A()));
  EXPECT_TRUE(same_bits(s3.b, P.b()));
}

TEST(Obstacle, NonPrismIsItsFootprintOverTheBand) {
  const auto P = skewed_octahedron();  // equator square |x| + |y| <= 1 at z = 1
  ASSERT_FALSE(P.is_vertical_prism());
  const ObstacleSpec s = obstacle_from_polytope("oct", P, 2, true, 1.4, 0.4);
  const auto f = P.footprint_xy(1.4 - 0.4, 1.4 + 0.4);
  ASSERT_TRUE(f);
  EXPECT_TRUE(same_bits(s.A, f->A));
  EXPECT_TRUE(same_bits(s.b, f->b));
  // the band reaches the equator: its corners are inside, a point just outside the square is not
  for (const Eigen::Vector2d& q : {Eigen::Vector2d(1, 0), Eigen::Vector2d(-1, 0),
                                   Eigen::Vector2d(0, 1), Eigen::Vector2d(0, -1)})
    EXPECT_LE((s.A * q - s.b).maxCoeff(), 1e-12) << q.transpose();
  EXPECT_GT((s.A * Eigen::Vector2d(-0.51, -0.51) - s.b).maxCoeff(), 0.0);
  // without a band: the cut at 1.4 only, which misses the equator (the old behaviour, thinner)
  const ObstacleSpec cut = obstacle_from_polytope("oct", P, 2, true, 1.4);
  EXPECT_GT((cut.A * Eigen::Vector2d(-1, 0) - cut.b).maxCoeff(), 0.1);
  const ControllerObstacle c = to_controller_obstacle(s, 2, 1.4, 0);
  EXPECT_TRUE(c.present);
  EXPECT_EQ(c.A.cols(), 2);
}

TEST(Obstacle, OutsideTheBandIsAbsent) {
  const auto P = skewed_octahedron();  // z in [0, 2]
  const ObstacleSpec above = obstacle_from_polytope("oct", P, 2, true, 2.5, 0.4);
  EXPECT_FALSE(above.present);
  EXPECT_EQ(above.A.rows(), 0);
  const ObstacleSpec touching =
      obstacle_from_polytope("oct", P, 2, true, 2.4, 0.4);  // reaches the apex
  EXPECT_TRUE(touching.present);
  const ControllerObstacle c = to_controller_obstacle(above, 2, 2.5, 0);
  EXPECT_FALSE(c.present);
  EXPECT_EQ(c.A.cols(), 2);
}

TEST(Obstacle, RefusalsNameTheObstacleAndTheValue) {
  const auto P = skewed_octahedron();
  ObstacleSpec s3 = obstacle_from_polytope("oct", P, 3);
  const std::string m = refusal(s3, 2);
  EXPECT_NE(m.find("obstacles[4] ('oct')"), std::string::npos) << m;
  EXPECT_NE(m.find("A.cols() = 3: controller dims = 2"), std::string::npos) << m;
  EXPECT_NE(m.find("obstacle_from_polytope"), std::string::npos) << m;
  try {
    obstacle_from_polytope("oct", P, 2, true, 1.0, -0.1);
    ADD_FAILURE() << "negative band accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("band_half_height_m = -0.1"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("'oct'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(obstacle_from_polytope("oct", P, 2, true, NAN, 0.1), std::invalid_argument);
  EXPECT_THROW(obstacle_from_polytope("oct", P, 4), std::invalid_argument);
  ObstacleSpec bad = obstacle_from_polytope("oct", P, 2, true, 1.0, 0.1);
  bad.A(0, 0) *= 2;
  EXPECT_NE(refusal(bad, 2).find("norm"), std::string::npos);
}

// A planar formation past a box tilted 30° about x (not a prism; its sides the formation passes
// lean over, so the thin cut at the altitude is narrower than the band's footprint): with the
// footprint over the band [alt − r, alt + r] every true position keeps the vehicle's sphere clear
// of the 3D box (a point of the box within r of the centre would lie in the band, so in the
// footprint).
TEST(Obstacle, PlanarFormationClearsATiltedBoxIn3D) {
  const double alt = 1.0, r = 0.2;
  const auto B =
      ConvexPolytope::box(Eigen::Vector3d(-1.5, -1.2, -0.6), Eigen::Vector3d(1.5, 1.2, 0.6));
  const auto P =
      B.transformed(Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitX()).toRotationMatrix(),
                    Eigen::Vector3d(12, -1, 1.2));
  ASSERT_FALSE(P.is_vertical_prism());
  ControllerConfig cfg = paper_config(3);
  cfg.inter_sample = true;
  cfg.planar_altitude_m = alt;
  cfg.groups = {line_group("g", {0, 1, 2}, vec2(25, 0), 1.0)};
  auto veh = paper_vehicles(3, r);
  const ObstacleSpec o = obstacle_from_polytope("tilted", P, 2, true, alt, r);
  ASSERT_TRUE(o.present);
  FormationController c(cfg, veh, {o}, nullptr);
  LinearFleet fleet(veh[0].model, cfg.tick_s, {state2(0, 0), state2(0, -1), state2(0, -2)});
  c.check_initial_state(fleet.measure());
  int infeasible = 0;
  double worst_pred3d = 1e9;
  for (int64_t k = 0; k < 300; ++k) {
    const TickOutput out = fleet.step(c, k, {});
    infeasible += count_events(out.events, ControllerEventKind::infeasible);
    // every predicted point keeps the sphere of radius r clear of the 3D box
    for (const auto& s : out.solves) {
      const Plan& p = c.plans()[static_cast<size_t>(s.vehicle)];
      for (size_t t = 1; t < p.x.size(); ++t)
        worst_pred3d = std::min(worst_pred3d,
                                P.signed_distance(Eigen::Vector3d(p.x[t](0), p.x[t](1), alt)) - r);
    }
  }
  double worst3d = 1e9, worst_cut = 1e9;
  const auto cut = P.footprint_xy(alt, alt);  // the old thin cut, for comparison
  for (const auto& pos : fleet.trajectory) {
    for (const auto& p : pos) {
      worst3d = std::min(worst3d, P.signed_distance(Eigen::Vector3d(p(0), p(1), alt)));
      worst_cut = std::min(worst_cut, (cut->A * p.head<2>() - cut->b).maxCoeff());
    }
  }
  std::printf(
      "tilted box: %d infeasible, min predicted 3D clearance − r %.4f m, min true 3D centre-to-box "
      "distance %.3f m "
      "(r = %.2f), min face distance to the thin cut %.3f m\n",
      infeasible, worst_pred3d, worst3d, r, worst_cut);
  EXPECT_EQ(infeasible, 0);
  EXPECT_GE(worst_pred3d, -1e-6);
  EXPECT_GT(worst3d,
            0.0);  // as the triangle run: true positions between samples are not constrained to r
  const auto& last = fleet.trajectory.back();
  EXPECT_LT((last[0] - vec2(25, 0)).norm(), 0.3);
}

// ---- bounded controller polytopes (max_faces; issue 24) ----

std::vector<Eigen::Vector3d> ellipsoid_points(int n) {
  return skein::test::ellipsoid_points(n, Eigen::Vector3d(1.0, 0.9, 0.8), Eigen::Vector3d(7, 0, 2),
                                       /*as_float=*/false);
}

TEST(ObstacleBound, ThreeDimensionalApproximationContainsTheShapeWithAtMostKFaces) {
  const ConvexPolytope P = ConvexPolytope::from_points(ellipsoid_points(3000));
  ASSERT_GT(P.num_faces(), 5000);
  for (const int K : {6, 12, 32}) {
    const ObstacleSpec s = obstacle_from_polytope("rock", P, 3, true, 0, 0, false, K);
    ASSERT_TRUE(s.bounded) << K;
    EXPECT_LE(s.A.rows(), K);
    EXPECT_EQ(s.bounded->exact_faces, P.num_faces());
    for (Eigen::Index r = 0; r < s.A.rows(); ++r) {
      EXPECT_NEAR(s.A.row(r).norm(), 1.0, 1e-12);
      // supporting: the offset is the exact support value (brute force over the vertices)
      double h = -1e300;
      for (const auto& v : P.vertices()) h = std::max(h, s.A.row(r).dot(v));
      EXPECT_EQ(s.b(r), h) << K << " row " << r;
    }
    // contains the shape: every vertex of the exact hull satisfies every row
    for (const auto& v : P.vertices()) EXPECT_LE((s.A * v - s.b).maxCoeff(), 1e-12);
    const ConvexPolytope outer = ConvexPolytope::from_halfspaces(s.A, s.b, P.centroid());
    EXPECT_NEAR(s.bounded->size, outer.volume(), 1e-9);
    EXPECT_GE(s.bounded->size, s.bounded->exact_size);
    // what it gives away, against FCL's distance from each corner of the approximation to the
    // exact shape (an independent computation): the largest is the reported one
    double worst = 0.0;
    for (const auto& v : outer.vertices())
      worst = std::max(worst, geometry::fcl_signed_distance(P, v, 1e-9) + 1e-9);
    EXPECT_NEAR(s.bounded->clearance_given_m, worst, 1e-6) << K;
    if (K == 32) {
      EXPECT_LT(s.bounded->clearance_given_m, 0.2);  // of a ~1 m radius rock
    }
  }
}

TEST(ObstacleBound, PlanarFootprintIsBoundedToo) {
  // a 200-sided prism standing on z = 0 through the band at 1 m
  std::vector<Eigen::Vector2d> poly;
  poly.reserve(200);
  for (int i = 0; i < 200; ++i)
    poly.emplace_back(3.0 + std::cos(2 * M_PI * i / 200), 0.6 * std::sin(2 * M_PI * i / 200));
  const ConvexPolytope P = ConvexPolytope::prism(poly, 0.0, 3.0);
  const ObstacleSpec s = obstacle_from_polytope("silo", P, 2, true, 1.0, 0.2, false, 12);
  ASSERT_TRUE(s.bounded);
  EXPECT_LE(s.A.rows(), 12);
  EXPECT_EQ(s.bounded->exact_faces, 200);
  for (const auto& q : poly) EXPECT_LE((s.A * q - s.b).maxCoeff(), 1e-12);
  const double exact_area = 0.5 * 200 * 0.6 * std::sin(2 * M_PI / 200);
  EXPECT_NEAR(s.bounded->exact_size, exact_area, 1e-9);
  EXPECT_GT(s.bounded->size, exact_area);
  EXPECT_LT(s.bounded->size, 1.1 * exact_area);
  EXPECT_GT(s.bounded->clearance_given_m, 0.0);
  EXPECT_LT(s.bounded->clearance_given_m, 0.1);
}

TEST(ObstacleBound, ShapesWithinTheBoundAreUntouchedAndSmallBoundsAreRefused) {
  const ConvexPolytope oct = skewed_octahedron();
  const ObstacleSpec plain = obstacle_from_polytope("oct", oct, 3);
  const ObstacleSpec capped = obstacle_from_polytope("oct", oct, 3, true, 0, 0, false, 8);
  EXPECT_FALSE(capped.bounded);
  EXPECT_TRUE(same_bits(plain.A, capped.A));
  EXPECT_TRUE(same_bits(plain.b, capped.b));
  try {
    obstacle_from_polytope("oct", oct, 3, true, 0, 0, false, 4);
    ADD_FAILURE() << "max_faces 4 accepted in 3D";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_faces"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace skein::controller
