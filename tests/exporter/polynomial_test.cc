// The fitter and the rate extremes against independent references: a known 7th-order polynomial,
// analytic paths, brute-force dense sampling, finite joints.
#include "exporter/polynomial.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace skein::exporter {
namespace {

// Horner written out here, not the library's: the test's own evaluation of c0 + c1 t + …
double poly(const Eigen::Matrix<double, 8, 1>& c, double t) {
  double v = 0.0, tk = 1.0;
  for (int k = 0; k < 8; ++k) {
    v += c(k) * tk;
    tk *= t;
  }
  return v;
}

SampledPath sample(double t0, double t1, double dt,
                   const std::function<Eigen::Vector3d(double)>& f) {
  SampledPath p;
  const int n = static_cast<int>(std::lround((t1 - t0) / dt));
  for (int i = 0; i <= n; ++i) {
    const double t = t0 + i * dt;
    p.t_s.push_back(t);
    p.p_W_m.push_back(f(t));
  }
  return p;
}

TEST(Fit, AKnown7thOrderPolynomialIsReproducedInOnePiece) {
  std::mt19937_64 rng(27);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix<double, 8, 3> c;
  for (int k = 0; k < 8; ++k)
    for (int a = 0; a < 3; ++a) c(k, a) = u(rng) / std::pow(2.0, k);  // bounded over 3 s
  auto f = [&](double t) {
    return Eigen::Vector3d(poly(c.col(0), t), poly(c.col(1), t), poly(c.col(2), t));
  };
  FitSettings s;
  s.tolerance_m = 1e-6;
  s.max_piece_s = 10.0;
  s.smoothing_s = 0.0;  // the samples alone: the fit must be the polynomial itself
  const FitResult r = fit_path(sample(0.0, 3.0, 0.01, f), s);
  ASSERT_TRUE(r.within_tolerance) << r.why;
  ASSERT_EQ(r.trajectory.pieces.size(), 1u);
  EXPECT_NEAR(r.trajectory.pieces[0].duration_s, 3.0, 1e-12);
  for (int k = 0; k < 8; ++k)
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(r.trajectory.pieces[0].coeffs(k, a), c(k, a), 1e-8) << "t^" << k << " axis " << a;
  EXPECT_LT(r.max_deviation_m, 1e-9);
  // yaw stays 0
  EXPECT_EQ(r.trajectory.pieces[0].coeffs.col(3).norm(), 0.0);
}

TEST(Fit, TheSameAfterATimeShiftOfThePath) {
  // the polynomial's t = 0 is the path's first sample, wherever that is in the run
  auto f = [](double t) { return Eigen::Vector3d(t - 5.0, std::pow(t - 5.0, 3), 1.0); };
  FitSettings s;
  s.smoothing_s = 0.0;
  const FitResult r = fit_path(sample(5.0, 7.0, 0.02, f), s);
  ASSERT_TRUE(r.within_tolerance);
  EXPECT_NEAR(evaluate(r.trajectory, 0.0).x(), 0.0, 1e-9);
  EXPECT_NEAR(evaluate(r.trajectory, 2.0).y(), 8.0, 1e-8);
  EXPECT_NEAR(evaluate(r.trajectory, 1.0, 1).y(), 3.0, 1e-7);  // d/dt (t-5)^3 at t = 6
}

// A path no single septic follows within 2 cm: split until it does, C³ at every joint.
TEST(Fit, APathThatOnePieceCannotFollowIsSplitAndStaysC3) {
  auto f = [](double t) {
    return Eigen::Vector3d(std::sin(2.0 * M_PI * 0.7 * t), std::cos(2.0 * M_PI * 0.3 * t) * 2.0,
                           1.0 + 0.1 * t);
  };
  const SampledPath path = sample(0.0, 10.0, 0.025, f);
  FitSettings one;
  one.max_piece_s = 10.0;
  one.tolerance_m = 0.02;
  const FitResult r = fit_path(path, one);
  ASSERT_TRUE(r.within_tolerance) << r.why;
  EXPECT_GT(r.trajectory.pieces.size(), 1u);
  // the deviation claimed is the deviation measured, by the test's own evaluation
  double worst = 0.0;
  for (std::size_t i = 0; i < path.t_s.size(); ++i)
    worst = std::max(worst, (evaluate(r.trajectory, path.t_s[i]) - path.p_W_m[i]).norm());
  EXPECT_NEAR(worst, r.max_deviation_m, 1e-12);
  EXPECT_LE(worst, 0.02);
  double start = 0.0;
  for (std::size_t i = 0; i + 1 < r.trajectory.pieces.size(); ++i) {
    const auto& a = r.trajectory.pieces[i];
    const auto& b = r.trajectory.pieces[i + 1];
    start += a.duration_s;
    for (int order = 0; order <= 3; ++order) {
      const Eigen::Vector3d left = evaluate_piece(a, a.duration_s, order);
      const Eigen::Vector3d right = evaluate_piece(b, 0.0, order);
      EXPECT_LT((left - right).norm(), 1e-8 * (1.0 + left.norm()))
          << "joint at " << start << " s, derivative " << order;
    }
  }
  EXPECT_NEAR(start + r.trajectory.pieces.back().duration_s, 10.0, 1e-9);
}

TEST(Fit, AJumpInThePathIsRefusedWithThePieceNamed) {
  // a position step cannot be followed by a C³ curve within 1 cm: the fit says where it failed
  auto f = [](double t) { return Eigen::Vector3d(t < 1.0 ? 0.0 : 1.0, 0.0, 1.0); };
  FitSettings s;
  s.tolerance_m = 0.01;
  s.min_piece_s = 0.2;  // else pieces of 1/16 s would squeeze the step between two samples
  const FitResult r = fit_path(sample(0.0, 2.0, 0.025, f), s);
  EXPECT_FALSE(r.within_tolerance);
  EXPECT_NE(r.why.find("too short to split"), std::string::npos) << r.why;
  EXPECT_GT(r.max_deviation_m, 0.01);
  EXPECT_NEAR(r.max_deviation_at_s, 1.0, 0.1);
}

TEST(Fit, SparsePointsAreInterpolatedWithTheSmoothingTerm) {
  // plan points 0.5 s apart: fewer samples than unknowns per piece, the snap term decides
  SampledPath p;
  for (int i = 0; i <= 8; ++i) {
    p.t_s.push_back(0.5 * i);
    p.p_W_m.emplace_back(0.4 * i, std::sin(0.5 * i), 1.0);
  }
  FitSettings s;
  s.tolerance_m = 0.005;
  const FitResult r = fit_path(p, s);
  ASSERT_TRUE(r.within_tolerance) << r.why;
  for (std::size_t i = 0; i < p.t_s.size(); ++i)
    EXPECT_LT((evaluate(r.trajectory, p.t_s[i]) - p.p_W_m[i]).norm(), 0.005);
  // smooth between the points: no wild swing (the straight x line stays within 1 cm of 0.8 t)
  for (double t = 0.0; t <= 4.0; t += 0.01)
    EXPECT_NEAR(evaluate(r.trajectory, t).x(), 0.8 * t, 0.01) << t;
}

TEST(Fit, BadArgumentsArePreconditions) {
  SampledPath p;
  p.t_s = {0.0};
  p.p_W_m = {Eigen::Vector3d::Zero()};
  EXPECT_THROW(fit_path(p, FitSettings{}), std::invalid_argument);
  p.t_s = {0.0, 0.0};
  p.p_W_m = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  EXPECT_THROW(fit_path(p, FitSettings{}), std::invalid_argument);
}

// --- rate extremes

TEST(Rates, AnalyticExtremesOfKnownPieces) {
  // x = t² on [0, 2]: |v_x| max 4 at t = 2, |a_x| = 2 throughout; y = sin-like cubic
  // y = 3t - t³ on [0, 2]: v_y = 3 - 3t², |v_y| max 9 at t = 2; a_y = -6t, max 12 at t = 2
  PolynomialPiece pc;
  pc.duration_s = 2.0;
  pc.coeffs(2, 0) = 1.0;
  pc.coeffs(1, 1) = 3.0;
  pc.coeffs(3, 1) = -1.0;
  PiecewisePolynomial tr;
  tr.pieces = {pc};
  const RateExtremes e = rate_extremes(tr);
  EXPECT_NEAR(e.axis_speed_mps.value, 9.0, 1e-12);
  EXPECT_EQ(e.axis_speed_mps.axis, 1);
  EXPECT_NEAR(e.axis_speed_mps.at_s, 2.0, 1e-12);
  EXPECT_NEAR(e.axis_accel_mps2.value, 12.0, 1e-12);
  EXPECT_NEAR(e.speed_mps.value, std::hypot(4.0, 9.0), 1e-12);
  EXPECT_NEAR(e.accel_mps2.value, std::hypot(2.0, 12.0), 1e-12);
}

TEST(Rates, AnInteriorMaximumIsFoundExactly) {
  // x = 3αt² − t³, α = 1/√2: v_x = 6αt − 3t² has its interior maximum 3α² at t = α, a time
  // no grid of the root finder's safety net holds
  const double alpha = 1.0 / std::sqrt(2.0);
  PolynomialPiece pc;
  pc.duration_s = 2.0;
  pc.coeffs(2, 0) = 3.0 * alpha;
  pc.coeffs(3, 0) = -1.0;
  PiecewisePolynomial tr;
  tr.pieces = {pc};
  const RateExtremes e = rate_extremes(tr);
  // v = 6αt − 3t², max at t = α: 3α²; |v| at t = 2 is |12α − 12| = 3.51 > 1.5: the end wins
  EXPECT_NEAR(e.axis_speed_mps.value, std::abs(12.0 * alpha - 12.0), 1e-12);
  // on [0, 1] the interior maximum 3α² = 1.5 at t = α is the largest
  pc.duration_s = 1.0;
  tr.pieces = {pc};
  const RateExtremes f = rate_extremes(tr);
  EXPECT_NEAR(f.axis_speed_mps.value, 3.0 * alpha * alpha, 1e-12);
  EXPECT_NEAR(f.axis_speed_mps.at_s, alpha, 1e-9);
}

TEST(Rates, NeverBelowDenseSamplingAndEqualToItsLimit) {
  auto f = [](double t) {
    return Eigen::Vector3d(std::sin(2.0 * t) + 0.3 * t, std::cos(1.3 * t) * 1.5, std::sin(t));
  };
  const FitResult r = fit_path(sample(0.0, 8.0, 0.025, f), FitSettings{});
  ASSERT_TRUE(r.within_tolerance);
  const RateExtremes e = rate_extremes(r.trajectory);
  double v_axis = 0, v = 0, a_axis = 0, a = 0;
  const double T = r.trajectory.duration_s();
  for (int i = 0; i <= 200000; ++i) {
    const double t = T * i / 200000.0;
    const Eigen::Vector3d vel = evaluate(r.trajectory, t, 1), acc = evaluate(r.trajectory, t, 2);
    v_axis = std::max(v_axis, vel.cwiseAbs().maxCoeff());
    v = std::max(v, vel.norm());
    a_axis = std::max(a_axis, acc.cwiseAbs().maxCoeff());
    a = std::max(a, acc.norm());
  }
  // the exact maxima are at least the sampled ones and within the sampling's resolution of them
  EXPECT_GE(e.axis_speed_mps.value, v_axis - 1e-12);
  EXPECT_GE(e.speed_mps.value, v - 1e-12);
  EXPECT_GE(e.axis_accel_mps2.value, a_axis - 1e-12);
  EXPECT_GE(e.accel_mps2.value, a - 1e-12);
  EXPECT_NEAR(e.axis_speed_mps.value, v_axis, 1e-6);
  EXPECT_NEAR(e.speed_mps.value, v, 1e-6);
  EXPECT_NEAR(e.axis_accel_mps2.value, a_axis, 1e-5);
  EXPECT_NEAR(e.accel_mps2.value, a, 1e-5);
  // and near the path's own: v_x ≤ 2.3, a_x ≤ 4
  EXPECT_NEAR(e.axis_speed_mps.value, 2.3, 0.05);
}

}  // namespace
}  // namespace skein::exporter

namespace skein::exporter {
namespace {

// With the flown path's velocities in the fit, the polynomial's acceleration follows the path's
// (analytic here) instead of the swing that position errors within the tolerance allow between
// samples: positions carry a seeded ±5 mm error (as a kick or a log's rounding would), the
// velocities are exact.
TEST(Fit, VelocitySamplesKeepTheAccelerationNearThePaths) {
  const double w = 1.7;
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> noise(-0.005, 0.005);
  SampledPath p;
  for (int i = 0; i <= 320; ++i) {
    const double t = 0.025 * i;
    p.t_s.push_back(t);
    p.p_W_m.emplace_back(std::sin(w * t) + noise(rng), 0.5 * t * t + noise(rng), 1.0);
    p.v_W_mps.emplace_back(w * std::cos(w * t), t, 0.0);
  }
  auto worst_accel_error = [&](const FitResult& r) {
    double e = 0.0;
    for (double t = 0.0; t <= 8.0; t += 0.001) {
      const Eigen::Vector3d a(-w * w * std::sin(w * t), 1.0, 0.0);
      e = std::max(e, (evaluate(r.trajectory, t, 2) - a).norm());
    }
    return e;
  };
  const FitResult with_v = fit_path(p, FitSettings{});
  ASSERT_TRUE(with_v.within_tolerance);
  // the same path without its velocities: within the tolerance too, the acceleration far off
  SampledPath no_v = p;
  no_v.v_W_mps.clear();
  const FitResult without = fit_path(no_v, FitSettings{});
  ASSERT_TRUE(without.within_tolerance);
  std::printf("worst acceleration error: with velocities %.3f m/s^2, without %.3f m/s^2\n",
              worst_accel_error(with_v), worst_accel_error(without));
  EXPECT_LT(worst_accel_error(with_v), 0.3);
  EXPECT_GT(worst_accel_error(without), 3.0 * worst_accel_error(with_v));
}

}  // namespace
}  // namespace skein::exporter
