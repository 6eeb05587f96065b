// controller/cost_to_go: the visibility graph and Dijkstra distances of docs/robust_design.md §3,
// checked against the study script (tools/robust_study/cost_to_go.py), dense sampling of segments,
// Floyd–Warshall on the same graph, and hand-computed paths in 2D and 3D.
#include "controller/cost_to_go.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace skein::controller {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Eigen::VectorXd v2(double x, double y) {
  Eigen::VectorXd p(2);
  p << x, y;
  return p;
}

Eigen::VectorXd v3(double x, double y, double z) {
  Eigen::VectorXd p(3);
  p << x, y, z;
  return p;
}

// Axis-aligned box [x0, x1] × [y0, y1] with every face offset outward by d, written as the study
// script writes it (inflate(): x0 − d, x1 + d, ...), so the b entries are the same doubles.
CostToGoObstacle box2(int id, double x0, double x1, double y0, double y1, double d) {
  CostToGoObstacle o;
  o.id = id;
  o.A.resize(4, 2);
  o.A << 1, 0, -1, 0, 0, 1, 0, -1;
  o.b.resize(4);
  o.b << x1 + d, -(x0 - d), y1 + d, -(y0 - d);
  return o;
}

// A box in 3D: [lo, hi] per axis, rows +e_x, −e_x, +e_y, −e_y, +e_z, −e_z.
CostToGoObstacle box3(int id, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  CostToGoObstacle o;
  o.id = id;
  o.A = Eigen::MatrixXd::Zero(6, 3);
  o.b.resize(6);
  for (Eigen::Index k = 0; k < 3; ++k) {
    o.A(2 * k, k) = 1;
    o.b[2 * k] = hi[k];
    o.A(2 * k + 1, k) = -1;
    o.b[2 * k + 1] = -lo[k];
  }
  return o;
}

// H-representation of a convex polygon from its counter-clockwise vertices (unit outward normals).
CostToGoObstacle polygon(int id, const std::vector<Eigen::Vector2d>& ccw) {
  CostToGoObstacle o;
  o.id = id;
  const int n = static_cast<int>(ccw.size());
  o.A.resize(n, 2);
  o.b.resize(n);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d e = ccw[(k + 1) % n] - ccw[k];
    const Eigen::Vector2d nrm = Eigen::Vector2d(e.y(), -e.x()).normalized();
    o.A.row(k) = nrm.transpose();
    o.b[k] = nrm.dot(ccw[k]);
  }
  return o;
}

double uni(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// A random convex polygon: a rotated rectangle or a polygon inscribed in a circle (3-8 sides),
// centre in [lo, hi]²; its vertices are returned too.
CostToGoObstacle random_polygon(std::mt19937& rng, int id, double lo, double hi,
                                std::vector<Eigen::Vector2d>* verts = nullptr) {
  const Eigen::Vector2d c(uni(rng, lo, hi), uni(rng, lo, hi));
  std::vector<Eigen::Vector2d> v;
  if (uni(rng, 0, 1) < 0.5) {
    const double hx = uni(rng, 0.3, 2.5), hy = uni(rng, 0.3, 2.5), th = uni(rng, 0, M_PI);
    const Eigen::Rotation2Dd R(th);
    for (const auto& s : {Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, -1), Eigen::Vector2d(1, 1),
                          Eigen::Vector2d(-1, 1)})
      v.push_back(c + R * Eigen::Vector2d(s.x() * hx, s.y() * hy));
  } else {
    const int n = std::uniform_int_distribution<int>(3, 8)(rng);
    const double r = uni(rng, 0.5, 3.0);
    std::vector<double> ang;
    for (;;) {  // distinct angles (no zero-length edge)
      ang.clear();
      for (int k = 0; k < n; ++k) ang.push_back(uni(rng, 0, 2 * M_PI));
      std::sort(ang.begin(), ang.end());
      double gap = ang.front() + 2 * M_PI - ang.back();
      for (int k = 1; k < n; ++k) gap = std::min(gap, ang[k] - ang[k - 1]);
      if (gap > 0.1) break;
    }
    for (double a : ang) v.push_back(c + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  if (verts) *verts = v;
  return polygon(id, v);
}

// A random rotated 3D box, centre in [lo, hi]³.
CostToGoObstacle random_box3(std::mt19937& rng, int id, double lo, double hi) {
  const Eigen::Vector3d c(uni(rng, lo, hi), uni(rng, lo, hi), uni(rng, lo, hi));
  const Eigen::Vector3d h(uni(rng, 0.3, 2.0), uni(rng, 0.3, 2.0), uni(rng, 0.3, 2.0));
  const Eigen::Matrix3d R =
      Eigen::Quaterniond(uni(rng, -1, 1), uni(rng, -1, 1), uni(rng, -1, 1), uni(rng, -1, 1))
          .normalized()
          .toRotationMatrix();
  CostToGoObstacle o;
  o.id = id;
  o.A.resize(6, 3);
  o.b.resize(6);
  for (int k = 0; k < 3; ++k)
    for (int s = 0; s < 2; ++s) {
      const Eigen::Vector3d n = (s ? -1.0 : 1.0) * R.col(k);
      o.A.row(2 * k + s) = n.transpose();
      o.b[2 * k + s] = n.dot(c) + h[k];
    }
  return o;
}

// Depth of p inside {A p ≤ b} (min_f b_f − a_f'p), the test's own.
double depth_of(const CostToGoObstacle& o, const Eigen::VectorXd& p) {
  double d = kInf;
  for (Eigen::Index f = 0; f < o.A.rows(); ++f) d = std::min(d, o.b[f] - o.A.row(f).dot(p));
  return d;
}

int node_at(const CostToGoGraph& g, const Eigen::VectorXd& p, double tol = 1e-12) {
  for (int i = 0; i < static_cast<int>(g.nodes().size()); ++i)
    if ((g.nodes()[i].p - p).lpNorm<Eigen::Infinity>() <= tol) return i;
  return -1;
}

// ---------------------------------------------------------------------------------------------
// Case 3 (docs/robust_design.md §3 table, row "1.76 m (b = 1.60, W lag)"). The script inflates by
// RV + box, RV = 0.0397 + 0.0231348 + 0.1, and puts the nodes at the corners of the box inflated by
// a further EPS = 0.05 m on every face, i.e. a corner moves by (±0.05, ±0.05) = 0.05·√2 along the
// bisector. This module pushes by push_m along the normalised sum of the active normals, so the
// script's convention is push_m = 0.05·√2 for these right-angled corners. The reference numbers
// are the script's own (printed with repr()).
constexpr double kRv = 0.0397 + 0.0231348 + 0.1;
constexpr double kEps = 0.05;
struct Wall {
  double x0, x1, y0, y1;
};
constexpr Wall kWall1{6.0, 12.0, 0.3, 3.3}, kWall2{21.0, 25.0, -0.2, 2.8};

CostToGoGraph case3(double delta, const Eigen::VectorXd& target, double push = kEps * M_SQRT2) {
  return CostToGoGraph::build(2, target,
                              {box2(1, kWall1.x0, kWall1.x1, kWall1.y0, kWall1.y1, delta),
                               box2(2, kWall2.x0, kWall2.x1, kWall2.y0, kWall2.y1, delta)},
                              push);
}

// The script's node list for one wall: (x0, y0), (x0, y1), (x1, y0), (x1, y1) of inflate(w, δ+ε).
std::vector<Eigen::VectorXd> script_corners(const Wall& w, double delta) {
  const double d = delta + kEps;
  return {v2(w.x0 - d, w.y0 - d), v2(w.x0 - d, w.y1 + d), v2(w.x1 + d, w.y0 - d),
          v2(w.x1 + d, w.y1 + d)};
}

TEST(CostToGo, Case3MatchesTheStudyScript) {
  const double delta = kRv + 1.60;  // 1.7628348 in the script
  // ---- target 1 (16, 0) from (0, 0)
  const CostToGoGraph g1 = case3(delta, v2(16, 0));
  ASSERT_EQ(g1.nodes().size(), 9u);  // §3: "Size in case 3: 9 nodes"
  EXPECT_EQ(g1.nodes()[0].p, v2(16, 0));
  // every node where the script has it, with the script's Dijkstra distance
  std::vector<Eigen::VectorXd> sn{v2(16, 0)};
  for (const Wall& w : {kWall1, kWall2})
    for (const auto& c : script_corners(w, delta)) sn.push_back(c);
  const double script_dist1[9] = {0.0,
                                  12.28506064762389,
                                  15.186674122942065,
                                  2.6593910476238873,
                                  5.561004522942063,
                                  3.769552485930137,
                                  5.6068054098730835,
                                  11.39522208593014,
                                  13.232475009873085};
  for (int k = 0; k < 9; ++k) {
    const int i = node_at(g1, sn[k], 1e-12);
    ASSERT_GE(i, 0) << "script node " << k << " missing";
    EXPECT_NEAR(g1.nodes()[i].dist_m, script_dist1[k], 1e-9 * (1 + script_dist1[k])) << k;
  }
  const double c1 = g1.cost_to_go(v2(0, 0));
  EXPECT_NEAR(c1, 16.7371412336176, 1e-9 * 16.7371412336176);
  // by hand: under wall 1, along its lower face
  const Eigen::VectorXd a = sn[1], b = sn[3];  // (4.19, −1.51), (13.81, −1.51)
  EXPECT_NEAR(c1, a.norm() + (b - a).norm() + (v2(16, 0) - b).norm(), 1e-12);
  const int car = g1.carrot(v2(0, 0));
  ASSERT_EQ(car, node_at(g1, a));
  ASSERT_EQ(g1.nodes()[car].next, node_at(g1, b));
  EXPECT_EQ(g1.nodes()[g1.nodes()[car].next].next, 0);
  EXPECT_FALSE(g1.visible(v2(0, 0), v2(16, 0)));
  // the hover points of the script: stop in front of wall 1 vs dip under it
  EXPECT_NEAR(g1.cost_to_go(v2(6.0 - delta - kEps, 0.0)), 13.79789544762389, 1e-9 * 14);
  EXPECT_NEAR(g1.cost_to_go(v2(6.5, 0.3 - delta - kEps)), 9.97222584762389, 1e-9 * 10);
  EXPECT_EQ(g1.carrot(v2(6.5, 0.3 - delta - kEps)), node_at(g1, b));

  // ---- target 2 (30, −1) from (16, 0)
  const CostToGoGraph g2 = case3(delta, v2(30, -1));
  const double c2 = g2.cost_to_go(v2(16, 0));
  EXPECT_NEAR(c2, 14.739449402393852, 1e-9 * 14.739449402393852);
  const int car2 = g2.carrot(v2(16, 0));
  ASSERT_GE(car2, 0);
  EXPECT_LE((g2.nodes()[car2].p - v2(19.1871652, -2.0128348000000003)).norm(), 1e-12);
  const int nx2 = g2.nodes()[car2].next;
  ASSERT_GE(nx2, 0);
  EXPECT_LE((g2.nodes()[nx2].p - v2(26.8128348, -2.0128348000000003)).norm(), 1e-12);
  EXPECT_EQ(g2.nodes()[nx2].next, 0);

  // ---- nominal inflation (r_v only): target 1 in plain sight, target 2 grazes wall 2's corner
  const CostToGoGraph n1 = case3(kRv, v2(16, 0));
  EXPECT_EQ(n1.carrot(v2(0, 0)), 0);
  EXPECT_DOUBLE_EQ(n1.cost_to_go(v2(0, 0)), 16.0);
  const CostToGoGraph n2 = case3(kRv, v2(30, -1));
  EXPECT_NEAR(n2.cost_to_go(v2(16, 0)), 14.036460069722882, 1e-9 * 14);
  EXPECT_EQ(n2.nodes()[n2.carrot(v2(16, 0))].next, 0);
}

// ---------------------------------------------------------------------------------------------
// Visibility vs dense sampling. For unit rows, g(x) = min_f b_f − a_f'x is 1-Lipschitz, so with
// samples at spacing h the true supremum over the open segment is within h/2 of the sampled
// maximum. visible() says "blocked" iff sup g > kCostToGoTolM; undecidable (skipped) only when the
// sampled maximum lies in (tol − h/2, tol].
struct Sampled {
  bool decided;
  bool blocked;
};
Sampled sample_segment(const std::vector<CostToGoObstacle>& obs, const Eigen::VectorXd& a,
                       const Eigen::VectorXd& b, int samples) {
  const Eigen::VectorXd d = b - a;
  const double h = d.norm() / samples;
  bool blocked = false, undecided = false;
  for (const CostToGoObstacle& o : obs) {
    // g(a + t d) = min_f (b_f − a_f'a) − t a_f'd, sampled at t = (k + ½)/samples ∈ (0, 1)
    const Eigen::VectorXd c0 = o.b - o.A * a, c1 = o.A * d;
    double best = -kInf;
    for (int k = 0; k < samples; ++k) {
      const double t = (k + 0.5) / samples;
      double g = kInf;
      for (Eigen::Index f = 0; f < c0.size(); ++f) g = std::min(g, c0[f] - t * c1[f]);
      best = std::max(best, g);
    }
    if (best > kCostToGoTolM + 1e-12)
      blocked = true;
    else if (best + h / 2 > kCostToGoTolM - 1e-12)
      undecided = true;
  }
  return {blocked || !undecided, blocked};
}

TEST(CostToGo, VisibilityAgreesWithDenseSampling) {
  for (int dims : {2, 3}) {
    std::mt19937 rng(dims == 2 ? 20261215u : 31337u);
    int blocked = 0, clear = 0, skipped = 0;
    for (int inst = 0; inst < 120; ++inst) {
      std::vector<CostToGoObstacle> obs;
      // 3D boxes fill less of their cube than 2D polygons of their square: more of them
      const int m = dims == 2 ? std::uniform_int_distribution<int>(1, 4)(rng)
                              : std::uniform_int_distribution<int>(3, 8)(rng);
      obs.reserve(static_cast<size_t>(m));
      for (int k = 0; k < m; ++k)
        obs.push_back(dims == 2 ? random_polygon(rng, k, 0, 10) : random_box3(rng, k, 0, 10));
      const Eigen::VectorXd far = Eigen::VectorXd::Constant(dims, 1e3);
      const CostToGoGraph g = CostToGoGraph::build(dims, far, obs);
      for (int s = 0; s < 25; ++s) {
        Eigen::VectorXd a(dims), b(dims);
        for (int c = 0; c < dims; ++c) {
          a[c] = dims == 2 ? uni(rng, -2, 12) : uni(rng, 0, 10);
          b[c] = dims == 2 ? uni(rng, -2, 12) : uni(rng, 0, 10);
        }
        const Sampled ref = sample_segment(obs, a, b, 2000);
        if (!ref.decided) {
          ++skipped;
          continue;
        }
        (ref.blocked ? blocked : clear)++;
        ASSERT_EQ(g.visible(a, b), !ref.blocked)
            << "dims " << dims << " instance " << inst << " segment " << s;
        ASSERT_EQ(g.visible(b, a), !ref.blocked) << "symmetry";
      }
    }
    // the test discriminates: both answers occur often, undecidable cases are rare
    const int total = blocked + clear + skipped;
    EXPECT_GT(blocked, total / 5) << dims;
    EXPECT_GT(clear, total / 5) << dims;
    EXPECT_LT(skipped, total / 100 + 1) << dims;
    std::printf("[ visibility %dD ] blocked %d, clear %d, skipped (tangency band) %d\n", dims,
                blocked, clear, skipped);
  }
}

// A field of many obstacles (a city) is searched through a grid of cells; the answer must be the
// one of every obstacle alone (each single-obstacle graph tests its obstacle directly), for random
// segments and for the ones a grid gets wrong first: along cell boundaries and obstacle faces,
// through cell corners, from outside the grid, of zero length; with unbounded obstacles mixed in.
TEST(CostToGo, AFieldOfObstaclesSeesWhatEachObstacleAloneSees) {
  int checked = 0, blocked = 0;
  for (int dims : {2, 3}) {
    std::mt19937 rng(dims == 2 ? 20261225u : 4242u);
    for (int inst = 0; inst < 12; ++inst) {
      std::vector<CostToGoObstacle> obs;
      const int m = std::uniform_int_distribution<int>(16, 220)(rng);
      const bool lattice = inst % 3 == 0;  // buildings on a lattice: faces on common lines
      for (int k = 0; k < m; ++k) {
        if (lattice) {
          const int col = k % 15, row = k / 15;
          const double x = 4.0 * col, y = 4.0 * row;
          obs.push_back(dims == 2
                            ? box2(k, x, x + 2, y, y + 2, 0.0)
                            : box3(k, Eigen::Vector3d(x, y, 0), Eigen::Vector3d(x + 2, y + 2, 3)));
        } else {
          obs.push_back(dims == 2 ? random_polygon(rng, k, 0, 60) : random_box3(rng, k, 0, 60));
        }
      }
      if (inst % 4 == 1) {  // an unbounded one: a half-space below y = −5
        CostToGoObstacle half{m, Eigen::MatrixXd::Zero(1, dims), Eigen::VectorXd(1)};
        half.A(0, 1) = 1;
        half.b << -5;
        obs.push_back(half);
      }
      const Eigen::VectorXd far = Eigen::VectorXd::Constant(dims, 1e3);
      const CostToGoGraph g = CostToGoGraph::build(dims, far, obs);
      std::vector<CostToGoGraph> alone;
      alone.reserve(obs.size());
      for (const auto& o : obs) alone.push_back(CostToGoGraph::build(dims, far, {o}));
      auto point = [&](int kind) {
        Eigen::VectorXd p(dims);
        for (int c = 0; c < dims; ++c) {
          if (kind == 0)
            p[c] = uni(rng, -10, 70);
          else
            p[c] = 2.0 * std::uniform_int_distribution<int>(-3, 32)(rng);  // on lattice lines
        }
        return p;
      };
      for (int s = 0; s < 400; ++s) {
        const int kind = s % 4 == 0 ? 1 : 0;
        Eigen::VectorXd a = point(kind), b = point(kind);
        if (s % 7 == 3) b = a;                         // zero length
        if (s % 11 == 5) b[0] = a[0];                  // axis-aligned
        if (s % 13 == 6) b = a + (b - a).cwiseSign();  // diagonal through corners
        bool ref = true;
        for (const auto& one : alone) ref = ref && one.visible(a, b);
        ASSERT_EQ(g.visible(a, b), ref)
            << "dims " << dims << " instance " << inst << " segment " << s << " from "
            << a.transpose() << " to " << b.transpose();
        ++checked;
        blocked += ref ? 0 : 1;
      }
    }
  }
  EXPECT_GT(blocked, checked / 5);
  EXPECT_LT(blocked, checked * 4 / 5);
}

// The tangency conventions, exactly: a face or vertex touched, or a face run along, is not entered;
// 1 µm deeper is.
TEST(CostToGo, TouchingOrRunningAlongAFaceIsNotEntering) {
  const CostToGoGraph g =
      CostToGoGraph::build(2, v2(50, 50), {box2(0, 0, 2, 0, 1, 0.0)}, 0.05);  // [0,2]×[0,1]
  EXPECT_TRUE(g.visible(v2(-1, 1), v2(3, 1)));  // along the top face, past both ends
  EXPECT_FALSE(g.visible(v2(-1, 1 - 1e-6), v2(3, 1 - 1e-6)));
  EXPECT_TRUE(g.visible(v2(0, 0.2), v2(0, 0.8)));          // on the left face
  EXPECT_TRUE(g.visible(v2(1, 2), v2(3, 0)));              // touches the vertex (2, 1) only
  EXPECT_FALSE(g.visible(v2(1, 2 - 1e-6), v2(3, -1e-6)));  // cuts the corner by ~0.7 µm
  EXPECT_TRUE(g.visible(v2(-1, 0.5), v2(0, 0.5)));         // ends on a face from outside
  EXPECT_FALSE(g.visible(v2(0, 0.5), v2(1e-3, 0.5)));      // starts on a face, goes in
  EXPECT_FALSE(g.visible(v2(0.5, 0.5), v2(0.5, 0.5)));     // a point inside
  EXPECT_TRUE(g.visible(v2(-0.5, 0.5), v2(-0.5, 0.5)));    // a point outside

  // polygons: every edge is visible (runs along a face), every diagonal crosses the interior
  std::mt19937 rng(7);
  for (int k = 0; k < 200; ++k) {
    std::vector<Eigen::Vector2d> vs;
    const CostToGoObstacle o = random_polygon(rng, k, 0, 10, &vs);
    const CostToGoGraph gp = CostToGoGraph::build(2, v2(100, 100), {o});
    const int n = static_cast<int>(vs.size());
    for (int i = 0; i < n; ++i) {
      EXPECT_TRUE(gp.visible(vs[i], vs[(i + 1) % n])) << k << " edge " << i;
      for (int j = i + 2; j < n; ++j)
        if (!(i == 0 && j == n - 1)) {
          EXPECT_FALSE(gp.visible(vs[i], vs[j])) << k << " diagonal " << i << "-" << j;
        }
    }
  }
  // 3D: along a cube's edge and across a face's plane: not entering; through the cube: entering
  const CostToGoGraph g3 = CostToGoGraph::build(
      3, v3(50, 50, 50), {box3(0, Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1))});
  EXPECT_TRUE(g3.visible(v3(-2, 1, 1), v3(2, 1, 1)));
  EXPECT_TRUE(g3.visible(v3(-2, 0.3, 1), v3(2, -0.4, 1)));  // lies on the top face
  EXPECT_FALSE(g3.visible(v3(-2, 0.3, 1 - 1e-6), v3(2, -0.4, 1 - 1e-6)));
}

// Unbounded obstacles (a half-plane, a wedge, a capped strip, a box without its lid) block
// everywhere, also far from their vertices: no bounding-box shortcut may be taken for them.
TEST(CostToGo, UnboundedObstaclesBlockFarFromTheirVertices) {
  const double r = 1 / std::sqrt(2.0);
  CostToGoObstacle half{1, Eigen::MatrixXd(1, 2), Eigen::VectorXd(1)};
  half.A << 0, 1;  // y ≤ −10
  half.b << -10;
  CostToGoObstacle wedge{2, Eigen::MatrixXd(2, 2), Eigen::VectorXd::Zero(2)};
  wedge.A << -r, r, -r, -r;  // x ≥ |y|
  CostToGoObstacle strip{3, Eigen::MatrixXd(3, 2), Eigen::VectorXd(3)};
  strip.A << -1, 0, 0, 1, 0, -1;  // x ≥ −20, |y − 30| ≤ 1
  strip.b << 20, 31, -29;
  const CostToGoGraph g = CostToGoGraph::build(2, v2(-5, 0), {half, wedge, strip}, 0.05);
  // the wedge's apex and the strip's two corners, pushed; the half-plane has none
  ASSERT_EQ(g.nodes().size(), 4u);
  EXPECT_LE((g.nodes()[1].p - v2(-0.05, 0)).norm(), 1e-15);
  EXPECT_FALSE(g.visible(v2(100, -1), v2(100, 1)));     // across the wedge, 100 m from its apex
  EXPECT_TRUE(g.visible(v2(100, 101), v2(100, 101)));   // a point outside all three
  EXPECT_FALSE(g.visible(v2(500, 28), v2(500, 32)));    // across the strip, far from its cap
  EXPECT_FALSE(g.visible(v2(-1e3, -9), v2(1e3, -11)));  // dips into the half-plane
  EXPECT_TRUE(g.visible(v2(-1e3, -10), v2(-1, -10)));   // runs along it (and left of the wedge)
  // 3D: the unit cube without its top face is a well, unbounded upwards
  CostToGoObstacle well = box3(4, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1));
  well.A.conservativeResize(5, 3);  // rows +x, −x, +y, −y, +z, −z: drop +z
  well.A.row(4) << 0, 0, -1;
  well.b.conservativeResize(5);
  well.b[4] = 0;
  const CostToGoGraph g3 = CostToGoGraph::build(3, v3(5, 5, 0), {well});
  EXPECT_EQ(g3.nodes().size(), 5u);
  EXPECT_FALSE(g3.visible(v3(-1, 0.5, 100), v3(2, 0.5, 100)));
  EXPECT_TRUE(g3.visible(v3(-1, 0.5, 100), v3(-1, 2, 100)));
}

// ---------------------------------------------------------------------------------------------
// Dijkstra vs Floyd–Warshall on the same graph (edges rebuilt from visible() over node pairs).
std::vector<CostToGoObstacle> random_field(std::mt19937& rng, int m, double lo, double hi) {
  std::vector<CostToGoObstacle> obs;
  obs.reserve(static_cast<size_t>(std::max(m, 0)));
  for (int k = 0; k < m; ++k) obs.push_back(random_polygon(rng, 100 + k, lo, hi));
  return obs;
}

Eigen::VectorXd random_free_point(std::mt19937& rng, const std::vector<CostToGoObstacle>& obs,
                                  double lo, double hi) {
  for (;;) {
    Eigen::VectorXd p = v2(uni(rng, lo, hi), uni(rng, lo, hi));
    bool free = true;
    for (const auto& o : obs) free = free && depth_of(o, p) <= 0;
    if (free) return p;
  }
}

TEST(CostToGo, DijkstraMatchesFloydWarshall) {
  int multi_hop = 0, unreachable = 0;
  for (unsigned seed = 1; seed <= 30; ++seed) {
    std::mt19937 rng(seed);
    const int m = std::uniform_int_distribution<int>(1, 10)(rng);
    const auto obs = random_field(rng, m, 0, 20);
    const Eigen::VectorXd target = random_free_point(rng, obs, -2, 22);
    const CostToGoGraph g = CostToGoGraph::build(2, target, obs);
    const auto& nd = g.nodes();
    const int V = static_cast<int>(nd.size());
    std::vector<std::vector<double>> D(V, std::vector<double>(V, kInf));
    for (int i = 0; i < V; ++i) {
      D[i][i] = 0;
      for (int j = 0; j < V; ++j)
        if (i != j && g.visible(nd[i].p, nd[j].p)) D[i][j] = (nd[i].p - nd[j].p).norm();
    }
    for (int k = 0; k < V; ++k)
      for (int i = 0; i < V; ++i)
        for (int j = 0; j < V; ++j) D[i][j] = std::min(D[i][j], D[i][k] + D[k][j]);
    for (int i = 0; i < V; ++i) {
      if (D[i][0] == kInf) {
        EXPECT_EQ(nd[i].dist_m, kInf) << seed << " node " << i;
        EXPECT_EQ(nd[i].next, -1);
        ++unreachable;
        continue;
      }
      EXPECT_NEAR(nd[i].dist_m, D[i][0], 1e-12) << seed << " node " << i;
      if (i == 0) {
        EXPECT_EQ(nd[0].next, -1);
        continue;
      }
      // the path is made of graph edges and adds up
      const int nx = nd[i].next;
      ASSERT_GE(nx, 0);
      ASSERT_LT(nx, V);
      EXPECT_TRUE(g.visible(nd[i].p, nd[nx].p));
      EXPECT_NEAR(nd[i].dist_m, (nd[i].p - nd[nx].p).norm() + nd[nx].dist_m, 1e-12);
      if (nx != 0) ++multi_hop;
    }
  }
  EXPECT_GT(multi_hop, 50);  // the fields are cluttered enough for real paths
  std::printf("[ dijkstra ] multi-hop nodes %d, unreachable nodes %d\n", multi_hop, unreachable);
}

// ---------------------------------------------------------------------------------------------
TEST(CostToGo, StraightLineWhenNothingBlocks) {
  // two boxes off to the side of the line (0, 0) → (10, 0)
  const CostToGoGraph g = CostToGoGraph::build(
      2, v2(10, 0), {box2(1, 2, 4, 1, 3, 0.5), box2(2, 6, 8, -4, -1.5, 0.5)}, 0.05);
  const CostToGoNode& t = g.nodes()[0];
  EXPECT_EQ(t.p, v2(10, 0));  // node 0 is the target
  EXPECT_EQ(t.dist_m, 0.0);
  EXPECT_EQ(t.next, -1);
  EXPECT_EQ(g.nodes().size(), 9u);
  const Eigen::VectorXd p = v2(0, 0);
  EXPECT_EQ(g.carrot(p), 0);
  EXPECT_EQ(g.cost_to_go(p), (p - v2(10, 0)).norm());
  const std::vector<int> bv = g.best_visible(p, 3);
  ASSERT_EQ(bv.size(), 3u);
  EXPECT_EQ(bv[0], 0);
  // sorted by ‖p − n‖ + dist(n), and each entry visible and finite
  for (size_t k = 0; k + 1 < bv.size(); ++k) {
    const auto cost = [&](int i) { return (p - g.nodes()[i].p).norm() + g.nodes()[i].dist_m; };
    EXPECT_LE(cost(bv[k]), cost(bv[k + 1]));
  }
  EXPECT_TRUE(g.best_visible(p, 0).empty());
  // every node is reachable in the open field; best_visible lists exactly the visible ones
  size_t seen = 0;
  for (const CostToGoNode& n : g.nodes()) {
    EXPECT_LT(n.dist_m, kInf);
    seen += g.visible(p, n.p);
  }
  EXPECT_EQ(g.best_visible(p, 100).size(), seen);
  EXPECT_LT(seen, g.nodes().size());  // the far corners of box 1 are hidden behind it
  // no obstacles at all
  const CostToGoGraph e = CostToGoGraph::build(2, v2(3, 4), {});
  EXPECT_EQ(e.nodes().size(), 1u);
  EXPECT_EQ(e.cost_to_go(v2(0, 0)), 5.0);
}

// A ring of four overlapping boxes around [-2, 2]²: no vertex lies inside the ring, so a target
// inside is unreachable from outside and vice versa; inside the ring it is a straight line.
TEST(CostToGo, EnclosedTargetOrPointSeesNothing) {
  const std::vector<CostToGoObstacle> ring{
      box2(1, -3.5, 3.5, -3, -2, 0), box2(2, -3.5, 3.5, 2, 3, 0), box2(3, -3, -2, -3.5, 3.5, 0),
      box2(4, 2, 3, -3.5, 3.5, 0)};
  const CostToGoGraph in = CostToGoGraph::build(2, v2(0.5, -0.5), ring);
  EXPECT_GT(in.nodes().size(), 1u);
  for (size_t i = 1; i < in.nodes().size(); ++i) {
    EXPECT_EQ(in.nodes()[i].dist_m, kInf) << i;
    EXPECT_EQ(in.nodes()[i].next, -1) << i;
  }
  EXPECT_EQ(in.cost_to_go(v2(10, 0)), kInf);
  EXPECT_EQ(in.carrot(v2(10, 0)), -1);
  EXPECT_TRUE(in.best_visible(v2(10, 0), 5).empty());
  EXPECT_DOUBLE_EQ(in.cost_to_go(v2(-1, 1)), (v2(-1, 1) - v2(0.5, -0.5)).norm());
  // target outside, p inside the ring: p sees no node
  const CostToGoGraph out = CostToGoGraph::build(2, v2(10, 0), ring);
  EXPECT_EQ(out.cost_to_go(v2(0, 0)), kInf);
  EXPECT_EQ(out.carrot(v2(0, 0)), -1);
  // p inside an obstacle: every segment from it enters
  EXPECT_EQ(out.cost_to_go(v2(0, -2.5)), kInf);
  // but from outside the ring the path around it is finite
  EXPECT_LT(out.cost_to_go(v2(-10, 0.1)), kInf);
}

// clear_faces is exactly {f : a_f'p ≥ b_f − tol} and never empty; no node is inside an obstacle;
// the nodes are exactly the polygon vertices pushed along the bisector of their outward normals,
// minus those that land inside an obstacle (computed here from the vertices, not the H-rep).
TEST(CostToGo, NodesAreOutsideAndClearFacesAreTheirHalfSpaces) {
  for (unsigned seed = 100; seed < 120; ++seed) {
    std::mt19937 rng(seed);
    std::vector<CostToGoObstacle> obs;
    std::vector<std::vector<Eigen::Vector2d>> polys;
    const int m = std::uniform_int_distribution<int>(1, 8)(rng);
    for (int k = 0; k < m; ++k) {
      std::vector<Eigen::Vector2d> vs;
      obs.push_back(random_polygon(rng, k, 0, 15, &vs));
      polys.push_back(vs);
    }
    const Eigen::VectorXd target = random_free_point(rng, obs, 0, 15);
    const double push = 0.07;
    const CostToGoGraph g = CostToGoGraph::build(2, target, obs, push);
    EXPECT_EQ(g.nodes()[0].p, target);
    for (size_t i = 0; i < g.nodes().size(); ++i) {
      const CostToGoNode& n = g.nodes()[i];
      ASSERT_EQ(n.clear_faces.size(), obs.size());
      for (size_t k = 0; k < obs.size(); ++k) {
        EXPECT_LE(depth_of(obs[k], n.p), kCostToGoTolM) << seed << " node " << i << " in " << k;
        std::vector<int> expect;
        for (int f = 0; f < obs[k].A.rows(); ++f)
          if (obs[k].A.row(f).dot(n.p) >= obs[k].b[f] - kCostToGoTolM) expect.push_back(f);
        EXPECT_FALSE(n.clear_faces[k].empty()) << seed << " node " << i << " obstacle " << k;
        EXPECT_EQ(n.clear_faces[k], expect) << seed << " node " << i << " obstacle " << k;
      }
    }
    // every polygon vertex that is not covered by another obstacle has its node
    size_t expected_nodes = 1;
    for (const auto& vs : polys) {
      const int n = static_cast<int>(vs.size());
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector2d e0 = (vs[k] - vs[(k + n - 1) % n]).normalized(),
                              e1 = (vs[(k + 1) % n] - vs[k]).normalized();
        // outward normals of the two edges (clockwise turn of the CCW edge directions)
        const Eigen::Vector2d s =
            Eigen::Vector2d(e0.y(), -e0.x()) + Eigen::Vector2d(e1.y(), -e1.x());
        const Eigen::VectorXd p = vs[k] + push * s.normalized();
        bool inside = false;
        for (const auto& o : obs) inside = inside || depth_of(o, p) > kCostToGoTolM;
        if (!inside) {
          ++expected_nodes;
          EXPECT_GE(node_at(g, p, 1e-9), 1) << seed;
        }
      }
    }
    EXPECT_EQ(g.nodes().size(), expected_nodes) << seed;
  }
}

// ---------------------------------------------------------------------------------------------
// 3D: the cube [-1, 1]³ between p = (−L, 0, 0) and the target (L, 0, 0). The nodes are its corners
// pushed by e = push/√3 per axis; the shortest node path goes p → a near corner (−(1+e), ±(1+e),
// ±(1+e)) → along the cube's x-edge to the far corner → target:
//   2·√((L − 1 − e)² + 2(1 + e)²) + 2(1 + e).
// (The true 3D geodesic crosses the middle of an edge and is shorter: a vertex graph is an upper
// bound in 3D.)
TEST(CostToGo, Cube3DPathOverTheEdges) {
  const double L = 5.0, push = 0.05, e = push / std::sqrt(3.0);
  const CostToGoGraph g = CostToGoGraph::build(
      3, v3(L, 0, 0), {box3(7, Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 1))}, push);
  ASSERT_EQ(g.nodes().size(), 9u);
  for (size_t i = 1; i < 9; ++i)
    EXPECT_NEAR(g.nodes()[i].p.cwiseAbs().maxCoeff() - g.nodes()[i].p.cwiseAbs().minCoeff(), 0,
                1e-15);
  const Eigen::VectorXd p = v3(-L, 0, 0);
  EXPECT_FALSE(g.visible(p, v3(L, 0, 0)));
  const double s = 1 + e;
  const double expect = 2 * std::sqrt((L - s) * (L - s) + 2 * s * s) + 2 * s;
  EXPECT_NEAR(g.cost_to_go(p), expect, 1e-12);
  const int c = g.carrot(p);
  ASSERT_GE(c, 1);
  const Eigen::VectorXd cp = g.nodes()[c].p;
  EXPECT_NEAR(cp.x(), -s, 1e-15);
  const int nx = g.nodes()[c].next;
  ASSERT_GE(nx, 1);
  EXPECT_NEAR((g.nodes()[nx].p - v3(s, cp.y(), cp.z())).norm(), 0, 1e-15);  // same edge, far end
  EXPECT_EQ(g.nodes()[nx].next, 0);

  // off-centre start: the corner on its side is strictly best
  const Eigen::VectorXd q = v3(-L, 0.3, -0.2);
  const Eigen::VectorXd near = v3(-s, s, -s), far = v3(s, s, -s);
  EXPECT_NEAR(g.cost_to_go(q), (q - near).norm() + 2 * s + (v3(L, 0, 0) - far).norm(), 1e-12);
  EXPECT_EQ(g.carrot(q), node_at(g, near, 1e-15));
}

// Case 3's walls extruded to prisms z ∈ [−H, H]: in a horizontal plane inside the band the 3D
// visibility test is the 2D one (bit for bit: the z rows only add zeros), and the 3D path goes over
// (or under) wall 1 through its corners, by hand.
TEST(CostToGo, ExtrudedPrismMatches2D) {
  const double delta = kRv + 1.60, H = 1.0, push = 0.05;
  auto extrude = [&](const Wall& w, int id) {
    return box3(id, Eigen::Vector3d(w.x0 - delta, w.y0 - delta, -H),
                Eigen::Vector3d(w.x1 + delta, w.y1 + delta, H));
  };
  const CostToGoGraph g3 =
      CostToGoGraph::build(3, v3(16, 0, 0), {extrude(kWall1, 1), extrude(kWall2, 2)}, push);
  const CostToGoGraph g2 = case3(delta, v2(16, 0), push);
  EXPECT_EQ(g3.nodes().size(), 17u);
  std::mt19937 rng(99);
  int blocked = 0;
  for (int s = 0; s < 3000; ++s) {
    const double z = uni(rng, -H, H);
    const Eigen::VectorXd a = v2(uni(rng, 0, 32), uni(rng, -4, 7)),
                          b = v2(uni(rng, 0, 32), uni(rng, -4, 7));
    const bool vis2 = g2.visible(a, b);
    ASSERT_EQ(g3.visible(v3(a.x(), a.y(), z), v3(b.x(), b.y(), z)), vis2) << s;
    // above the prisms everything is in sight
    EXPECT_TRUE(g3.visible(v3(a.x(), a.y(), H + 0.01), v3(b.x(), b.y(), H + 0.01)));
    blocked += !vis2;
  }
  EXPECT_GT(blocked, 300);
  const double e = push / std::sqrt(3.0);
  const Eigen::VectorXd n1 = v3(kWall1.x0 - delta - e, kWall1.y0 - delta - e, H + e),
                        n2 = v3(kWall1.x1 + delta + e, kWall1.y0 - delta - e, H + e);
  const Eigen::VectorXd p = v3(0, 0, 0), t = v3(16, 0, 0);
  const double expect = (n1 - p).norm() + (n2 - n1).norm() + (t - n2).norm();
  EXPECT_NEAR(g3.cost_to_go(p), expect, 1e-12);
  // over or under: equal lengths, the lower index wins; either way the corners below wall 1
  const Eigen::VectorXd c = g3.nodes()[g3.carrot(p)].p;
  EXPECT_NEAR((c.head(2) - n1.head(2)).norm(), 0, 1e-12);
  EXPECT_NEAR(std::abs(c.z()), H + e, 1e-12);
  EXPECT_GT(g3.cost_to_go(p), g2.cost_to_go(v2(0, 0)));  // the 3D vertex graph climbs
}

// ---------------------------------------------------------------------------------------------
std::string refusal(int dims, const Eigen::VectorXd& target, const std::vector<CostToGoObstacle>& o,
                    double push = 0.05) {
  try {
    CostToGoGraph::build(dims, target, o, push);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// with_target (a wingman's moving slot) against a graph built from scratch at the new target: the
// same nodes, edges, distances, successors and clear faces, exactly (the same arithmetic), on
// random fields in 2D and on boxes in 3D; and the same refusals.
TEST(CostToGo, WithTargetIsTheGraphBuiltAtTheNewTarget) {
  int compared = 0, multi_hop = 0;
  const auto same = [&](const CostToGoGraph& a, const CostToGoGraph& b, unsigned seed) {
    ASSERT_EQ(a.nodes().size(), b.nodes().size()) << seed;
    for (size_t k = 0; k < a.nodes().size(); ++k) {
      const CostToGoNode &x = a.nodes()[k], &y = b.nodes()[k];
      EXPECT_EQ(x.p, y.p) << seed << " node " << k;
      EXPECT_EQ(x.dist_m, y.dist_m) << seed << " node " << k;
      EXPECT_EQ(x.next, y.next) << seed << " node " << k;
      EXPECT_EQ(x.clear_faces, y.clear_faces) << seed << " node " << k;
      if (x.next > 0) ++multi_hop;
      ++compared;
    }
  };
  for (unsigned seed = 1; seed <= 40; ++seed) {
    std::mt19937 rng(seed);
    const int m = std::uniform_int_distribution<int>(1, 10)(rng);
    const auto obs = random_field(rng, m, 0, 20);
    const CostToGoGraph g0 = CostToGoGraph::build(2, random_free_point(rng, obs, -2, 22), obs);
    for (int k = 0; k < 3; ++k) {
      const Eigen::VectorXd t = random_free_point(rng, obs, -2, 22);
      same(g0.with_target(t), CostToGoGraph::build(2, t, obs), seed);
      // and again from the moved graph (a slot that moves every solve)
      const Eigen::VectorXd t2 = random_free_point(rng, obs, -2, 22);
      same(g0.with_target(t).with_target(t2), CostToGoGraph::build(2, t2, obs), seed);
    }
  }
  const std::vector<CostToGoObstacle> cubes{box3(0, {0, 0, 0}, {1, 1, 1}),
                                            box3(1, {2, -1, 0}, {3, 2, 2})};
  const CostToGoGraph g3 = CostToGoGraph::build(3, v3(-1, 0.5, 0.5), cubes);
  same(g3.with_target(v3(4, 0.5, 0.5)), CostToGoGraph::build(3, v3(4, 0.5, 0.5), cubes), 0);
  EXPECT_GT(compared, 1000);
  EXPECT_GT(multi_hop, 100);  // paths that go round obstacles, not only straight lines

  const auto query = [&](const Eigen::VectorXd& t) {
    try {
      (void)g3.with_target(t);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(query(v3(2.5, 0.5, 1.0))
                .find("with_target: target = (2.5, 0.5, 1): strictly inside obstacles[1] (id 1) "
                      "(by 0.5 m)"),
            std::string::npos)
      << query(v3(2.5, 0.5, 1.0));
  EXPECT_NE(query(v2(0, 0)).find("target.size() = 2"), std::string::npos) << query(v2(0, 0));
  EXPECT_NE(query(v3(0, kInf, 0)).find("target = (0, inf, 0)"), std::string::npos);
  EXPECT_EQ(query(v3(1, 0.5, 0.5)), "");  // on a face: accepted, as build() does
}

TEST(CostToGo, RefusesBadInputNamingTheField) {
  const auto ok = box2(5, 0, 1, 0, 1, 0);
  const auto has = [](const std::string& msg, const std::string& part) {
    return msg.find(part) != std::string::npos;
  };
  std::string m;
  m = refusal(4, Eigen::VectorXd::Zero(4), {});
  EXPECT_TRUE(has(m, "dims = 4")) << m;
  m = refusal(2, v3(0, 0, 0), {});
  EXPECT_TRUE(has(m, "target.size() = 3")) << m;
  m = refusal(2, v2(0, std::nan("")), {});
  EXPECT_TRUE(has(m, "target = (0, nan)")) << m;
  m = refusal(2, v2(5, 5), {ok}, -0.1);
  EXPECT_TRUE(has(m, "push_m = -0.1")) << m;
  m = refusal(2, v2(5, 5), {ok}, kInf);
  EXPECT_TRUE(has(m, "push_m = inf")) << m;

  CostToGoObstacle o = ok;
  o.A.resize(0, 2);
  o.b.resize(0);
  m = refusal(2, v2(5, 5), {ok, o});
  EXPECT_TRUE(has(m, "obstacles[1] (id 5).A.rows() = 0")) << m;
  m = refusal(3, v3(5, 5, 5), {ok});
  EXPECT_TRUE(has(m, "obstacles[0] (id 5).A.cols() = 2")) << m;
  o = ok;
  o.b.resize(3);
  m = refusal(2, v2(5, 5), {o});
  EXPECT_TRUE(has(m, "obstacles[0] (id 5).b.size() = 3")) << m;
  o = ok;
  o.A(2, 1) = std::nan("");
  m = refusal(2, v2(5, 5), {o});
  EXPECT_TRUE(has(m, "obstacles[0] (id 5).A = non-finite")) << m;
  o = ok;
  o.b[3] = kInf;
  m = refusal(2, v2(5, 5), {o});
  EXPECT_TRUE(has(m, "obstacles[0] (id 5).b = non-finite")) << m;
  o = ok;
  o.A.row(1) *= 2;
  m = refusal(2, v2(5, 5), {o});
  EXPECT_TRUE(has(m, "obstacles[0] (id 5).A.row(1).norm() = 2")) << m;
  // strictly inside: refused; on the boundary: accepted
  m = refusal(2, v2(0.5, 0.25), {box2(9, 3, 4, 0, 1, 0), ok});
  EXPECT_TRUE(has(m, "target = (0.5, 0.25): strictly inside obstacles[1] (id 5) (by 0.25 m)")) << m;
  EXPECT_EQ(refusal(2, v2(1, 0.5), {ok}), "");

  const CostToGoGraph g = CostToGoGraph::build(2, v2(5, 5), {ok});
  const auto query = [&](auto f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  m = query([&] { g.cost_to_go(v3(0, 0, 0)); });
  EXPECT_TRUE(has(m, "p.size() = 3")) << m;
  m = query([&] { g.carrot(v2(kInf, 0)); });
  EXPECT_TRUE(has(m, "p = (inf, 0)")) << m;
  m = query([&] { g.best_visible(v2(0, 0), -1); });
  EXPECT_TRUE(has(m, "count = -1")) << m;
  m = query([&] { g.visible(v2(0, 0), Eigen::VectorXd::Zero(1)); });
  EXPECT_TRUE(has(m, "b.size() = 1")) << m;
}

// ---------------------------------------------------------------------------------------------
// Not an assertion: what a build costs (case 3 is rebuilt on task events and pop-ups, §3).
TEST(CostToGo, BuildTimingPrint) {
  using clk = std::chrono::steady_clock;
  const double delta = kRv + 1.60;
  const int reps = 2000;
  double sink = 0;
  auto t0 = clk::now();
  for (int r = 0; r < reps; ++r) sink += case3(delta, v2(16, 0)).nodes()[3].dist_m;
  const double us = std::chrono::duration<double, std::micro>(clk::now() - t0).count() / reps;

  std::mt19937 rng(50);
  std::vector<CostToGoObstacle> obs;
  for (int k = 0; k < 50; ++k) {
    const double cx = uni(rng, 0, 100), cy = uni(rng, 0, 100), th = uni(rng, 0, M_PI);
    const double hx = uni(rng, 0.5, 3), hy = uni(rng, 0.5, 3);
    const Eigen::Rotation2Dd R(th);
    std::vector<Eigen::Vector2d> v;
    for (const auto& s : {Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, -1), Eigen::Vector2d(1, 1),
                          Eigen::Vector2d(-1, 1)})
      v.push_back(Eigen::Vector2d(cx, cy) + R * Eigen::Vector2d(s.x() * hx, s.y() * hy));
    obs.push_back(polygon(k, v));
  }
  const Eigen::VectorXd target = random_free_point(rng, obs, 0, 100);
  const int reps50 = 10;
  size_t nodes = 0;
  t0 = clk::now();
  for (int r = 0; r < reps50; ++r) {
    const CostToGoGraph g = CostToGoGraph::build(2, target, obs);
    nodes = g.nodes().size();
    sink += g.nodes()[1].dist_m;
  }
  const double ms = std::chrono::duration<double, std::milli>(clk::now() - t0).count() / reps50;
  const CostToGoGraph g = CostToGoGraph::build(2, target, obs);
  t0 = clk::now();
  for (int r = 0; r < 100; ++r) {
    const double c = g.cost_to_go(v2(uni(rng, 0, 100), uni(rng, 0, 100)));
    sink += std::isfinite(c) ? c : 0.0;
  }
  const double q_us = std::chrono::duration<double, std::micro>(clk::now() - t0).count() / 100;
  std::printf(
      "[ timing ] case 3 build %.2f us (9 nodes); 50 boxes build %.3f ms (%zu nodes), "
      "cost_to_go query %.1f us (sink %g)\n",
      us, ms, nodes, q_us, sink);
}

}  // namespace
}  // namespace skein::controller
