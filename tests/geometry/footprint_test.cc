// ConvexPolytope::footprint_xy: the planar controller's view of any convex obstacle over the
// vehicles' altitude band. References: points of P ∩ slab sampled from P's vertices (convex
// combinations, segments crossing a random height), and, for each footprint corner, a 1D search
// along the vertical line through it against P's own half-spaces. Neither uses the footprint's
// edge-crossing construction.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "geometry/mesh.h"
#include "geometry/polytope.h"
#include "tests/geometry/reference_support.h"

namespace skein::geometry {
namespace {

using test::random_rotation;

// min over z in [z_lo, z_hi] of max_f (a_f'(q, z) − b_f): ≤ 0 iff the vertical line through q
// meets P inside the slab. The function is convex in z: golden-section search.
double vertical_line_violation(const ConvexPolytope& P, const Eigen::Vector2d& q, double z_lo,
                               double z_hi) {
  auto g = [&](double z) { return (P.A() * Eigen::Vector3d(q.x(), q.y(), z) - P.b()).maxCoeff(); };
  double lo = z_lo, hi = z_hi;
  const double r = (std::sqrt(5.0) - 1) / 2;
  for (int it = 0; it < 200 && hi - lo > 0; ++it) {
    const double a = hi - r * (hi - lo), b = lo + r * (hi - lo);
    if (g(a) <= g(b))
      hi = b;
    else
      lo = a;
  }
  return std::min({g(lo), g(hi), g(z_lo), g(z_hi)});
}

// Random points of P ∩ slab: pick a height z0 in the slab, two points of P (vertices or random
// convex combinations of them) on either side of it, and take the segment's point at z0; plus P's
// vertices inside the slab.
std::vector<Eigen::Vector3d> sample_slab(const ConvexPolytope& P, double z_lo, double z_hi, int n,
                                         std::mt19937_64& rng) {
  const auto& V = P.vertices();
  std::vector<Eigen::Vector3d> out;
  for (const auto& v : V)
    if (v.z() >= z_lo && v.z() <= z_hi) out.push_back(v);
  std::uniform_real_distribution<double> u(0, 1);
  std::uniform_int_distribution<std::size_t> pick(0, V.size() - 1);
  auto random_point = [&] {
    if (u(rng) < 0.5) return V[pick(rng)];
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    double w = 0;
    for (const auto& v : V) {
      const double e = std::pow(u(rng), 4.0);  // skewed weights reach near the boundary
      p += e * v;
      w += e;
    }
    return Eigen::Vector3d(p / w);
  };
  const double zmin = std::max(z_lo, P.bounding_box().min().z()),
               zmax = std::min(z_hi, P.bounding_box().max().z());
  for (int tries = 0; static_cast<int>(out.size()) < n && tries < 50 * n; ++tries) {
    const double z0 = zmin + u(rng) * (zmax - zmin);
    const Eigen::Vector3d a = random_point(), b = random_point();
    if ((a.z() - z0) * (b.z() - z0) > 0) continue;
    if (a.z() == b.z()) {
      out.push_back(a);
      continue;
    }
    const double t = (z0 - a.z()) / (b.z() - a.z());
    out.push_back(a + t * (b - a));
  }
  return out;
}

// The footprint's self-consistency and its two claims against P.
void expect_footprint_of(const ConvexPolytope& P, double z_lo, double z_hi, std::mt19937_64& rng,
                         const std::string& what, int samples = 2000) {
  SCOPED_TRACE(what);
  const auto f = P.footprint_xy(z_lo, z_hi);
  ASSERT_TRUE(f.has_value());
  const double scale = std::max(1.0, P.bounding_box().diagonal().norm());
  ASSERT_EQ(f->A.cols(), 2);
  ASSERT_EQ(f->A.rows(), f->b.size());
  ASSERT_GE(f->A.rows(), 3);
  ASSERT_FALSE(f->vertices_xy_m.empty());
  for (int r = 0; r < f->A.rows(); ++r) EXPECT_NEAR(f->A.row(r).norm(), 1.0, 1e-12);
  // (1) contains the projection of every sampled point of P ∩ slab
  const auto pts = sample_slab(P, z_lo, z_hi, samples, rng);
  ASSERT_GT(pts.size(), 10u);
  double worst = -1e300;
  for (const auto& p : pts) worst = std::max(worst, (f->A * p.head<2>() - f->b).maxCoeff());
  EXPECT_LE(worst, 1e-12 * scale);
  // (2) every corner is the projection of a point of P ∩ slab
  for (const auto& q : f->vertices_xy_m)
    EXPECT_LE(vertical_line_violation(P, q, z_lo, z_hi), 1e-9 * scale) << q.transpose();
  // the rows are tight on the corners (the polygon is their hull, not bigger), corners CCW
  for (int r = 0; r < f->A.rows(); ++r) {
    double h = -1e300;
    for (const auto& q : f->vertices_xy_m) h = std::max(h, f->A.row(r).dot(q));
    EXPECT_NEAR(h, f->b(r), 1e-9 * scale) << "row " << r;
  }
  const auto& V = f->vertices_xy_m;
  if (V.size() >= 3) {
    for (std::size_t k = 0; k < V.size(); ++k) {
      const Eigen::Vector2d a = V[(k + 1) % V.size()] - V[k],
                            b = V[(k + 2) % V.size()] - V[(k + 1) % V.size()];
      EXPECT_GT(a.x() * b.y() - a.y() * b.x(), 0.0) << "corner " << k + 1 << " is not a left turn";
    }
  }
  EXPECT_NEAR(f->z_min_m, std::max(z_lo, P.bounding_box().min().z()), 0.0);
  EXPECT_NEAR(f->z_max_m, std::min(z_hi, P.bounding_box().max().z()), 0.0);
}

// Sorted corners, for comparison with analytic ones.
std::vector<Eigen::Vector2d> sorted(std::vector<Eigen::Vector2d> v) {
  std::sort(v.begin(), v.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() - 1e-9 || (std::abs(a.x() - b.x()) <= 1e-9 && a.y() < b.y());
  });
  return v;
}

void expect_corners(const FacesXY& f, std::vector<Eigen::Vector2d> expected) {
  const auto got = sorted(f.vertices_xy_m);
  expected = sorted(expected);
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t k = 0; k < got.size(); ++k) EXPECT_LT((got[k] - expected[k]).norm(), 1e-12) << k;
}

TEST(Footprint, RandomPolytopesPosesAndSlabsAgainstSampledReference) {
  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<double> u(-1, 1), pos(0, 1);
  int thin = 0, cut = 0;
  for (int trial = 0; trial < 60; ++trial) {
    // random points in a random box -> hull, random pose and scale
    const int n = 5 + trial % 30;
    const Eigen::Vector3d half(0.2 + 2 * pos(rng), 0.2 + 2 * pos(rng), 0.2 + 2 * pos(rng));
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < n; ++i)
      pts.emplace_back(half.x() * u(rng), half.y() * u(rng), half.z() * u(rng));
    const auto P0 = ConvexPolytope::from_points(pts);
    const auto P =
        P0.transformed(random_rotation(rng), Eigen::Vector3d(10 * u(rng), 10 * u(rng), 5 * u(rng)),
                       0.5 + 2 * pos(rng));
    const auto box = P.bounding_box();
    const double zmin = box.min().z(), zmax = box.max().z(), H = zmax - zmin;
    // slabs: inside, straddling the bottom or top, covering everything, of zero thickness
    const double a = zmin + H * pos(rng), b = zmin + H * pos(rng);
    const double kinds[][2] = {{std::min(a, b), std::max(a, b)},
                               {zmin - 0.3 * H, zmin + 0.2 * H},
                               {zmax - 0.2 * H, zmax + 0.3 * H},
                               {zmin - 1, zmax + 1},
                               {a, a}};
    for (const auto& s : kinds) {
      expect_footprint_of(P, s[0], s[1], rng,
                          "trial " + std::to_string(trial) + " slab [" + std::to_string(s[0]) +
                              ", " + std::to_string(s[1]) + "]",
                          600);
      thin += s[0] == s[1];
    }
    // the zero-thickness slab is the horizontal cut: equal to {p_xy : A_xy p_xy <= b − a_z z0}
    // evaluated from P's half-spaces (the planar cut the controller used to make)
    const auto f = P.footprint_xy(a, a);
    for (const auto& q : f->vertices_xy_m) {
      EXPECT_LE((P.A() * Eigen::Vector3d(q.x(), q.y(), a) - P.b()).maxCoeff(),
                1e-9 * std::max(1.0, box.diagonal().norm()));
      ++cut;
    }
  }
  EXPECT_EQ(thin, 60);
  EXPECT_GT(cut, 60 * 3);
}

TEST(Footprint, OctahedronAnalytic) {
  // |x| + |y| + |z| <= 1
  const auto P = ConvexPolytope::from_points(
      {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}});
  std::mt19937_64 rng(3);
  {  // a band through the equator: the widest cross-section, the square |x| + |y| <= 1
    const auto f = P.footprint_xy(-0.2, 0.6);
    ASSERT_TRUE(f);
    expect_corners(*f, {{1, 0}, {-1, 0}, {0, 1}, {0, -1}});
    EXPECT_EQ(f->A.rows(), 4);
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(f->b(r), std::sqrt(0.5), 1e-15);
    expect_footprint_of(P, -0.2, 0.6, rng, "equator");
  }
  {  // a band above it: the cross-section at its bottom, |x| + |y| <= 0.5
    const auto f = P.footprint_xy(0.5, 0.8);
    ASSERT_TRUE(f);
    expect_corners(*f, {{0.5, 0}, {-0.5, 0}, {0, 0.5}, {0, -0.5}});
    for (int r = 0; r < f->A.rows(); ++r) EXPECT_NEAR(f->b(r), 0.5 * std::sqrt(0.5), 1e-15);
    expect_footprint_of(P, 0.5, 0.8, rng, "upper band");
  }
  {  // touching the apex only: a point, given as four rows that admit exactly (0, 0)
    const auto f = P.footprint_xy(1.0, 2.0);
    ASSERT_TRUE(f);
    ASSERT_EQ(f->vertices_xy_m.size(), 1u);
    EXPECT_LT(f->vertices_xy_m[0].norm(), 1e-15);
    ASSERT_EQ(f->A.rows(), 4);
    EXPECT_LE((f->A * Eigen::Vector2d::Zero() - f->b).maxCoeff(), 1e-15);
    EXPECT_GT((f->A * Eigen::Vector2d(1e-6, 0) - f->b).maxCoeff(), 0.0);
    EXPECT_GT((f->A * Eigen::Vector2d(0, -1e-6) - f->b).maxCoeff(), 0.0);
    EXPECT_DOUBLE_EQ(f->z_min_m, 1.0);
    EXPECT_DOUBLE_EQ(f->z_max_m, 1.0);
  }
}

TEST(Footprint, SkewedOctahedronAnalytic) {
  // equator square |x| + |y| <= 1 at z = 0, apexes (1.2, 0.6, 1) (outside the square's shadow)
  // and (-0.4, 0, -1) (inside it)
  const Eigen::Vector3d top(1.2, 0.6, 1), bottom(-0.4, 0, -1);
  const auto P =
      ConvexPolytope::from_points({{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, top, bottom});
  ASSERT_FALSE(P.is_vertical_prism());
  EXPECT_THROW(P.faces_xy(), std::invalid_argument);
  std::mt19937_64 rng(5);
  {  // whole height: the hull of the square and the top apex's shadow
    const auto f = P.footprint_xy(-2, 2);
    ASSERT_TRUE(f);
    // (1, 0) stays a corner: it lies right of the edge (0, −1) → (1.2, 0.6)
    expect_corners(*f, {{-1, 0}, {0, 1}, {0, -1}, {1, 0}, {1.2, 0.6}});
    expect_footprint_of(P, -2, 2, rng, "whole");
  }
  {  // the cut at z = 0.5: the square shrunk halfway towards the top apex
    const auto f = P.footprint_xy(0.5, 0.5);
    ASSERT_TRUE(f);
    std::vector<Eigen::Vector2d> e;
    for (const Eigen::Vector2d& c : {Eigen::Vector2d(1, 0), Eigen::Vector2d(-1, 0),
                                     Eigen::Vector2d(0, 1), Eigen::Vector2d(0, -1)})
      e.push_back(0.5 * c + 0.5 * top.head<2>());
    expect_corners(*f, e);
    expect_footprint_of(P, 0.5, 0.5, rng, "cut at 0.5");
  }
  {  // a band [0.25, 0.75]: the hull of the cross-sections at its two ends
    const auto f = P.footprint_xy(0.25, 0.75);
    ASSERT_TRUE(f);
    std::vector<Eigen::Vector2d> pts;
    for (const double t : {0.25, 0.75})
      for (const Eigen::Vector2d& c : {Eigen::Vector2d(1, 0), Eigen::Vector2d(-1, 0),
                                       Eigen::Vector2d(0, 1), Eigen::Vector2d(0, -1)})
        pts.push_back((1 - t) * c + t * top.head<2>());
    // which of the 8 are corners: those not inside the hull of the others; the footprint's
    // polygon must contain all 8 and its corners must be among them
    for (const auto& p : pts) EXPECT_LE((f->A * p - f->b).maxCoeff(), 1e-12);
    for (const auto& q : f->vertices_xy_m) {
      double d = 1e300;
      for (const auto& p : pts) d = std::min(d, (p - q).norm());
      EXPECT_LT(d, 1e-12) << q.transpose();
    }
    expect_footprint_of(P, 0.25, 0.75, rng, "band");
  }
}

TEST(Footprint, TiltedBoxAnalytic) {
  // [-1, 1] x [-0.5, 0.5] x [-0.5, 0.5] rotated 45° about y: at z = 0 the section spans
  // x in ±0.5·√2; its whole shadow spans x in ±(cos + 0.5 sin) = ±0.75·√2; y stays ±0.5.
  const auto B = ConvexPolytope::box(Eigen::Vector3d(-1, -0.5, -0.5), Eigen::Vector3d(1, 0.5, 0.5));
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d p(3, -2, 1);
  const auto P = B.transformed(R, p);
  ASSERT_FALSE(P.is_vertical_prism());
  std::mt19937_64 rng(9);
  const double s = std::sqrt(2.0);
  {
    const auto f = P.footprint_xy(1.0, 1.0);
    ASSERT_TRUE(f);
    expect_corners(
        *f, {{3 - 0.5 * s, -2.5}, {3 + 0.5 * s, -2.5}, {3 + 0.5 * s, -1.5}, {3 - 0.5 * s, -1.5}});
    expect_footprint_of(P, 1.0, 1.0, rng, "cut through the centre");
  }
  {
    const auto f = P.footprint_xy(-10, 10);
    ASSERT_TRUE(f);
    expect_corners(
        *f,
        {{3 - 0.75 * s, -2.5}, {3 + 0.75 * s, -2.5}, {3 + 0.75 * s, -1.5}, {3 - 0.75 * s, -1.5}});
  }
  {  // a band of half-height 0.2 about the centre: x in ±(0.5·√2 + 0.2) (the section slides
     // 1 m in x per metre of z along the 45° faces)
    const auto f = P.footprint_xy(0.8, 1.2);
    ASSERT_TRUE(f);
    expect_corners(*f, {{3 - 0.5 * s - 0.2, -2.5},
                        {3 + 0.5 * s + 0.2, -2.5},
                        {3 + 0.5 * s + 0.2, -1.5},
                        {3 - 0.5 * s - 0.2, -1.5}});
    expect_footprint_of(P, 0.8, 1.2, rng, "band about the centre");
  }
}

TEST(Footprint, SlabMissingThePolytopeAndBadBounds) {
  const auto P = ConvexPolytope::from_points(
      {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0.3, 0, 1}, {0, 0, -1}});
  EXPECT_FALSE(P.footprint_xy(1.0 + 1e-9, 3.0).has_value());
  EXPECT_FALSE(P.footprint_xy(-5.0, -1.0 - 1e-9).has_value());
  EXPECT_TRUE(P.footprint_xy(1.0, 3.0).has_value());
  const auto prism = ConvexPolytope::prism({{0, 0}, {1, 0}, {0, 1}}, 0, 3);
  EXPECT_FALSE(prism.footprint_xy(3.5, 4.0).has_value());
  EXPECT_FALSE(prism.footprint_xy(-1.0, -0.1).has_value());
  try {
    P.footprint_xy(1.0, 0.5);
    FAIL() << "z_lo > z_hi accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("z_lo_m = 1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(P.footprint_xy(NAN, 0.5), std::invalid_argument);
  EXPECT_THROW(P.footprint_xy(0.0, INFINITY), std::invalid_argument);
}

// The shipped non-prism asset, as a scenario would place it.
TEST(Footprint, SkewOctahedronAsset) {
  const auto r = load_mesh(test::asset("skew_octahedron.obj"));
  EXPECT_FALSE(r.hulled);
  const auto P = ConvexPolytope::from_mesh(r.mesh).transformed(Eigen::Matrix3d::Identity(),
                                                               Eigen::Vector3d(20, 0, 1));
  ASSERT_FALSE(P.is_vertical_prism());
  std::mt19937_64 rng(13);
  // band [1.2, 1.3] (z 0.2..0.3 in the file): the hull of the two end sections, each the equator
  // square shrunk towards the top apex by t = z / 0.5
  const auto f = P.footprint_xy(1.2, 1.3);
  ASSERT_TRUE(f);
  std::vector<Eigen::Vector2d> pts;
  const Eigen::Vector2d apex(0.6, 0.3), off(20, 0);
  for (const double t : {0.4, 0.6})
    for (const Eigen::Vector2d& c : {Eigen::Vector2d(0.5, 0), Eigen::Vector2d(-0.5, 0),
                                     Eigen::Vector2d(0, 0.5), Eigen::Vector2d(0, -0.5)})
      pts.push_back(off + (1 - t) * c + t * apex);
  for (const auto& p : pts)
    EXPECT_LE((f->A * p - f->b).maxCoeff(), 1e-6) << p.transpose();  // float-rounded file
  for (const auto& q : f->vertices_xy_m) {
    double d = 1e300;
    for (const auto& p : pts) d = std::min(d, (p - q).norm());
    EXPECT_LT(d, 1e-6) << q.transpose();
  }
  expect_footprint_of(P, 1.2, 1.3, rng, "asset band");
  EXPECT_FALSE(P.footprint_xy(1.5 + 1e-6, 3).has_value());
}

// Prisms (every paper case): identical rows to faces_xy(), bit for bit, for any slab that meets
// them.
TEST(Footprint, VerticalPrismIsFacesXYBitForBit) {
  std::vector<ConvexPolytope> prisms = {
      ConvexPolytope::prism({{0, 0}, {2, 0}, {0, 1}}, -1, 2),
      ConvexPolytope::box(Eigen::Vector3d(-1, -2, 0), Eigen::Vector3d(3, 1, 3))};
  for (const char* name :
       {"triangle_prism.obj", "hex_prism.obj", "pillar.obj", "obstacles/hexagon_prism.obj",
        "obstacles/box_prism.obj", "obstacles/triangle_prism.obj"}) {
    const auto r = load_mesh(test::asset(name));
    std::vector<Eigen::Vector3d> pts;  // as the scenario places them: per-axis scale, then offset
    for (const auto& v : r.mesh.vertices_m)
      pts.push_back(Eigen::Vector3d(32, 1, 0) + Eigen::Vector3d(2, 3, 1.5).cwiseProduct(v));
    prisms.push_back(ConvexPolytope::from_points(pts));
  }
  for (std::size_t i = 0; i < prisms.size(); ++i) {
    const auto& P = prisms[i];
    ASSERT_TRUE(P.is_vertical_prism()) << i;
    const FacesXY g = P.faces_xy();
    const double z0 = P.bounding_box().min().z(), z1 = P.bounding_box().max().z();
    for (const auto& [lo, hi] :
         std::vector<std::pair<double, double>>{{z0, z1},
                                                {0.5 * (z0 + z1) - 0.1, 0.5 * (z0 + z1) + 0.1},
                                                {z1 - 0.01, z1 + 5},
                                                {z0 - 5, z0}}) {
      const auto f = P.footprint_xy(lo, hi);
      ASSERT_TRUE(f) << i;
      ASSERT_EQ(f->A.rows(), g.A.rows());
      EXPECT_EQ(std::memcmp(f->A.data(), g.A.data(), sizeof(double) * g.A.size()), 0) << i;
      EXPECT_EQ(std::memcmp(f->b.data(), g.b.data(), sizeof(double) * g.b.size()), 0) << i;
      EXPECT_EQ(f->vertices_xy_m.size(), g.vertices_xy_m.size());
    }
    // faces_xy's corners: the polygon, each on two of its rows
    EXPECT_EQ(static_cast<Eigen::Index>(g.vertices_xy_m.size()), g.A.rows()) << i;
    for (const auto& q : g.vertices_xy_m) {
      const Eigen::VectorXd s = g.A * q - g.b;
      EXPECT_LE(s.maxCoeff(), 1e-12);
      EXPECT_EQ((s.array().abs() <= 1e-9).count(), 2) << i;
    }
  }
}

}  // namespace
}  // namespace skein::geometry
