// Terminal set (11): maximal (robust) positively invariant sets by Gilbert-Tan with Clp.
#include "controller/invariant_set.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "controller/periodic_lq.h"
#include "controller/polyhedron.h"
#include "tests/controller/controller_math_support.h"

namespace skein::controller {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using testing::expect_invalid;

struct VehicleCase {
  AutopilotModel am{4, 3, 2};
  LinearModel lm;
  StageConstraints c;
  MatrixXd K;
  VectorXd xe, ue;
};

VehicleCase vehicle_case() {
  VehicleCase v;
  v.lm = discretize(v.am, 0.3);
  VehicleLimits lim;
  lim.v_max_mps = 5.0;
  lim.a_max_mps2 = 10.0;
  lim.workspace_lo_m = VectorXd::Constant(2, -5.0);
  lim.workspace_hi_m = VectorXd::Constant(2, 25.0);
  v.c = stage_constraints(v.am, lim);
  v.K = solve_periodic_lq({v.lm}, MatrixXd::Identity(4, 4), 0.1 * MatrixXd::Identity(2, 2)).K[0];
  v.xe = VectorXd::Zero(4);
  v.xe(0) = 20.0;
  v.xe(1) = 3.0;
  v.ue = v.xe.head(2);
  return v;
}

// axis-aligned bounding box of a polyhedron by 2n LPs
void bounding_box(const Polyhedron& P, VectorXd& lo, VectorXd& hi) {
  const int n = static_cast<int>(P.A.cols());
  lo.resize(n);
  hi.resize(n);
  for (int i = 0; i < n; ++i) {
    VectorXd e = VectorXd::Zero(n);
    e(i) = 1.0;
    hi(i) = support(P, e).value;
    lo(i) = -support(P, -e).value;
  }
}

bool stage_ok(const VehicleCase& v, const VectorXd& x, double tol = 1e-7) {
  const VectorXd u = v.K * (x - v.xe) + v.ue;
  return ((v.c.Gx * x + v.c.Gu * u - v.c.h).array() <= tol).all();
}

TEST(InvariantSet, RandomStatesInsideStayInsideAndFeasibleFor200Steps) {
  const VehicleCase v = vehicle_case();
  const BoxDisturbance none{MatrixXd::Zero(4, 0), VectorXd::Zero(0)};
  const InvariantSetResult r = terminal_set(v.lm, v.K, v.c, v.xe, v.ue, none, 3);
  ASSERT_TRUE(r.converged);
  EXPECT_EQ(r.status, InvariantSetStatus::converged);
  EXPECT_GE(r.determinedness_index, 0);
  std::cout << "  nominal terminal set: " << r.set.A.rows() << " facets, determinedness index "
            << r.determinedness_index << ", " << r.lp_solves << " LPs\n";
  EXPECT_TRUE(contains(r.set, v.xe));
  VectorXd lo, hi;
  bounding_box(r.set, lo, hi);
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const MatrixXd Phi = v.lm.A + v.lm.B * v.K;
  int accepted = 0;
  while (accepted < 10000) {
    VectorXd x(4);
    for (int i = 0; i < 4; ++i) x(i) = lo(i) + (hi(i) - lo(i)) * U(rng);
    if (!contains(r.set, x, 0.0)) continue;
    ++accepted;
    for (int k = 0; k < 200; ++k) {
      ASSERT_TRUE(stage_ok(v, x)) << "step " << k;
      ASSERT_TRUE(contains(r.set, x, 1e-7)) << "left the set at step " << k;
      x = v.xe + Phi * (x - v.xe);
    }
  }
}

TEST(InvariantSet, StatesJustOutsideAFacetViolateAConstraintWithinTheIndex) {
  const VehicleCase v = vehicle_case();
  const BoxDisturbance none{MatrixXd::Zero(4, 0), VectorXd::Zero(0)};
  const InvariantSetResult r = terminal_set(v.lm, v.K, v.c, v.xe, v.ue, none, 3);
  ASSERT_TRUE(r.converged);
  const MatrixXd Phi = v.lm.A + v.lm.B * v.K;
  // a point in the facet's relative interior: the Chebyshev-like centre of the facet, found by
  // averaging the LP argmax of the facet normal and of small perturbations of it
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n01;
  for (int f = 0; f < r.set.A.rows(); ++f) {
    const VectorXd a = r.set.A.row(f).transpose();
    VectorXd xf = VectorXd::Zero(4);
    int used = 0;
    for (int k = 0; k < 8; ++k) {
      VectorXd c = a;
      if (k)
        for (int i = 0; i < 4; ++i) c(i) += 0.05 * n01(rng);
      const SupportResult s = support(r.set, c);
      ASSERT_EQ(s.status, LpStatus::optimal);
      if (std::abs(a.dot(s.argmax) - r.set.b(f)) < 1e-7) {
        xf += s.argmax;
        ++used;
      }
    }
    ASSERT_GT(used, 0);
    xf /= used;
    const VectorXd x_out = xf + 1e-4 * a / a.norm();
    ASSERT_FALSE(contains(r.set, x_out, 0.0));
    bool violated = false;
    VectorXd x = x_out;
    for (int k = 0; k <= r.determinedness_index && !violated; ++k) {
      violated = !stage_ok(v, x, 0.0);
      x = v.xe + Phi * (x - v.xe);
    }
    EXPECT_TRUE(violated) << "facet " << f;
  }
}

TEST(InvariantSet, MatchesSimulationForAContractingRotation) {
  // reference by definition: x is in O_inf iff its whole trajectory satisfies the constraints
  const double th = 0.4;
  MatrixXd A(2, 2);
  A << std::cos(th), -std::sin(th), std::sin(th), std::cos(th);
  A *= 0.95;
  Polyhedron X;
  X.A.resize(3, 2);
  X.A << 1, 0, 0, 1, -1, -1;
  X.b.resize(3);
  X.b << 1, 0.6, 1;
  const InvariantSetResult r = maximal_invariant_set(A, X, 500);
  ASSERT_TRUE(r.converged);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> U(-3.0, 3.0);
  int inside = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    VectorXd x(2);
    x << U(rng), U(rng);
    bool feasible = true;
    VectorXd y = x;
    for (int k = 0; k < 400 && feasible; ++k) {
      feasible = ((X.A * y - X.b).array() <= 0.0).all();
      y = A * y;
    }
    const double margin = ((r.set.A * x - r.set.b).maxCoeff());
    if (std::abs(margin) < 1e-9) continue;  // on the boundary
    EXPECT_EQ(feasible, margin < 0.0) << x.transpose();
    inside += feasible;
  }
  EXPECT_GT(inside, 100);
}

TEST(InvariantSet, RobustSetIsRobustlyInvariant) {
  // X_f with margins m_{N+t}: Phi X_f + Phi^N D W must stay in X_f, and X_f within X (-) R_N
  VehicleCase v = vehicle_case();
  const BoxDisturbance W = position_disturbance(2, 0.3);
  const int N = 3;
  const InvariantSetResult r = terminal_set(v.lm, v.K, v.c, v.xe, v.ue, W, N);
  ASSERT_TRUE(r.converged);
  std::cout << "  robust terminal set (w_bar = 0.3 m): " << r.set.A.rows() << " facets, index "
            << r.determinedness_index << "\n";
  const MatrixXd Phi = v.lm.A + v.lm.B * v.K;
  MatrixXd PhiN = MatrixXd::Identity(4, 4);
  for (int i = 0; i < N; ++i) PhiN = Phi * PhiN;
  const TighteningResult tr = tighten(v.lm, v.K, W, v.c, N);
  VectorXd lo, hi;
  bounding_box(r.set, lo, hi);
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int accepted = 0;
  while (accepted < 2000) {
    VectorXd x(4);
    for (int i = 0; i < 4; ++i) x(i) = lo(i) + (hi(i) - lo(i)) * U(rng);
    if (!contains(r.set, x, 0.0)) continue;
    ++accepted;
    // inside X (-) R_N: the tightened stage rows at step N hold
    const VectorXd u = v.K * (x - v.xe) + v.ue;
    EXPECT_TRUE(((v.c.Gx * x + v.c.Gu * u - (v.c.h - tr.margins[N])).array() <= 1e-7).all());
    for (int vert = 0; vert < 4; ++vert) {
      VectorXd w(2);
      w << (vert & 1 ? 0.3 : -0.3), (vert & 2 ? 0.3 : -0.3);
      const VectorXd y = v.xe + Phi * (x - v.xe) + PhiN * W.D * w;
      EXPECT_TRUE(contains(r.set, y, 1e-7));
    }
  }
}

TEST(InvariantSet, ReportsIterationLimitAndEmptySets) {
  MatrixXd A(2, 2);
  const double th = 0.05;
  A << std::cos(th), -std::sin(th), std::sin(th), std::cos(th);
  A *= 0.999;
  Polyhedron X{MatrixXd(4, 2), VectorXd::Ones(4)};
  X.A << 1, 0, -1, 0, 0, 1, 0, -1;
  X.b << 1, 1, 0.2, 0.2;
  const InvariantSetResult r = maximal_invariant_set(A, X, 3);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.status, InvariantSetStatus::iteration_limit);
  EXPECT_EQ(r.determinedness_index, -1);
  // margins larger than the constraints: empty
  VehicleCase v = vehicle_case();
  const InvariantSetResult e =
      terminal_set(v.lm, v.K, v.c, v.xe, v.ue, position_disturbance(2, 5.0), 3);
  EXPECT_EQ(e.status, InvariantSetStatus::empty);  // v_max = 5, a_max = 10 cannot absorb 5 m kicks
  EXPECT_FALSE(e.converged);
}

TEST(InvariantSet, ShiftedSetsAreTranslates) {
  VehicleCase v = vehicle_case();
  const BoxDisturbance none{MatrixXd::Zero(4, 0), VectorXd::Zero(0)};
  // far from the workspace walls, the set about x_e is the set about 0 moved by x_e
  VehicleLimits lim;
  lim.workspace_lo_m = VectorXd::Constant(2, -500.0);
  lim.workspace_hi_m = VectorXd::Constant(2, 500.0);
  v.c = stage_constraints(v.am, lim);
  const InvariantSetResult r0 =
      terminal_set(v.lm, v.K, v.c, VectorXd::Zero(4), VectorXd::Zero(2), none, 3);
  const InvariantSetResult r1 = terminal_set(v.lm, v.K, v.c, v.xe, v.ue, none, 3);
  ASSERT_TRUE(r0.converged && r1.converged);
  ASSERT_EQ(r0.set.A.rows(), r1.set.A.rows());
  EXPECT_LT((r1.set.b - (r0.set.b + r0.set.A * v.xe)).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(InvariantSet, RedundancyRemovalKeepsTheSet) {
  Polyhedron P{MatrixXd(6, 2), VectorXd(6)};
  P.A << 1, 0, -1, 0, 0, 1, 0, -1, 1, 1, 2, 0;  // x + y <= 3 and 2x <= 4 are implied
  P.b << 1, 1, 1, 1, 3, 4;
  const Polyhedron Q = remove_redundant_rows(P);
  EXPECT_EQ(Q.A.rows(), 4);
  EXPECT_FALSE(is_empty(Q));
  P.b(1) = -2;  // x >= 2 and x <= 1
  EXPECT_TRUE(is_empty(P));
}

TEST(InvariantSet, BadInputIsRejectedWithNameAndValue) {
  Polyhedron X{MatrixXd::Identity(2, 2), VectorXd::Ones(2)};
  expect_invalid([&] { maximal_invariant_set(MatrixXd::Identity(2, 2), X, 0); }, "max_iterations",
                 "0");
  expect_invalid([&] { maximal_invariant_set(MatrixXd::Identity(3, 3), X, 10); },
                 "constraints.A.cols()", "2");
  BoxDisturbance W{MatrixXd::Identity(2, 1), VectorXd::Constant(1, -1.0)};
  expect_invalid([&] { maximal_robust_invariant_set(0.5 * MatrixXd::Identity(2, 2), X, W, 3); },
                 "w_bar[0]", "-1");
  VehicleCase v = vehicle_case();
  expect_invalid([&] { terminal_set(v.lm, v.K, v.c, v.xe, v.ue, position_disturbance(2, 0.1), 0); },
                 "horizon N", "0");
}

}  // namespace
}  // namespace skein::controller
