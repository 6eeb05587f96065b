// ConvexPolytope: both representations against analytic shapes and brute-force references.
#include "geometry/polytope.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "geometry/line_of_sight.h"
#include "tests/geometry/reference_support.h"

namespace skein::geometry {
namespace {

using test::make_ref_shape;
using test::random_rotation;
using test::ref_point_signed_distance;

void expect_consistent(const ConvexPolytope& P) {
  // rows unit norm; every vertex inside every half-space; every face has >= 3 vertices on its plane
  ASSERT_EQ(P.A().rows(), P.b().size());
  ASSERT_EQ(static_cast<std::size_t>(P.num_faces()), P.face_vertices().size());
  for (int f = 0; f < P.num_faces(); ++f) {
    EXPECT_NEAR(P.A().row(f).norm(), 1.0, 1e-12);
    ASSERT_GE(P.face_vertices()[f].size(), 3u);
    for (int i : P.face_vertices()[f])
      EXPECT_NEAR(P.A().row(f).dot(P.vertices()[i]), P.b()(f), 1e-9);
  }
  for (const auto& v : P.vertices()) EXPECT_LE((P.A() * v - P.b()).maxCoeff(), 1e-9);
  // no two faces share a plane
  for (int f = 0; f < P.num_faces(); ++f) {
    for (int g = f + 1; g < P.num_faces(); ++g)
      EXPECT_LT(P.A().row(f).dot(P.A().row(g)), 1.0 - 1e-9);
  }
  // Euler: V - E + F = 2
  int edges2 = 0;
  for (const auto& f : P.face_vertices()) edges2 += static_cast<int>(f.size());
  EXPECT_EQ(static_cast<int>(P.vertices().size()) - edges2 / 2 + P.num_faces(), 2);
  // mesh is closed, outward, and encloses the polytope's volume
  const TriangleMesh m = P.mesh();
  EXPECT_TRUE(mesh_is_closed_and_oriented(m));
  EXPECT_NEAR(mesh_volume(m), P.volume(), 1e-9 * std::max(1.0, P.volume()));
}

TEST(Polytope, BoxHasSixFacesEightVerticesAndTheRightVolume) {
  const auto P = ConvexPolytope::box(Eigen::Vector3d(-1, -2, -3), Eigen::Vector3d(1, 2, 3));
  expect_consistent(P);
  EXPECT_EQ(P.num_faces(), 6);
  EXPECT_EQ(P.vertices().size(), 8u);
  EXPECT_NEAR(P.volume(), 2 * 4 * 6, 1e-12);
  EXPECT_NEAR(P.centroid().norm(), 0.0, 1e-12);
  EXPECT_NEAR(P.support(Eigen::Vector3d(1, 1, 1)), 6.0, 1e-12);
  EXPECT_TRUE(P.contains(Eigen::Vector3d(0.9, 1.9, 2.9)));
  EXPECT_FALSE(P.contains(Eigen::Vector3d(1.1, 0, 0)));
  EXPECT_TRUE(P.contains(Eigen::Vector3d(1.1, 0, 0), 0.2));
}

TEST(Polytope, PointCloudHullDropsInteriorAndEdgePointsAndMergesCoplanarFacets) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 8; ++i)
    pts.emplace_back((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
  for (int i = 0; i < 200; ++i) pts.emplace_back(u(rng), u(rng), u(rng));  // interior
  for (int i = 0; i < 50; ++i) pts.emplace_back(1.0, u(rng), u(rng));      // on a face
  pts.emplace_back(0.0, 1.0, 1.0);                                         // on an edge
  const auto P = ConvexPolytope::from_points(pts);
  expect_consistent(P);
  EXPECT_EQ(P.num_faces(), 6);
  EXPECT_EQ(P.vertices().size(), 8u);
  EXPECT_NEAR(P.volume(), 8.0, 1e-12);
}

TEST(Polytope, PrismFromPolygonInEitherOrientation) {
  std::vector<Eigen::Vector2d> tri{{0, 0}, {2, 0}, {0, 1}};
  const auto P = ConvexPolytope::prism(tri, -1, 2);
  std::reverse(tri.begin(), tri.end());
  const auto Q = ConvexPolytope::prism(tri, -1, 2);
  for (const auto* X : {&P, &Q}) {
    expect_consistent(*X);
    EXPECT_EQ(X->num_faces(), 5);
    EXPECT_NEAR(X->volume(), 1.0 * 3.0, 1e-12);
    EXPECT_TRUE(X->is_vertical_prism());
    const FacesXY f = X->faces_xy();
    EXPECT_EQ(f.A.rows(), 3);
    EXPECT_NEAR(f.z_min_m, -1, 1e-15);
    EXPECT_NEAR(f.z_max_m, 2, 1e-15);
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(f.A.row(r).norm(), 1.0, 1e-12);
    // the 2D rows describe the triangle: (0.5, 0.25) inside, (1.5, 0.5) outside
    EXPECT_LE((f.A * Eigen::Vector2d(0.5, 0.25) - f.b).maxCoeff(), 0);
    EXPECT_GT((f.A * Eigen::Vector2d(1.5, 0.5) - f.b).maxCoeff(), 0);
  }
}

TEST(Polytope, BadInputThrowsNamingTheProblem) {
  EXPECT_THROW(ConvexPolytope::prism({{0, 0}, {1, 0}, {1, 1}, {0.8, 0.2}, {0, 1}}, 0, 1),
               std::invalid_argument);
  EXPECT_THROW(ConvexPolytope::prism({{0, 0}, {1, 0}, {2, 0}}, 0, 1), std::invalid_argument);
  EXPECT_THROW(ConvexPolytope::prism({{0, 0}, {1, 0}, {0, 1}}, 1, 1), std::invalid_argument);
  std::vector<Eigen::Vector3d> flat{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0.3, 0.2, 0}};
  try {
    ConvexPolytope::from_points(flat);
    FAIL() << "flat points accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("coplanar"), std::string::npos) << e.what();
  }
  std::vector<Eigen::Vector3d> nan{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, NAN}};
  EXPECT_THROW(ConvexPolytope::from_points(nan), std::invalid_argument);
  const auto B = ConvexPolytope::box(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
  Eigen::Matrix3d notR = Eigen::Matrix3d::Identity();
  notR(0, 0) = -1;
  EXPECT_THROW(B.transformed(notR, Eigen::Vector3d::Zero()), std::invalid_argument);
  EXPECT_THROW(B.transformed(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), 0.0),
               std::invalid_argument);
  EXPECT_NO_THROW(B.faces_xy());  // a box is a vertical prism
}

TEST(Polytope, TransformMapsBothRepresentations) {
  std::mt19937_64 rng(11);
  const auto P =
      ConvexPolytope::prism({{0.5, 0}, {0, 0.5}, {-0.5, 0}, {0, -0.5}, {0.4, -0.4}}, -0.5, 0.5);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Matrix3d R = random_rotation(rng);
    const Eigen::Vector3d p = Eigen::Vector3d::Random() * 3;
    const double s = 0.5 + trial * 0.05;
    const auto Q = P.transformed(R, p, s);
    expect_consistent(Q);
    EXPECT_NEAR(Q.volume(), P.volume() * s * s * s, 1e-12);
    EXPECT_LT((Q.centroid() - (p + s * R * P.centroid())).norm(), 1e-12);
    // rebuilding from the transformed vertices gives the same H-representation
    const auto Q2 = ConvexPolytope::from_points(Q.vertices());
    ASSERT_EQ(Q2.num_faces(), Q.num_faces());
    for (int f = 0; f < Q.num_faces(); ++f) {
      double best = 1e9;
      for (int g = 0; g < Q2.num_faces(); ++g) {
        best =
            std::min(best, (Q.A().row(f) - Q2.A().row(g)).norm() + std::abs(Q.b()(f) - Q2.b()(g)));
      }
      EXPECT_LT(best, 1e-9);
    }
  }
}

TEST(Polytope, InflationOffsetsEveryFaceAndRecomputesVertices) {
  const auto P = ConvexPolytope::box(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1));
  const auto Q = P.inflated(0.25);
  expect_consistent(Q);
  EXPECT_NEAR(Q.volume(), 2.5 * 2.5 * 2.5, 1e-12);
  const auto S = P.inflated(-0.5);
  expect_consistent(S);
  EXPECT_NEAR(S.volume(), 1.0, 1e-12);
  // a square pyramid (4 faces meet at the apex, a non-simple vertex): the rows are kept exactly
  const auto T =
      ConvexPolytope::from_points({{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, {0, 0, 1}});
  const auto Ti = T.inflated(0.1);
  expect_consistent(Ti);
  for (int f = 0; f < T.num_faces(); ++f) {
    // the same rows, b + r
    bool found = false;
    for (int g = 0; g < Ti.num_faces(); ++g) {
      if ((T.A().row(f) - Ti.A().row(g)).norm() < 1e-12 &&
          std::abs(T.b()(f) + 0.1 - Ti.b()(g)) < 1e-12)
        found = true;
    }
    EXPECT_TRUE(found) << "face " << f;
  }
  // the inflated body is a superset of the Minkowski sum with the ball: every point within 0.1 of T
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.3, 1.3);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng) * 0.7 + 0.3);
    if (T.signed_distance(p) <= 0.1) {
      EXPECT_TRUE(Ti.contains(p, 1e-12));
    }
  }
}

TEST(Polytope, FromHalfspacesMatchesTheBoxAndDropsRedundantRows) {
  Eigen::MatrixXd A(7, 3);
  A << 1, 0, 0, -1, 0, 0, 0, 2, 0, 0, -2, 0, 0, 0, 1, 0, 0, -1, 1, 1, 1;
  Eigen::VectorXd b(7);
  b << 1, 1, 2, 2, 1, 1, 100;  // the last row is redundant; rows 2-3 not normalised
  const auto P = ConvexPolytope::from_halfspaces(A, b, Eigen::Vector3d::Zero());
  expect_consistent(P);
  EXPECT_EQ(P.num_faces(), 6);
  EXPECT_NEAR(P.volume(), 8.0, 1e-12);
  EXPECT_THROW(ConvexPolytope::from_halfspaces(A, b, Eigen::Vector3d(5, 0, 0)),
               std::invalid_argument);
}

TEST(Polytope, SupportEqualsBruteForceOverVertices) {
  std::mt19937_64 rng(5);
  const auto P = ConvexPolytope::from_mesh(load_mesh(test::asset("rock.ply")).mesh);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d c = Eigen::Vector3d::Random();
    double h = -1e300;
    for (const auto& v : P.vertices()) h = std::max(h, c.dot(v));
    EXPECT_DOUBLE_EQ(P.support(c), h);
  }
}

TEST(Polytope, SignedDistanceMatchesTriangleReference) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const char* name : {"triangle_prism.obj", "hex_prism.obj", "box.stl", "pillar.obj",
                           "rock.ply", "thin_wall.stl"}) {
    const auto P = ConvexPolytope::from_mesh(load_mesh(test::asset(name)).mesh);
    expect_consistent(P);
    const auto ref = make_ref_shape(P.mesh());
    for (int i = 0; i < 5000; ++i) {
      const Eigen::Vector3d p(u(rng) * 1.5, u(rng) * 1.5, u(rng) * 1.0);
      ASSERT_NEAR(P.signed_distance(p), ref_point_signed_distance(ref, p), 1e-12)
          << name << " at " << p.transpose();
      EXPECT_NEAR((P.closest_point(p) - p).norm(), std::max(0.0, P.signed_distance(p)), 1e-12);
    }
  }
}

TEST(Polytope, CentroidAndVolumeOfATetrahedron) {
  const auto T = ConvexPolytope::from_points({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}});
  EXPECT_NEAR(T.volume(), 1.0 / 6.0, 1e-15);
  EXPECT_LT((T.centroid() - Eigen::Vector3d(0.25, 0.25, 0.25)).norm(), 1e-15);
  EXPECT_FALSE(T.is_vertical_prism());
  EXPECT_THROW(T.faces_xy(), std::invalid_argument);
}

}  // namespace
}  // namespace skein::geometry
