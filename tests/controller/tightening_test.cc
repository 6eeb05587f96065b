// Robust tightening (21)-(22): support-function margins vs brute force over W's vertices,
// the mission.md reference margins, model uncertainty folding and the Schur vertex check.
#pragma GCC diagnostic ignored \
    "-Wmaybe-uninitialized"  // Eigen 3.4 EigenSolver + GCC 12 false positive
#include "controller/tightening.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <vector>

#include "controller/periodic_lq.h"
#include "controller/terminal_ingredients.h"
#include "controller/vehicle_model.h"
#include "tests/controller/controller_math_support.h"

namespace skein::controller {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using testing::expect_invalid;

MatrixXd lq_gain(const LinearModel& lm, const MatrixXd& Q, const MatrixXd& R) {
  return solve_periodic_lq({lm}, Q, R).K[0];
}

VehicleLimits limits(int d) {
  VehicleLimits l;
  l.workspace_lo_m = VectorXd::Constant(d, -40.0);
  l.workspace_hi_m = VectorXd::Constant(d, 60.0);
  return l;
}

// mission.md: k_p = 4, k_d = 3, 0.3 s, w_bar = 1 m into position, K from Q = diag(1, 0), R = 0.1
TEST(Tightening, ReproducesMissionReferencePositionMargins) {
  for (int d : {1, 2, 3}) {
    const AutopilotModel am{4, 3, d};
    const LinearModel lm = discretize(am, 0.3);
    MatrixXd Q = MatrixXd::Zero(static_cast<Eigen::Index>(2) * d, static_cast<Eigen::Index>(2) * d);
    Q.topLeftCorner(d, d).setIdentity();
    const MatrixXd K = lq_gain(lm, Q, 0.1 * MatrixXd::Identity(d, d));
    const TighteningResult tr =
        tighten(lm, K, position_disturbance(d, 1.0), stage_constraints(am, limits(d)), 3);
    ASSERT_EQ(tr.position_margin_inf_m.size(), 4u);
    EXPECT_EQ(tr.position_margin_inf_m[0], 0.0);
    EXPECT_NEAR(tr.position_margin_inf_m[1], 1.00, 0.005);
    EXPECT_NEAR(tr.position_margin_inf_m[2], 1.68, 0.005);
    EXPECT_NEAR(tr.position_margin_inf_m[3], 1.92, 0.005);
    if (d == 2) {
      std::cout << "  position margins (m): " << tr.position_margin_inf_m[1] << ", "
                << tr.position_margin_inf_m[2] << ", " << tr.position_margin_inf_m[3]
                << "; tightened d_safe at step 3: 0.5 + 2 x " << tr.position_margin_inf_m[3]
                << " = " << 0.5 + 2 * tr.position_margin_inf_m[3] << " m\n";
    }
  }
}

// brute force: max over every vertex sequence (w_0..w_{t-1}) of row'(x error) + row_u'(K error)
double brute_force_margin(const std::vector<MatrixXd>& Phi, const MatrixXd& D,
                          const VectorXd& w_bar, const VectorXd& a, int t) {
  const int q = static_cast<int>(D.cols());
  const long count = 1L << (q * t);
  double best = 0.0;
  for (long v = 0; v < count; ++v) {
    VectorXd e = VectorXd::Zero(D.rows());
    for (int s = 0; s < t; ++s) {
      VectorXd w(q);
      for (int l = 0; l < q; ++l) w(l) = ((v >> (s * q + l)) & 1) ? w_bar(l) : -w_bar(l);
      e = Phi[s] * e + D * w;  // Phi[s]: closed loop of step s -> s+1
    }
    best = std::max(best, a.dot(e));
  }
  return best;
}

TEST(Tightening, MarginsEqualBruteForceOverDisturbanceVertices) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01;
  const AutopilotModel am{4, 3, 2};
  VehicleLimits lim = limits(2);
  lim.a_max_mps2 = 8.0;
  const StageConstraints c = stage_constraints(am, lim);
  for (int trial = 0; trial < 3; ++trial) {
    // a general D (n x 2) and box
    MatrixXd D(4, 2);
    for (int i = 0; i < 8; ++i) D(i) = n01(rng);
    VectorXd w_bar(2);
    w_bar << 0.3 + std::abs(n01(rng)), 0.1 + std::abs(n01(rng));
    const std::vector<double> steps =
        trial == 0 ? std::vector<double>{0.3} : std::vector<double>{0.2, 0.4};  // periodic
    const auto models = discretize_steps(am, steps);
    const PeriodicLqResult lq =
        solve_periodic_lq(models, MatrixXd::Identity(4, 4), 0.1 * MatrixXd::Identity(2, 2));
    const int N = 4;
    const TighteningResult tr = tighten_periodic(models, lq.K, BoxDisturbance{D, w_bar}, c, N);
    const int L = static_cast<int>(models.size());
    for (int t = 1; t <= N; ++t) {
      std::vector<MatrixXd> Phi(t);
      for (int s = 0; s < t; ++s) {
        const int k = s % L;  // e_{s+1} = Phi_s e_s + D w_s, Phi_s the closed loop of step s
        Phi[s] = models[k].A + models[k].B * lq.K[k];
      }
      const MatrixXd& Kt = lq.K[t % L];
      for (int r = 0; r < c.h.size(); ++r) {
        const VectorXd a = c.Gx.row(r).transpose() + Kt.transpose() * c.Gu.row(r).transpose();
        EXPECT_NEAR(tr.margins[t](r), brute_force_margin(Phi, D, w_bar, a, t), 1e-10)
            << "trial " << trial << " t " << t << " row " << r;
      }
      // position radius: max over axes of the brute-force support of +-e_a
      double pm = 0.0;
      for (int ax = 0; ax < 2; ++ax) {
        VectorXd e = VectorXd::Zero(4);
        e(ax) = 1.0;
        pm = std::max(pm, brute_force_margin(Phi, D, w_bar, e, t));
      }
      EXPECT_NEAR(tr.position_margin_inf_m[t], pm, 1e-10);
      // an obstacle face: unit normal in the plane
      VectorXd f(2);
      f << std::cos(0.7), std::sin(0.7);
      VectorXd fx(4);
      fx << f(0), f(1), 0.0, 0.0;
      EXPECT_NEAR(position_row_margin(tr, f, t), brute_force_margin(Phi, D, w_bar, fx, t), 1e-10);
    }
  }
}

TEST(Tightening, ZeroDisturbanceGivesZeroMargins) {
  const AutopilotModel am{4, 3, 2};
  const LinearModel lm = discretize(am, 0.3);
  const MatrixXd K = lq_gain(lm, MatrixXd::Identity(4, 4), 0.1 * MatrixXd::Identity(2, 2));
  const TighteningResult tr =
      tighten(lm, K, position_disturbance(2, 0.0), stage_constraints(am, limits(2)), 3);
  for (const auto& m : tr.margins) EXPECT_EQ(m.cwiseAbs().maxCoeff(), 0.0);
}

TEST(Tightening, FoldedModelUncertaintyBoundsEveryRealisation) {
  const AutopilotModel am{4, 3, 2};
  const LinearModel lm = discretize(am, 0.3);
  const VehicleLimits lim = limits(2);
  const VectorXd xb = state_bound(am, lim);
  EXPECT_DOUBLE_EQ(xb(0), 60.0);
  EXPECT_DOUBLE_EQ(xb(2), 5.0);
  const double eps = 0.05;
  const BoxDisturbance W = fold_model_uncertainty(position_disturbance(2, 0.2), lm.A, eps, xb);
  ASSERT_EQ(W.D.cols(), 2 + 4);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    MatrixXd dA(4, 4);
    for (int i = 0; i < 16; ++i) dA(i) = eps * std::abs(lm.A(i)) * U(rng);
    EXPECT_LE(dA.cwiseAbs().rowwise().sum().maxCoeff(),
              eps * lm.A.cwiseAbs().rowwise().sum().maxCoeff());
    VectorXd x(4);
    for (int i = 0; i < 4; ++i) x(i) = xb(i) * U(rng);
    const VectorXd dx = dA * x;
    for (int i = 0; i < 4; ++i) EXPECT_LE(std::abs(dx(i)), W.w_bar(2 + i) + 1e-12);
  }
}

TEST(Tightening, SchurCheckFindsAnUnstableUncertaintyVertex) {
  MatrixXd A(2, 2), B(2, 1), K(1, 2);
  A << 0.95, 0.0, 0.0, 0.5;
  B << 0.0, 1.0;
  K << 0.0, 0.0;
  const UncertaintyCheck c = check_uncertain_closed_loop(A, B, K, 0.1);
  EXPECT_TRUE(c.schur_nominal);
  EXPECT_NEAR(c.nominal_spectral_radius, 0.95, 1e-12);
  EXPECT_FALSE(c.schur_all_vertices);
  EXPECT_NEAR(c.worst_spectral_radius, 1.045, 1e-12);
  EXPECT_EQ(c.vertices_checked, 4);
  EXPECT_NEAR(c.worst_delta_A(0, 0), 0.095, 1e-12);
  // the paper's vehicle with its LQ gain survives 10 % uncertainty
  const AutopilotModel am{4, 3, 2};
  const LinearModel lm = discretize(am, 0.3);
  const MatrixXd Kv = lq_gain(lm, MatrixXd::Identity(4, 4), 0.1 * MatrixXd::Identity(2, 2));
  const UncertaintyCheck v = check_uncertain_closed_loop(lm.A, lm.B, Kv, 0.1);
  EXPECT_TRUE(v.schur_all_vertices) << v.worst_spectral_radius;
  EXPECT_EQ(v.vertices_checked, 256);
  std::cout << "  vehicle model, eps = 0.1: nominal rho = " << v.nominal_spectral_radius
            << ", worst vertex rho = " << v.worst_spectral_radius << "\n";
}

TEST(Tightening, BadInputIsRejectedWithNameAndValue) {
  const AutopilotModel am{4, 3, 2};
  const LinearModel lm = discretize(am, 0.3);
  const MatrixXd K = MatrixXd::Zero(2, 4);
  const StageConstraints c = stage_constraints(am, limits(2));
  BoxDisturbance W = position_disturbance(2, 1.0);
  expect_invalid([&] { tighten(lm, K, W, c, 0); }, "horizon N", "0");
  expect_invalid([&] { tighten(LinearModel{lm.A, lm.B, 0.0}, K, W, c, 3); }, "step_s", "0");
  W.w_bar(1) = -0.5;
  expect_invalid([&] { tighten(lm, K, W, c, 3); }, "w_bar[1]", "-0.5");
  expect_invalid([&] { position_disturbance(2, -1.0); }, "w_bar_m", "-1");
  expect_invalid([&] { check_uncertain_closed_loop(lm.A, lm.B, K, -0.1); }, "epsilon", "-0.1");
  expect_invalid(
      [&] { fold_model_uncertainty(position_disturbance(2, 1.0), lm.A, -0.2, VectorXd::Ones(4)); },
      "epsilon", "-0.2");
}

}  // namespace
}  // namespace skein::controller

namespace skein::controller {
namespace {

// W with a velocity part (robust_design.md §1.1, §2.2): the kick parallelogram ⊕ residual box of
// case 3 (w̄ = 0.3 m, kicks up to one tick before a 0.2 s update, r_p = 0.018 m, r_v = 0.108 m/s)
// against the design study's independent numbers (tools/robust_study/robust_study.py, "lag, K = 0":
// m^p_1..3 = 0.32 0.63 0.90 m; b_min = 1.60 m), and the parallelogram against its definition.
TEST(Tightening, KickParallelogramWithResidualMatchesTheDesignStudy) {
  AutopilotModel am;  // kp 4, kd 3: case 3's autopilot
  const double tick = 0.1;
  const BoxDisturbance W = kick_residual_disturbance(am, tick, 0.3, 1, 0.018, 0.108);
  ASSERT_EQ(W.D.rows(), 4);
  ASSERT_EQ(W.D.cols(), 8);  // per axis: g1, g2, e_p, e_v
  // the parallelogram's vertices g1 ± g2 are exactly the two kick responses [1; 0], e^{A_c τ}[1; 0]
  const LinearModel one_tick = discretize(am, tick);
  const Eigen::Vector2d v0(1.0, 0.0), v1(one_tick.A(0, 0), one_tick.A(2, 0));
  const Eigen::Vector2d g1(W.D(0, 0), W.D(2, 0)), g2(W.D(0, 1), W.D(2, 1));
  EXPECT_LT((g1 + g2 - v0).norm(), 1e-15);
  EXPECT_LT((g1 - g2 - v1).norm(), 1e-15);
  EXPECT_NEAR(v1(0), 0.9819, 5e-5);  // robust_design.md §1.1: k = [0.9819; −0.3433]
  EXPECT_NEAR(v1(1), -0.3433, 5e-5);
  // the axes do not mix
  EXPECT_EQ(W.D.block(1, 0, 1, 4).norm(), 0.0);
  EXPECT_EQ(W.D.block(3, 0, 1, 4).norm(), 0.0);
  const LinearModel step = discretize(am, 2 * tick);
  const MatrixXd K0 = MatrixXd::Zero(2, 4);
  const TighteningResult tr = tighten(step, K0, W, stage_constraints(am, limits(2)), 3);
  EXPECT_NEAR(tr.position_margin_inf_m[1], 0.32, 0.005);
  EXPECT_NEAR(tr.position_margin_inf_m[2], 0.63, 0.005);
  EXPECT_NEAR(tr.position_margin_inf_m[3], 0.90, 0.005);
  VehicleLimits lim = limits(2);
  lim.v_max_mps = 5.0;
  lim.a_max_mps2 = 6.0;
  const HoverTerminal h = hover_terminal(am, step, lim, W, 3, 0.5);
  ASSERT_TRUE(h.exists);
  EXPECT_NEAR(h.box_min_m, 1.60, 0.005);
  EXPECT_NEAR(h.box_m, h.box_min_m + 0.1, 1e-12);
  // the position-only W of today's case 3: b_min = 1.37 m (§1.4)
  const HoverTerminal hp = hover_terminal(am, step, lim, position_disturbance(2, 0.3), 3, 0.5);
  ASSERT_TRUE(hp.exists);
  EXPECT_NEAR(hp.box_min_m, 1.37, 0.006);
  // the raw identified residual (0.087 m, 0.43 m/s) admits no hover set (§0): refused, not faked
  const HoverTerminal raw = hover_terminal(
      am, step, lim, kick_residual_disturbance(am, tick, 0.3, 1, 0.087, 0.43), 3, 0.5);
  EXPECT_FALSE(raw.exists);
  std::cout << "  W lag: margins " << tr.position_margin_inf_m[1] << " "
            << tr.position_margin_inf_m[2] << " " << tr.position_margin_inf_m[3] << " m, b_min "
            << h.box_min_m << " m; W position-only b_min " << hp.box_min_m << " m\n";
}

// W for the lag state (robust_design.md §9.2, §9.5): a third block per axis, the kick's response
// of a, and a residual a-column; case 3's numbers against tools/robust_study/tube_study.py ("lag
// model, hold law": b_min = 0.915 m at w̄ = 0.15 m, residual 0.02 m, 0.045 m/s, 1.4 m/s²).
TEST(Tightening, LagStateDisturbanceAndHoverBoxMatchTheStudy) {
  AutopilotModel am;
  am.lag_s = 0.045;
  const double tick = 0.1;
  const BoxDisturbance W = kick_residual_disturbance(am, tick, 0.15, 1, 0.02, 0.045, 1.4);
  ASSERT_EQ(W.D.rows(), 6);
  ASSERT_EQ(W.D.cols(), 10);  // per axis: g1, g2, e_p, e_v, e_a
  const LinearModel one_tick = discretize(am, tick);
  const Eigen::Vector3d v0(1.0, 0.0, 0.0), v1(one_tick.A(0, 0), one_tick.A(2, 0), one_tick.A(4, 0));
  const Eigen::Vector3d g1(W.D(0, 0), W.D(2, 0), W.D(4, 0)), g2(W.D(0, 1), W.D(2, 1), W.D(4, 1));
  EXPECT_LT((g1 + g2 - v0).norm(), 1e-15);
  EXPECT_LT((g1 - g2 - v1).norm(), 1e-15);
  EXPECT_EQ(W.D(4, 4), 1.0);  // the a residual on axis x's a
  EXPECT_EQ(
      W.D.block(1, 0, 1, 5).norm() + W.D.block(3, 0, 1, 5).norm() + W.D.block(5, 0, 1, 5).norm(),
      0.0);  // the axes do not mix
  VehicleLimits lim = limits(2);
  lim.v_max_mps = 5.0;
  lim.a_max_mps2 = 6.0;
  const LinearModel step = discretize(am, 2 * tick);
  const HoverTerminal h = hover_terminal(am, step, lim, W, 10, 0.0);
  ASSERT_TRUE(h.exists);
  EXPECT_NEAR(h.box_min_m, 0.915, 0.01);
  // the [p; v] model with today's case 3 residual: 1.51 m (the same study)
  const AutopilotModel paper;
  const HoverTerminal h2 =
      hover_terminal(paper, discretize(paper, 2 * tick), lim,
                     kick_residual_disturbance(paper, tick, 0.15, 1, 0.09, 0.31), 10, 0.0);
  ASSERT_TRUE(h2.exists);
  EXPECT_NEAR(h2.box_min_m, 1.51, 0.01);
  std::cout << "  lag state b_min " << h.box_min_m << " m, [p; v] b_min " << h2.box_min_m
            << " m (w̄ 0.15 m)\n";
  // an a residual needs the lag state; negative and non-finite values are refused by name
  expect_invalid([&] { kick_residual_disturbance(paper, 0.1, 0.15, 1, 0, 0, 1.0); },
                 "residual_a_mps2", "1");
  expect_invalid([&] { kick_residual_disturbance(am, 0.1, 0.15, 1, 0, 0, -1.0); },
                 "residual_a_mps2", "-1");
}

// A kick that may land 0..L ticks before an update (L ≥ 2: case 2's kick_lag_ticks 4): W's kick
// part must contain the hull of ±v_l (v_l the response after l ticks, computed here from
// discretize() directly) and, since a kick's position and velocity decay unimodally, have the
// hull's support along p and v — not L + 1 kicks' (the zonotope Σ_l α_l v_l used until
// 2026-12-24). Checked in 2000 random directions (containment ⟺ support inequality everywhere).
TEST(Tightening, KickLagZonotopeContainsTheHullAndHasItsSupportAlongPositionAndVelocity) {
  for (const double lag_s : {0.0, 0.045}) {
    AutopilotModel am;
    am.lag_s = lag_s;
    const double tick = 0.1;
    const int L = 4;
    const BoxDisturbance W = kick_residual_disturbance(am, tick, 1.0, L, 0, 0);
    const int n = am.state_size(), d = am.dims;
    ASSERT_EQ(W.D.cols(), (L + 1) * d);
    std::vector<VectorXd> v;  // axis x's responses, the full state
    for (int l = 0; l <= L; ++l) {
      const MatrixXd A = l == 0 ? MatrixXd::Identity(n, n) : discretize(am, l * tick).A;
      v.push_back(A.col(0));
    }
    const auto zono = [&](const VectorXd& c) { return (W.D.transpose() * c).cwiseAbs().sum(); };
    const auto hull = [&](const VectorXd& c) {
      double m = 0.0;
      for (const VectorXd& vl : v) m = std::max(m, std::abs(c.dot(vl)));
      return m;
    };
    std::mt19937 rng(7);
    std::normal_distribution<double> g;
    for (int k = 0; k < 2000; ++k) {
      VectorXd c(n);
      for (int i = 0; i < n; ++i) c(i) = g(rng);
      ASSERT_GE(zono(c), hull(c) - 1e-12) << "direction " << k << ", lag_s " << lag_s;
    }
    for (const int block : {0, 1}) {  // p and v of axis x
      VectorXd c = VectorXd::Zero(n);
      c(static_cast<Eigen::Index>(block) * d) = 1.0;
      EXPECT_NEAR(zono(c), hull(c), 1e-12) << "block " << block << ", lag_s " << lag_s;
    }
    VectorXd cp = VectorXd::Zero(n);
    cp(0) = 1.0;
    double sum_old = 0.0;  // the old zonotope's position support: Σ_l |p_l|
    for (const VectorXd& vl : v) sum_old += std::abs(vl(0));
    EXPECT_GT(sum_old, 4.0 * zono(cp));  // ≈ 5 kicks before, one now
  }
}

TEST(Tightening, KickResidualDisturbanceRejectsBadInput) {
  AutopilotModel am;
  expect_invalid([&] { kick_residual_disturbance(am, 0.0, 0.3, 1, 0, 0); }, "tick_s", "0");
  expect_invalid([&] { kick_residual_disturbance(am, 0.1, -0.3, 1, 0, 0); }, "w_bar_m", "-0.3");
  expect_invalid([&] { kick_residual_disturbance(am, 0.1, 0.3, 17, 0, 0); }, "kick_lag_ticks",
                 "17");
  expect_invalid([&] { kick_residual_disturbance(am, 0.1, 0.3, 1, std::nan(""), 0); },
                 "residual_p_m", "nan");
  expect_invalid([&] { kick_residual_disturbance(am, 0.1, 0.3, 1, 0, -1); }, "residual_v_mps",
                 "-1");
}

}  // namespace
}  // namespace skein::controller
