// Vehicle model (P1): exact ZOH discretisation, condensed prediction, stage constraints.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "controller/vehicle_model.h"

namespace skein::controller {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Independent reference: exp(M) by scaling and squaring of a 30-term Taylor series in long double.
Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic> expm_taylor(const MatrixXd& M) {
  using ML = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  const ML Ml = M.cast<long double>();
  int s = 0;
  const long double norm = Ml.cwiseAbs().rowwise().sum().maxCoeff();
  while (std::ldexp(norm, -s) > 0.25L) ++s;
  const ML X = Ml / std::ldexp(1.0L, s);
  ML term = ML::Identity(M.rows(), M.cols()), sum = term;
  for (int k = 1; k <= 30; ++k) {
    term = term * X / static_cast<long double>(k);
    sum += term;
  }
  for (int i = 0; i < s; ++i) sum = sum * sum;
  return sum;
}

// Classical RK4 of x' = f(x) over T in `steps` steps (the ODE references below).
template <typename F>
VectorXd rk4(F&& f, VectorXd x, double T, int steps) {
  const double h = T / steps;
  for (int i = 0; i < steps; ++i) {
    const VectorXd k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2),
                   k4 = f(x + h * k3);
    x += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return x;
}

// Second independent reference: RK4 on the ODE p' = v, v' = kp (u - p) - kd v.
VectorXd simulate_rk4(const AutopilotModel& m, const VectorXd& x0, const VectorXd& u, double T) {
  const int d = m.dims;
  auto f = [&](const VectorXd& x) {
    VectorXd dx(2 * d);
    dx.head(d) = x.tail(d);
    dx.tail(d) = m.kp_per_s2 * (u - x.head(d)) - m.kd_per_s * x.tail(d);
    return dx;
  };
  return rk4(f, x0, T, 20000);
}

// [A, B] of the exact ZOH by the series: expm([[Ac, Bc], [0, 0]] h) = [[A, B], [0, I]].
MatrixXd zoh_by_series(const ContinuousModel& c, double h) {
  const Eigen::Index n = c.Ac.rows(), m = c.Bc.cols();
  MatrixXd M = MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = c.Ac * h;
  M.topRightCorner(n, m) = c.Bc * h;
  return expm_taylor(M).cast<double>().topRows(n);
}

template <typename F>
void expect_invalid(F&& f, const std::string& name, const std::string& value) {
  try {
    f();
    FAIL() << "expected std::invalid_argument naming " << name;
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(name), std::string::npos) << msg;
    EXPECT_NE(msg.find(value), std::string::npos) << msg;
  }
}

// The lag state (robust_design.md §9.2): x = [p; v; a], a' = (kp (u − p) − kd v − a) / lag_s.
// Reference: RK4 on that ODE written out here, independently of continuous_model().
VectorXd simulate_lag_rk4(const AutopilotModel& m, const VectorXd& x0, const VectorXd& u,
                          double T) {
  const int d = m.dims;
  auto f = [&](const VectorXd& x) {
    VectorXd dx(3 * d);
    dx.head(d) = x.segment(d, d);
    dx.segment(d, d) = x.tail(d);
    dx.tail(d) =
        (m.kp_per_s2 * (u - x.head(d)) - m.kd_per_s * x.segment(d, d) - x.tail(d)) / m.lag_s;
    return dx;
  };
  return rk4(f, x0, T, 40000);
}

TEST(VehicleModel, LagStateDiscretisationMatchesItsOdeAndTheTaylorSeries) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-2.0, 2.0);
  for (int d : {1, 2, 3})
    for (double lag : {0.02, 0.045, 0.2})
      for (double h : {0.1, 0.2, 0.6}) {
        AutopilotModel am{4.0, 3.0, d};
        am.lag_s = lag;
        ASSERT_EQ(am.state_size(), 3 * d);
        const LinearModel lm = discretize(am, h);
        ASSERT_EQ(lm.A.rows(), 3 * d);
        ASSERT_EQ(lm.B.cols(), d);
        const MatrixXd E = zoh_by_series(continuous_model(am), h);
        EXPECT_LT((lm.A - E.topLeftCorner(3 * d, 3 * d)).cwiseAbs().maxCoeff(), 1e-11);
        EXPECT_LT((lm.B - E.topRightCorner(3 * d, d)).cwiseAbs().maxCoeff(), 1e-11);
        VectorXd x0(3 * d), u(d);
        for (int i = 0; i < 3 * d; ++i) x0(i) = U(rng);
        for (int i = 0; i < d; ++i) u(i) = U(rng);
        const VectorXd ref = simulate_lag_rk4(am, x0, u, h);
        EXPECT_LT((lm.A * x0 + lm.B * u - ref).cwiseAbs().maxCoeff(), 1e-8)
            << "d=" << d << " lag=" << lag << " h=" << h;
      }
}

TEST(VehicleModel, LagStateRestsAtItsPositionAndTendsToThePaperModel) {
  AutopilotModel am{4.0, 3.0, 2};
  am.lag_s = 0.045;
  const VectorXd p = (VectorXd(2) << 1.5, -2.0).finished();
  const VectorXd xr = rest_state(am, p);
  ASSERT_EQ(xr.size(), 6);
  EXPECT_EQ(position_of(am, xr), p);
  EXPECT_EQ(velocity_of(am, xr).norm(), 0.0);
  const LinearModel lm = discretize(am, 0.2);
  EXPECT_LT((lm.A * xr + lm.B * p - xr).cwiseAbs().maxCoeff(), 1e-12);  // hold u = p: at rest
  // a lag of 1e-5 s: p and v as the [p; v] model's, a = the commanded acceleration
  AutopilotModel fast = am;
  fast.lag_s = 1e-5;
  const AutopilotModel paper{4.0, 3.0, 2};
  const LinearModel lf = discretize(fast, 0.2), lp = discretize(paper, 0.2);
  const VectorXd v = (VectorXd(2) << 0.7, -0.3).finished();
  // from p0 = 0 with u = p, a starts at the commanded kp (u − p0) − kd v (the lag has settled)
  const VectorXd a_cmd = paper.kp_per_s2 * p - paper.kd_per_s * v;
  const VectorXd x3 = make_state(fast, VectorXd::Zero(2), v, a_cmd);
  VectorXd x2(4);
  x2 << 0.0, 0.0, v;
  const VectorXd y3 = lf.A * x3 + lf.B * p, y2 = lp.A * x2 + lp.B * p;
  EXPECT_LT((y3.head(4) - y2).cwiseAbs().maxCoeff(), 1e-3);
  // the accel row bounds the commanded acceleration only: zero on the lag block
  VehicleLimits lim;
  lim.a_max_mps2 = 6.0;
  const StageConstraints sc = stage_constraints(am, lim);
  ASSERT_EQ(sc.Gx.cols(), 6);
  EXPECT_EQ(sc.Gx.rightCols(2).cwiseAbs().maxCoeff(), 0.0);
  expect_invalid(
      [&] {
        AutopilotModel bad = am;
        bad.lag_s = -0.01;
        discretize(bad, 0.1);
      },
      "lag_s", "-0.01");
}

// The tube (robust_design.md §9.3): with a feedback the model is the closed loop the vehicle
// flies — at every tick the setpoint u = r + K (x − [r; 0; 0]) goes into the open-loop tick model.
// Reference: that loop written out, tick by tick, with the open-loop model (feedback cleared).
TEST(VehicleModel, TubeModelIsTheTickLoopTheVehicleFlies) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-2.0, 2.0);
  for (double lag : {0.0, 0.045})
    for (int g : {1, 2, 3}) {
      AutopilotModel am{4.0, 3.0, 2};
      am.lag_s = lag;
      am.feedback_p = -1.0;
      am.feedback_v = -0.45;
      am.feedback_a = lag > 0 ? 0.05 : 0.0;
      am.feedback_tick_s = 0.1;
      AutopilotModel open = am;
      open.feedback_p = open.feedback_v = open.feedback_a = 0.0;
      const LinearModel tick = discretize(open, 0.1);
      const LinearModel step = discretize(am, 0.1 * g);
      const int n = am.state_size();
      VectorXd x0(n), r(2);
      for (int i = 0; i < n; ++i) x0(i) = U(rng);
      for (int i = 0; i < 2; ++i) r(i) = U(rng);
      VehicleLimits lim;
      lim.a_max_mps2 = 6.0;
      const StageConstraints sc = stage_constraints(am, lim, 0.1 * g);
      EXPECT_EQ(sc.inner_acceleration_rows, (g - 1) * 4);
      const int acc0 = sc.velocity_rows;
      VectorXd x = x0;
      for (int i = 0; i < g; ++i) {
        const VectorXd u = setpoint_of(am, r, x);
        // the setpoint is r corrected by K (x − rest(r)), per axis
        for (int a = 0; a < 2; ++a) {
          const double e_a = lag > 0 ? x(4 + a) : 0.0;
          EXPECT_NEAR(
              u(a),
              r(a) + am.feedback_p * (x(a) - r(a)) + am.feedback_v * x(2 + a) + am.feedback_a * e_a,
              1e-12);
        }
        // the acceleration rows (at the step's start, then at each inner tick) are the
        // commanded acceleration kp (u − p) − kd v at that tick
        const VectorXd acc = 4.0 * (u - x.head(2)) - 3.0 * x.segment(2, 2);
        const Eigen::Index base = i == 0 ? acc0
                                         : sc.h.size() - sc.inner_acceleration_rows +
                                               static_cast<Eigen::Index>(i - 1) * 4;
        for (Eigen::Index a = 0; a < 2; ++a) {
          const Eigen::Index up = base + 2 * a, down = up + 1;  // +a_cmd ≤ a_max, −a_cmd ≤ a_max
          EXPECT_NEAR(sc.Gx.row(up).dot(x0) + sc.Gu.row(up).dot(r), acc(a), 1e-9)
              << "lag " << lag << " g " << g << " tick " << i;
          EXPECT_NEAR(sc.Gx.row(down).dot(x0) + sc.Gu.row(down).dot(r), -acc(a), 1e-9);
        }
        x = tick.A * x + tick.B * u;
      }
      EXPECT_LT((step.A * x0 + step.B * r - x).cwiseAbs().maxCoeff(), 1e-10)
          << "lag " << lag << " g " << g;
      // held r: at rest at r (the loop's equilibrium, k_p ≠ 1)
      const VectorXd xr = rest_state(am, r);
      EXPECT_LT((step.A * xr + step.B * r - xr).cwiseAbs().maxCoeff(), 1e-12);
    }
  AutopilotModel bad{4.0, 3.0, 2};
  bad.feedback_p = -1.0;
  bad.feedback_tick_s = 0.1;
  expect_invalid([&] { discretize(bad, 0.25); }, "step_s", "0.25");  // not a whole tick count
  bad.feedback_a = 0.1;
  expect_invalid([&] { discretize(bad, 0.2); }, "feedback_a", "0.1");  // no lag state
  bad.feedback_a = 0.0;
  bad.feedback_tick_s = 0.0;
  expect_invalid([&] { discretize(bad, 0.2); }, "feedback_tick_s", "0");
  bad.feedback_tick_s = 0.1;
  bad.feedback_p = 1.0;
  expect_invalid([&] { discretize(bad, 0.2); }, "feedback_p", "1");
}

TEST(VehicleModel, DiscretisationEqualsAugmentedExponentialBySeries) {
  for (int d : {1, 2, 3})
    for (double kp : {4.0, 1.5, 25.0})
      for (double kd : {3.0, 0.0, 8.0})
        for (double h : {0.01, 0.1, 0.3, 1.0, 2.5}) {
          const AutopilotModel am{kp, kd, d};
          const LinearModel lm = discretize(am, h);
          const MatrixXd E = zoh_by_series(continuous_model(am), h);
          EXPECT_LT((lm.A - E.topLeftCorner(2 * d, 2 * d)).cwiseAbs().maxCoeff(), 1e-12)
              << "d=" << d << " kp=" << kp << " kd=" << kd << " h=" << h;
          EXPECT_LT((lm.B - E.topRightCorner(2 * d, d)).cwiseAbs().maxCoeff(), 1e-12);
          EXPECT_DOUBLE_EQ(lm.step_s, h);
        }
}

TEST(VehicleModel, DiscretisationMatchesOdeIntegrationUnderHeldCommand) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01;
  const AutopilotModel am{4.0, 3.0, 3};
  for (double h : {0.1, 0.3, 0.4}) {
    VectorXd x0(6), u(3);
    for (int i = 0; i < 6; ++i) x0(i) = 3 * n01(rng);
    for (int i = 0; i < 3; ++i) u(i) = 5 * n01(rng);
    const LinearModel lm = discretize(am, h);
    EXPECT_LT((lm.A * x0 + lm.B * u - simulate_rk4(am, x0, u, h)).cwiseAbs().maxCoeff(), 1e-10);
  }
}

TEST(VehicleModel, ZeroStepIsIdentity) {
  const LinearModel lm = discretize(AutopilotModel{}, 0.0);
  EXPECT_TRUE(lm.A.isApprox(MatrixXd::Identity(4, 4)));
  EXPECT_EQ(lm.B.cwiseAbs().maxCoeff(), 0.0);
}

TEST(VehicleModel, StateOrderingPositionsThenVelocitiesAndAxesDecoupled) {
  const LinearModel lm = discretize(AutopilotModel{4, 3, 2}, 0.3);
  EXPECT_GT(lm.A(0, 2), 0.0);  // p_x driven by v_x
  EXPECT_EQ(lm.A(0, 1), 0.0);  // not by p_y
  EXPECT_EQ(lm.A(0, 3), 0.0);  // nor v_y
  EXPECT_GT(lm.B(2, 0), 0.0);  // u_x accelerates v_x
  EXPECT_EQ(lm.B(2, 1), 0.0);
  // the commanded position is an equilibrium: x = [u; 0] stays
  VectorXd u(2);
  u << 3.0, -2.0;
  VectorXd xe(4);
  xe << u(0), u(1), 0.0, 0.0;
  EXPECT_LT((lm.A * xe + lm.B * u - xe).norm(), 1e-12);
}

TEST(VehicleModel, CondensedPredictionEqualsRolloutWithUnequalSteps) {
  const AutopilotModel am{4.0, 3.0, 2};
  const std::vector<double> steps{0.2, 0.4, 0.3, 0.1, 0.25};
  const auto models = discretize_steps(am, steps);
  const Condensed c = condense(models);
  ASSERT_EQ(c.Phi.rows(), 20);
  ASSERT_EQ(c.Gamma.cols(), 10);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n01;
  for (int trial = 0; trial < 20; ++trial) {
    VectorXd x0(4), U(10);
    for (int i = 0; i < 4; ++i) x0(i) = n01(rng);
    for (int i = 0; i < 10; ++i) U(i) = n01(rng);
    const VectorXd X = c.Phi * x0 + c.Gamma * U;
    VectorXd x = x0;
    for (int t = 0; t < 5; ++t) {
      x = models[t].A * x + models[t].B * U.segment(static_cast<Eigen::Index>(2) * t, 2);
      EXPECT_LT((X.segment(static_cast<Eigen::Index>(4) * t, 4) - x).norm(), 1e-12);
    }
  }
  // Gamma is block lower triangular: x_1 does not depend on u_1..
  EXPECT_EQ(c.Gamma.block(0, 2, 4, 8).cwiseAbs().maxCoeff(), 0.0);
}

TEST(VehicleModel, StageConstraintsEncodeVelocityAccelerationWorkspace) {
  const AutopilotModel am{4.0, 3.0, 3};
  VehicleLimits lim;
  lim.v_max_mps = 5.0;
  lim.a_max_mps2 = 8.0;
  lim.workspace_lo_m = Eigen::Vector3d(-10, -20, 0);
  lim.workspace_hi_m = Eigen::Vector3d(30, 20, 10);
  const StageConstraints c = stage_constraints(am, lim);
  EXPECT_EQ(c.h.size(), 18);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int inside = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    VectorXd x(6), u(3);
    for (int a = 0; a < 3; ++a) {
      x(a) = 25 * U(rng) + 5;
      x(3 + a) = 6 * U(rng);
      u(a) = x(a) + 3 * U(rng);
    }
    bool ok = true;
    for (int a = 0; a < 3; ++a) {
      const double acc = am.kp_per_s2 * (u(a) - x(a)) - am.kd_per_s * x(3 + a);
      ok = ok && std::abs(x(3 + a)) <= 5.0 && std::abs(acc) <= 8.0 &&
           x(a) >= lim.workspace_lo_m(a) && x(a) <= lim.workspace_hi_m(a);
    }
    const bool rows_ok = ((c.Gx * x + c.Gu * u - c.h).array() <= 0.0).all();
    EXPECT_EQ(ok, rows_ok);
    inside += ok;
  }
  EXPECT_GT(inside, 20);  // both outcomes are exercised
  const StateRows s = state_only_rows(c);
  EXPECT_EQ(s.h.size(), 12);
  // no acceleration limit: rows dropped
  lim.a_max_mps2 = INFINITY;
  EXPECT_EQ(stage_constraints(am, lim).h.size(), 12);
}

TEST(VehicleModel, BadInputIsRejectedWithNameAndValue) {
  expect_invalid([] { discretize(AutopilotModel{}, -0.1); }, "step_s", "-0.1");
  expect_invalid([] { discretize(AutopilotModel{}, NAN); }, "step_s", "nan");
  expect_invalid([] { discretize(AutopilotModel{-1.0, 3.0, 2}, 0.1); }, "kp_per_s2", "-1");
  expect_invalid([] { discretize(AutopilotModel{4.0, 3.0, 5}, 0.1); }, "dims", "5");
  expect_invalid([] { discretize_steps(AutopilotModel{}, {0.3, 0.0}); }, "steps_s[1]", "0");
  expect_invalid([] { condense({}); }, "horizon N", "0");
  expect_invalid(
      [] {
        condense({discretize(AutopilotModel{}, 0.3), discretize(AutopilotModel{}, 0.0)});
      },
      "steps[1].step_s", "0");
  expect_invalid(
      [] {
        VehicleLimits l;
        l.v_max_mps = -5;
        stage_constraints(AutopilotModel{}, l);
      },
      "v_max_mps", "-5");
  expect_invalid(
      [] {
        VehicleLimits l;
        l.workspace_lo_m = Eigen::Vector3d(0, 0, 0);
        l.workspace_hi_m = Eigen::Vector3d(1, 1, 1);
        stage_constraints(AutopilotModel{}, l);  // dims = 2
      },
      "workspace_lo_m.size()", "3");
  expect_invalid(
      [] {
        VehicleLimits l;
        l.workspace_lo_m = Eigen::Vector2d(0, 5);
        l.workspace_hi_m = Eigen::Vector2d(1, 1);
        stage_constraints(AutopilotModel{}, l);
      },
      "workspace_lo_m[1]", "5");
}

}  // namespace
}  // namespace skein::controller
