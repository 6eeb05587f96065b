// Periodic LQ (App. B): period 1 = DARE, period L = lifted DARE with cross terms, affine terms.
// Eigen 3.4's Hessenberg step trips a GCC 12 -Wmaybe-uninitialized false positive (trmv_selector).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "controller/periodic_lq.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "controller/vehicle_model.h"
#include "tests/controller/controller_math_support.h"

namespace skein::controller {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using testing::dare_by_symplectic_eigenvectors;
using testing::expect_invalid;

double rel_err(const MatrixXd& X, const MatrixXd& Y) {
  return (X - Y).cwiseAbs().maxCoeff() / std::max(1.0, Y.cwiseAbs().maxCoeff());
}

TEST(PeriodicLq, PeriodOneEqualsDare) {
  struct Case {
    AutopilotModel m;
    double h;
    MatrixXd Q, R;
  };
  std::vector<Case> cases;
  {
    MatrixXd Q = MatrixXd::Zero(2, 2);
    Q(0, 0) = 1.0;
    cases.push_back({AutopilotModel{4, 3, 1}, 0.3, Q, 0.1 * MatrixXd::Identity(1, 1)});
  }
  cases.push_back(
      {AutopilotModel{4, 3, 2}, 0.3, MatrixXd::Identity(4, 4), 0.1 * MatrixXd::Identity(2, 2)});
  cases.push_back(
      {AutopilotModel{9, 1, 3}, 0.1, MatrixXd::Identity(6, 6), 2.0 * MatrixXd::Identity(3, 3)});
  for (const Case& c : cases) {
    const LinearModel lm = discretize(c.m, c.h);
    const PeriodicLqResult r = solve_periodic_lq({lm}, c.Q, c.R);
    ASSERT_TRUE(r.converged);
    EXPECT_LT(r.residual, 1e-9);
    const MatrixXd P = dare_by_symplectic_eigenvectors(lm.A, lm.B, c.Q, c.R);
    EXPECT_LT(rel_err(r.P[0], P), 1e-8) << r.P[0] << "\nvs\n" << P;
    const MatrixXd K =
        -(c.R + lm.B.transpose() * P * lm.B).ldlt().solve(lm.B.transpose() * P * lm.A);
    EXPECT_LT(rel_err(r.K[0], K), 1e-7);
    EXPECT_LT(r.spectral_radius, 1.0);
  }
}

TEST(PeriodicLq, RandomUnstableSystemEqualsDare) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> n01;
  for (int trial = 0; trial < 5; ++trial) {
    MatrixXd A(4, 4), B(4, 2);
    for (int i = 0; i < 16; ++i) A(i) = 0.7 * n01(rng);
    for (int i = 0; i < 8; ++i) B(i) = n01(rng);
    A += 0.3 * MatrixXd::Identity(4, 4);
    const MatrixXd Q = MatrixXd::Identity(4, 4), R = MatrixXd::Identity(2, 2);
    const PeriodicLqResult r = solve_periodic_lq({LinearModel{A, B, 1.0}}, Q, R);
    ASSERT_TRUE(r.converged);
    EXPECT_LT(rel_err(r.P[0], dare_by_symplectic_eigenvectors(A, B, Q, R)), 1e-8);
  }
}

// For period L the phase-0 solution is the DARE of the lifted system x_{k+L} = A_L x_k + B_L U with
// the lifted stage cost [x; U]' [[Q_L, S_L], [S_L', R_L]] [x; U] (cross terms).
TEST(PeriodicLq, PeriodLEqualsLiftedDareAtPhaseZero) {
  const AutopilotModel am{4, 3, 2};
  const std::vector<double> steps{0.2, 0.4, 0.3};
  const auto period = discretize_steps(am, steps);
  MatrixXd Q = MatrixXd::Identity(4, 4);
  Q(2, 2) = Q(3, 3) = 0.2;
  const MatrixXd R = 0.1 * MatrixXd::Identity(2, 2);
  const PeriodicLqResult res = solve_periodic_lq(period, Q, R);
  ASSERT_TRUE(res.converged);
  EXPECT_LT(res.residual, 1e-9);
  EXPECT_LT(res.spectral_radius, 1.0);

  const int n = 4, m = 2, L = 3;
  // x_j = M_j x_0 + N_j U
  std::vector<MatrixXd> M(L + 1), Nm(L + 1);
  M[0] = MatrixXd::Identity(n, n);
  Nm[0] = MatrixXd::Zero(n, L * m);
  for (int j = 0; j < L; ++j) {
    M[j + 1] = period[j].A * M[j];
    Nm[j + 1] = period[j].A * Nm[j];
    Nm[j + 1].middleCols(j * m, m) += period[j].B;
  }
  MatrixXd QL = MatrixXd::Zero(n, n), SL = MatrixXd::Zero(n, L * m),
           RL = MatrixXd::Zero(L * m, L * m);
  for (int j = 0; j < L; ++j) {
    QL += M[j].transpose() * Q * M[j];
    SL += M[j].transpose() * Q * Nm[j];
    RL += Nm[j].transpose() * Q * Nm[j];
    RL.block(j * m, j * m, m, m) += R;
  }
  const MatrixXd AL = M[L], BL = Nm[L];
  // remove the cross term: u = v - R^-1 S' x
  const MatrixXd Abar = AL - BL * RL.ldlt().solve(SL.transpose());
  const MatrixXd Qbar = QL - SL * RL.ldlt().solve(SL.transpose());
  const MatrixXd P = dare_by_symplectic_eigenvectors(Abar, BL, Qbar, RL);
  EXPECT_LT(rel_err(res.P[0], P), 1e-8) << res.P[0] << "\nvs\n" << P;
  // and the first block of the lifted optimal U is the phase-0 gain
  const MatrixXd KL =
      -(RL + BL.transpose() * P * BL).ldlt().solve(BL.transpose() * P * AL + SL.transpose());
  EXPECT_LT(rel_err(res.K[0], KL.topRows(m)), 1e-7);
}

TEST(PeriodicLq, AffineTermsAboutAnEquilibrium) {
  // desired x_d = x_e = [target; 0], u_d = target: the cost is the regulator cost of x - x_e,
  // so V(x) = (x - x_e)'P(x - x_e): q = -P x_e, r = x_e'P x_e, g = u_e - K x_e
  const AutopilotModel am{4, 3, 2};
  const auto period = discretize_steps(am, {0.2, 0.2});
  const MatrixXd Q = MatrixXd::Identity(4, 4), R = 0.1 * MatrixXd::Identity(2, 2);
  VectorXd xe(4), ue(2);
  xe << 12, -3, 0, 0;
  ue << 12, -3;
  PeriodicLqTarget tgt;
  tgt.x_desired = {xe, xe};
  tgt.u_desired = {ue, ue};
  const PeriodicLqResult r = solve_periodic_lq(period, Q, R, tgt);
  ASSERT_TRUE(r.converged);
  for (int k = 0; k < 2; ++k) {
    EXPECT_LT((r.q[k] + r.P[k] * xe).cwiseAbs().maxCoeff(), 1e-7);
    EXPECT_NEAR(r.r[k], xe.dot(r.P[k] * xe), 1e-6 * xe.dot(r.P[k] * xe));
    EXPECT_LT((r.g[k] - (ue - r.K[k] * xe)).cwiseAbs().maxCoeff(), 1e-8);
  }
  const TerminalCost F = terminal_cost(period, Q, R, ue);
  EXPECT_TRUE(F.x_e.isApprox(xe));
  EXPECT_NEAR(evaluate_terminal_cost(F, xe), 0.0, 1e-12);
  VectorXd x(4);
  x << 10, -1, 1, 0.5;
  const double V = x.dot(r.P[0] * x) + 2 * r.q[0].dot(x) + r.r[0];
  EXPECT_NEAR(evaluate_terminal_cost(F, x), V, 1e-6 * std::max(1.0, V));
}

TEST(PeriodicLq, AffineTermsMatchFiniteHorizonDynamicProgrammingForATrajectory) {
  // a non-equilibrium periodic desired trajectory: the infinite-horizon value differences
  // V_0(z1) - V_0(z2) equal those of a long finite-horizon DP (where r cancels).
  const AutopilotModel am{4, 3, 1};
  const auto period = discretize_steps(am, {0.3, 0.3, 0.3});
  const MatrixXd Q = MatrixXd::Identity(2, 2), R = 0.1 * MatrixXd::Identity(1, 1);
  PeriodicLqTarget tgt;
  for (double p : {0.0, 2.0, -1.0}) tgt.x_desired.push_back((VectorXd(2) << p, 0.0).finished());
  const PeriodicLqResult r = solve_periodic_lq(period, Q, R, tgt);
  ASSERT_TRUE(r.converged);
  // brute force: finite horizon of 300 periods by explicit backward recursion with the
  // textbook quadratic-cost completion, coded separately
  MatrixXd P = MatrixXd::Zero(2, 2);
  VectorXd q = VectorXd::Zero(2);
  for (int it = 0; it < 300 * 3; ++it) {
    const int k = 2 - (it % 3);
    const MatrixXd& A = period[k].A;
    const MatrixXd& B = period[k].B;
    const VectorXd& xd = tgt.x_desired[k];
    // J = (x-xd)'Q(x-xd) + u'Ru + y'Py + 2q'y, y = Ax+Bu; minimise over u
    const MatrixXd H = R + B.transpose() * P * B;
    const MatrixXd Kx = H.inverse() * B.transpose() * P * A;
    const VectorXd kq = H.inverse() * B.transpose() * q;
    const MatrixXd Acl = A - B * Kx;
    const MatrixXd Pn = Q + Kx.transpose() * R * Kx + Acl.transpose() * P * Acl;
    const VectorXd qn = -Q * xd + Kx.transpose() * R * kq + Acl.transpose() * (q - P * B * kq);
    P = Pn;
    q = qn;
  }
  EXPECT_LT(rel_err(r.P[0], P), 1e-8);
  EXPECT_LT((r.q[0] - q).cwiseAbs().maxCoeff(), 1e-7 * std::max(1.0, q.cwiseAbs().maxCoeff()));
}

TEST(PeriodicLq, ReportsIterationsResidualAndMonodromy) {
  const auto period = discretize_steps(AutopilotModel{}, {0.1, 0.2});
  const PeriodicLqResult r =
      solve_periodic_lq(period, MatrixXd::Identity(4, 4), 0.1 * MatrixXd::Identity(2, 2));
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.iterations, 1);
  EXPECT_LT(r.residual, 1e-9);
  const MatrixXd Psi = (period[1].A + period[1].B * r.K[1]) * (period[0].A + period[0].B * r.K[0]);
  EXPECT_LT((Psi - r.monodromy).cwiseAbs().maxCoeff(), 1e-12);
  PeriodicLqSettings s;
  s.max_sweeps = 2;
  const PeriodicLqResult r2 =
      solve_periodic_lq(period, MatrixXd::Identity(4, 4), 0.1 * MatrixXd::Identity(2, 2), {}, s);
  EXPECT_FALSE(r2.converged);
  EXPECT_EQ(r2.iterations, 2);
}

TEST(PeriodicLq, BadInputIsRejectedWithNameAndValue) {
  const LinearModel lm = discretize(AutopilotModel{4, 3, 1}, 0.3);
  const MatrixXd Q = MatrixXd::Identity(2, 2), R = 0.1 * MatrixXd::Identity(1, 1);
  expect_invalid([&] { solve_periodic_lq({}, Q, R); }, "period.size()", "0");
  expect_invalid(
      [&] {
        solve_periodic_lq({LinearModel{lm.A, lm.B, 0.0}}, Q, R);
      },
      "period[0].step_s", "0");
  expect_invalid(
      [&] {
        solve_periodic_lq({lm, LinearModel{lm.A, lm.B, -0.2}}, Q, R);
      },
      "period[1].step_s", "-0.2");
  expect_invalid([&] { solve_periodic_lq({lm}, Q, MatrixXd::Zero(1, 1)); }, "R min eigenvalue",
                 "0");
  expect_invalid([&] { solve_periodic_lq({lm}, Q, -MatrixXd::Identity(1, 1)); }, "R min eigenvalue",
                 "-1");
  MatrixXd Qbad = Q;
  Qbad(1, 1) = -0.5;
  expect_invalid([&] { solve_periodic_lq({lm}, Qbad, R); }, "Q min eigenvalue", "-0.5");
  // an unstable mode the input cannot reach
  MatrixXd A(2, 2), B(2, 1);
  A << 1.2, 0, 0, 0.5;
  B << 0, 1;
  expect_invalid(
      [&] {
        solve_periodic_lq({LinearModel{A, B, 1.0}}, Q, R);
      },
      "not stabilisable", "1.2");
}

}  // namespace
}  // namespace skein::controller
