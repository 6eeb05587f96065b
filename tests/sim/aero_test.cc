// Aerodynamic interaction (sim/aero.h): each formula against values worked by hand from its
// source, the Dryden generator's statistics against its spectrum, determinism, and the effects in
// the World (the downwash hover offset against the autopilot's stiffness; off = no change).
#include "sim/aero.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/world.h"
#include "tests/sim/sim_test_support.h"

namespace skein::sim {
namespace {

using testing::bytes_of;

constexpr double kR_cf2 = 0.0231348;  // cf2x.urdf prop_radius, m

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// --- downwash: gym-pybullet-drones' PYB_DW, F = C1 (R / (4 dz))^2 exp(-r^2 / (2 beta^2))
// ----------

TEST(Downwash, MatchesTheFormulaWorkedByHand) {
  const DownwashParams p;  // cf2x.urdf: C1 = 2267.18, C2 = 0.16, C3 = -0.11
  const Eigen::Vector3d below(1.0, 2.0, 1.0);
  // dz = 1 m, r = 0: R / 4 = 0.0057837, squared 3.34512e-5, x 2267.18 = 0.0758399 N
  EXPECT_NEAR(downwash_force_z_N(p, kR_cf2, below, below + Eigen::Vector3d(0, 0, 1.0)), -0.0758399,
              1e-7);
  // dz = 1 m, r = 0.05 m: beta = 0.16 - 0.11 = 0.05, so exp(-1/2) = 0.6065307: 0.0459992 N
  EXPECT_NEAR(downwash_force_z_N(p, kR_cf2, below, below + Eigen::Vector3d(0.03, 0.04, 1.0)),
              -0.0459992, 1e-7);
  // dz = 0.5 m, r = 0: R / 2 = 0.0115674, squared 1.338047e-4, x 2267.18 = 0.303359 N
  EXPECT_NEAR(downwash_force_z_N(p, kR_cf2, below, below + Eigen::Vector3d(0, 0, 0.5)), -0.303359,
              1e-6);
  // dz = 0.5 m: beta = 0.08 - 0.11 = -0.03 (its square enters); r = 0.03 m: exp(-1/2)
  EXPECT_NEAR(downwash_force_z_N(p, kR_cf2, below, below + Eigen::Vector3d(0, -0.03, 0.5)),
              -0.303359 * 0.6065307, 1e-6);
  // dz = 2 m, r = 0.1 m: beta = 0.21; (R / 8)^2 = 8.36280e-6 x 2267.18 = 0.0189600 N,
  // exp(-0.5 (0.1 / 0.21)^2) = exp(-0.113379) = 0.892809: 0.0169277 N
  EXPECT_NEAR(downwash_force_z_N(p, kR_cf2, below, below + Eigen::Vector3d(0.1, 0, 2.0)),
              -0.0169277, 1e-7);
}

TEST(Downwash, OnlyAVehicleAboveBlowsAndOnlyWithinRange) {
  const DownwashParams p;
  const Eigen::Vector3d x(0, 0, 1);
  EXPECT_EQ(downwash_force_z_N(p, kR_cf2, x, x), 0.0);                               // level
  EXPECT_EQ(downwash_force_z_N(p, kR_cf2, x, x - Eigen::Vector3d(0, 0, 0.5)), 0.0);  // below
  // 10 m aside: gym-pybullet-drones' cut-off (exactly 0, not just small)
  EXPECT_EQ(downwash_force_z_N(p, kR_cf2, x, x + Eigen::Vector3d(10.0, 0, 1.0)), 0.0);
  EXPECT_LT(downwash_force_z_N(p, kR_cf2, x, x + Eigen::Vector3d(0, 0, 3.0)), 0.0);
  // far aside the Gaussian underflows: downwash_force_z_N skips exp where it would give +0 (the
  // premise, checked on this libm), so the result is what the formula gives
  EXPECT_EQ(std::exp(-746.0), 0.0);
  const Eigen::Vector3d far = x + Eigen::Vector3d(1.2, 0, 0.5);  // 0.5 (1.2 / 0.03)^2 = 800
  EXPECT_EQ(downwash_force_z_N(p, kR_cf2, x, far),
            -p.coeff_1_N * std::pow(kR_cf2 / 2.0, 2) * std::exp(-0.5 * 1.44 / 9e-4));
}

TEST(Downwash, WhereBetaVanishesTheGaussianIsItsLimit) {
  // beta = 0.16 dz - 0.11 = 0 at dz = 0.6875 m: a Dirac-narrow wake, 1 below the axis, 0 aside
  DownwashParams p;
  p.coeff_2 = 1.0;
  p.coeff_3_m = -0.5;  // beta = dz - 0.5: exactly 0 at dz = 0.5 (no rounding)
  const Eigen::Vector3d x(0, 0, 1);
  const double on_axis = downwash_force_z_N(p, kR_cf2, x, x + Eigen::Vector3d(0, 0, 0.5));
  EXPECT_DOUBLE_EQ(on_axis, -p.coeff_1_N * std::pow(kR_cf2 / 2.0, 2));
  EXPECT_EQ(downwash_force_z_N(p, kR_cf2, x, x + Eigen::Vector3d(1e-9, 0, 0.5)), 0.0);
}

TEST(Downwash, VerticalDistanceIsFlooredAtMinVertical) {
  // 1 mm above, straight over: the fit's 1/dz^2 would give 75 800 N; floored at 0.1 m: 7.58 N
  DownwashParams p;
  const Eigen::Vector3d x(0, 0, 1);
  EXPECT_NEAR(downwash_force_z_N(p, kR_cf2, x, x + Eigen::Vector3d(0, 0, 0.001)),
              -2267.18 * std::pow(kR_cf2 / 0.4, 2), 1e-12);
  // below the floor the force is the floor's, exactly (0.125 m: a height difference without
  // rounding)
  p.min_vertical_m = 0.125;
  EXPECT_EQ(downwash_force_z_N(p, kR_cf2, x, x + Eigen::Vector3d(0, 0, 0.001)),
            downwash_force_z_N(p, kR_cf2, x, x + Eigen::Vector3d(0, 0, 0.125)));
}

TEST(Downwash, ValidationNamesTheFieldAndTheValue) {
  auto bad = [](std::function<void(DownwashParams&)> edit) {
    DownwashParams p;
    edit(p);
    return message_of([&] { validate(p); });
  };
  EXPECT_NE(bad([](auto& p) { p.coeff_1_N = -1.0; }).find("DownwashParams.coeff_1_N = -1"),
            std::string::npos);
  EXPECT_NE(bad([](auto& p) { p.coeff_2 = NAN; }).find("coeff_2"), std::string::npos);
  EXPECT_NE(bad([](auto& p) { p.coeff_3_m = INFINITY; }).find("coeff_3_m"), std::string::npos);
  EXPECT_NE(bad([](auto& p) { p.min_vertical_m = 0.0; }).find("min_vertical_m = 0"),
            std::string::npos);
  EXPECT_NE(bad([](auto& p) { p.max_horizontal_m = -2.0; }).find("max_horizontal_m = -2"),
            std::string::npos);
  EXPECT_EQ(bad([](auto&) {}), "");
}

// --- ground effect: Cheeseman-Bennett T_IGE / T_OGE = 1 / (1 - (R / (4 z))^2) --------------------

TEST(GroundEffect, MatchesCheesemanBennettWorkedByHand) {
  const GroundEffectParams p;
  // z = 0.05 m: R / (4 z) = 0.115674, squared 0.0133805, 1 / 0.9866195 = 1.0135620
  EXPECT_NEAR(ground_effect_factor(p, kR_cf2, 0.05), 1.0135620, 1e-7);
  // z = R: 1 / (1 - 1/16) = 16/15
  EXPECT_NEAR(ground_effect_factor(p, kR_cf2, kR_cf2), 16.0 / 15.0, 1e-15);
  // z = 2R (hummingbird-sized rotor, R = 0.1 m): 1 / (1 - 1/64) = 64/63
  EXPECT_NEAR(ground_effect_factor(p, 0.1, 0.2), 64.0 / 63.0, 1e-15);
  // far up it vanishes: z = 100 R: 1 / (1 - 1/160000)
  EXPECT_NEAR(ground_effect_factor(p, kR_cf2, 100 * kR_cf2), 160000.0 / 159999.0, 1e-15);
}

TEST(GroundEffect, HeldAtTheFloorBelowMinHeight) {
  GroundEffectParams p;  // floor z = R/2: 1 / (1 - 1/4) = 4/3
  EXPECT_NEAR(ground_effect_factor(p, kR_cf2, 0.5 * kR_cf2), 4.0 / 3.0, 1e-15);
  EXPECT_EQ(ground_effect_factor(p, kR_cf2, 0.01), ground_effect_factor(p, kR_cf2, 0.5 * kR_cf2));
  EXPECT_EQ(ground_effect_factor(p, kR_cf2, -1.0), ground_effect_factor(p, kR_cf2, 0.0));
  p.min_height_over_radius = 1.0;  // floor z = R: 16/15
  EXPECT_NEAR(ground_effect_factor(p, kR_cf2, 0.0), 16.0 / 15.0, 1e-15);
}

TEST(GroundEffect, ValidationNamesTheFieldAndTheValue) {
  GroundEffectParams p;
  p.min_height_over_radius = 0.25;
  EXPECT_NE(
      message_of([&] { validate(p); }).find("GroundEffectParams.min_height_over_radius = 0.25"),
      std::string::npos);
  p = {};
  p.ground_z_m = NAN;
  EXPECT_NE(message_of([&] { validate(p); }).find("ground_z_m"), std::string::npos);
}

// --- Dryden turbulence (MIL-F-8785C)
// --------------------------------------------------------------

TEST(Dryden, LowAltitudeIntensitiesAndScalesWorkedByHand) {
  // h = 100 ft (30.48 m), W20 = 15 kt = 7.71667 m/s ("light"):
  // 0.177 + 0.000823 * 100 = 0.2593; 0.2593^1.2 = 0.197950 -> L_u = L_v = 505.17 ft = 153.98 m;
  // sigma_w = 0.771667 m/s; 0.2593^0.4 = 0.582805 -> sigma_u = sigma_v = 1.32406 m/s; L_w = h
  const TurbulenceParams t = dryden_low_altitude(15.0 * 1852.0 / 3600.0, 30.48);
  EXPECT_NEAR(t.scale_length_m(0), 153.98, 0.01);
  EXPECT_NEAR(t.scale_length_m(1), 153.98, 0.01);
  EXPECT_NEAR(t.scale_length_m(2), 30.48, 1e-12);
  EXPECT_NEAR(t.sigma_mps(2), 0.771667, 1e-6);
  EXPECT_NEAR(t.sigma_mps(0), 1.32406, 1e-5);
  EXPECT_NEAR(t.sigma_mps(1), 1.32406, 1e-5);
  EXPECT_FALSE(t.enabled);
  EXPECT_NE(message_of([] { dryden_low_altitude(5.0, 400.0); }).find("altitude_m = 400"),
            std::string::npos);
  EXPECT_NE(message_of([] { dryden_low_altitude(-1.0, 2.0); }).find("wind_at_6m_mps = -1"),
            std::string::npos);
}

// The analytic autocorrelations (MIL-F-8785C Dryden), tau >= 0.
double rho_u(double tau, double T) { return std::exp(-tau / T); }
double rho_vw(double tau, double T) { return (1.0 - tau / (2.0 * T)) * std::exp(-tau / T); }

TEST(Dryden, SecondOrderFilterIsExactAtTheSampleTimes) {
  // deterministic: the discrete process's covariance is stationary and its autocorrelation at
  // every lag k is the Dryden R_v(k h) (no sampling, no statistics)
  for (const double L : {0.5, 4.0, 150.0}) {
    for (const double h : {1.0 / 400.0, 0.05}) {
      const double sigma = 1.3, V = 3.0, T = L / V;
      const DrydenSecondOrderFilter f = dryden_second_order_filter(sigma, L, V, h);
      const Eigen::Matrix2d stationary = f.Phi * f.P * f.Phi.transpose() + f.Q;
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j)
          EXPECT_NEAR(stationary(i, j), f.P(i, j), 1e-12 * f.P.norm()) << L << " " << h;
      EXPECT_NEAR((f.c * f.P * f.c.transpose())(0, 0), sigma * sigma, 1e-12);
      Eigen::Matrix2d Phik = Eigen::Matrix2d::Identity();
      for (int k = 0; k <= 400; ++k) {
        const double r = (f.c * Phik * f.P * f.c.transpose())(0, 0);
        EXPECT_NEAR(r, sigma * sigma * rho_vw(k * h, T), 1e-12) << L << " " << h << " " << k;
        Phik = f.Phi * Phik;
      }
    }
  }
}

// Sample autocorrelation at lag k, and Bartlett's standard error of it for the process whose
// true autocorrelation is rho(j h).
struct Sample {
  std::vector<double> x;
  double mean() const {
    double s = 0;
    for (double v : x) s += v;
    return s / x.size();
  }
  double autocov(std::size_t k) const {
    const double m = mean();
    double s = 0;
    for (std::size_t i = 0; i + k < x.size(); ++i) s += (x[i] - m) * (x[i + k] - m);
    return s / x.size();
  }
};

double bartlett_se(const std::function<double(int)>& rho, int k, std::size_t n, int jmax) {
  // var(r_k) ~ (1/n) sum_j [rho_{j+k}^2 + rho_{j-k} rho_{j+k} - 4 rho_k rho_j rho_{j+k}
  //                         + 2 rho_j^2 rho_k^2]   (Bartlett 1946)
  auto r = [&](int j) { return rho(std::abs(j)); };
  double s = 0;
  for (int j = -jmax; j <= jmax; ++j)
    s += r(j + k) * r(j + k) + r(j - k) * r(j + k) - 4 * r(k) * r(j) * r(j + k) +
         2 * r(j) * r(j) * r(k) * r(k);
  return std::sqrt(s / n);
}

TEST(Dryden, GustVarianceAndAutocorrelationMatchTheSpectrum) {
  TurbulenceParams p;
  p.enabled = true;
  p.mean_wind_mps = 5.0;
  p.sigma_mps = Eigen::Vector3d(1.5, 1.2, 0.8);
  p.scale_length_m = Eigen::Vector3d(20.0, 15.0, 4.0);  // T = 4, 3, 0.8 s
  const double h = 0.05;
  const std::size_t n = 2'000'000;  // 100 000 s: 25 000 T_u
  DrydenTurbulence gen(p, h, 2026);
  Sample s[3];
  for (auto& a : s) a.x.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& g = gen.step();
    for (int a = 0; a < 3; ++a) s[a].x.push_back(g(a));
  }
  for (int a = 0; a < 3; ++a) {
    SCOPED_TRACE(a);
    const double T = p.scale_length_m(a) / p.mean_wind_mps,
                 sigma2 = p.sigma_mps(a) * p.sigma_mps(a);
    std::function<double(int)> rho = [&](int j) {
      return a == 0 ? rho_u(j * h, T) : rho_vw(j * h, T);
    };
    const int jmax = static_cast<int>(30 * T / h);
    // variance: var(s^2) / sigma^4 ~ (2 / n) sum_j rho_j^2; 5 standard errors
    double sum_rho2 = 0;
    for (int j = -jmax; j <= jmax; ++j) sum_rho2 += rho(std::abs(j)) * rho(std::abs(j));
    const double se_var = std::sqrt(2.0 * sum_rho2 / n);
    const double c0 = s[a].autocov(0);
    std::printf("  axis %d: variance %.5f vs %.5f (rel. se %.4f), mean %.5f\n", a, c0, sigma2,
                se_var, s[a].mean());
    EXPECT_NEAR(c0 / sigma2, 1.0, 5 * se_var);
    EXPECT_NEAR(s[a].mean(), 0.0, 5 * p.sigma_mps(a) * std::sqrt(sum_rho2 / n));
    for (const double lag_T : {0.25, 0.5, 1.0, 2.0}) {
      const int k = static_cast<int>(std::lround(lag_T * T / h));
      const double r = s[a].autocov(k) / c0;
      const double se = bartlett_se(rho, k, n, jmax);
      std::printf("    lag %.2f T: %.4f vs %.4f (se %.4f)\n", lag_T, r, rho(k), se);
      EXPECT_NEAR(r, rho(k), 5 * se) << "lag " << lag_T << " T";
    }
  }
  // the transverse shape differs from the longitudinal one: at 2 T, (1 - 1) e^-2 = 0 vs e^-2
  EXPECT_NEAR(rho_vw(2.0, 1.0), 0.0, 1e-15);
}

TEST(Dryden, SameSeedSameSequenceBitForBit) {
  TurbulenceParams p;
  p.enabled = true;
  p.mean_wind_mps = 2.0;
  p.direction_rad = 0.7;
  p.sigma_mps = Eigen::Vector3d(1.0, 1.0, 0.5);
  p.scale_length_m = Eigen::Vector3d(15.0, 15.0, 2.0);
  DrydenTurbulence a(p, 1.0 / 400.0, 7), b(p, 1.0 / 400.0, 7), c(p, 1.0 / 400.0, 8);
  bool differs = false;
  for (int k = 0; k < 20000; ++k) {
    const Eigen::Vector3d ga = a.step(), gb = b.step(), gc = c.step();
    ASSERT_EQ(std::memcmp(ga.data(), gb.data(), sizeof(double) * 3), 0) << k;
    const Eigen::Vector3d wa = a.wind_W_mps(), wb = b.wind_W_mps();
    ASSERT_EQ(std::memcmp(wa.data(), wb.data(), sizeof(double) * 3), 0) << k;
    differs = differs || ga != gc;
  }
  EXPECT_TRUE(differs);
  // the wind in W: the mean along the heading, u along it, v to its left, w up
  const Eigen::Vector3d g = a.gust_uvw_mps(), w = a.wind_W_mps();
  EXPECT_NEAR(w.x(), (2.0 + g(0)) * std::cos(0.7) - g(1) * std::sin(0.7), 1e-12);
  EXPECT_NEAR(w.y(), (2.0 + g(0)) * std::sin(0.7) + g(1) * std::cos(0.7), 1e-12);
  EXPECT_EQ(w.z(), g(2));
}

TEST(Dryden, ValidationNamesTheFieldAndTheValue) {
  auto bad = [](std::function<void(TurbulenceParams&)> edit) {
    TurbulenceParams p;
    p.enabled = true;
    p.mean_wind_mps = 3.0;
    p.sigma_mps = Eigen::Vector3d(1, 1, 1);
    edit(p);
    return message_of([&] { validate(p); });
  };
  EXPECT_EQ(bad([](auto&) {}), "");
  EXPECT_NE(bad([](auto& p) { p.mean_wind_mps = 0.0; }).find("mean_wind_mps = 0"),
            std::string::npos);
  EXPECT_NE(bad([](auto& p) { p.sigma_mps(1) = -0.5; }).find("sigma_mps.v = -0.5"),
            std::string::npos);
  EXPECT_NE(bad([](auto& p) { p.scale_length_m(2) = 0.0; }).find("scale_length_m.w = 0"),
            std::string::npos);
  EXPECT_NE(bad([](auto& p) { p.direction_rad = NAN; }).find("direction_rad"), std::string::npos);
  // off: not looked at
  TurbulenceParams off;
  off.mean_wind_mps = -1.0;
  EXPECT_NO_THROW(validate(off));
  // and through the world
  World world;
  WindParams wind;
  wind.turbulence.enabled = true;  // V = 0
  EXPECT_THROW(
      world.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(0, 0, 1), 0.0, wind),
      std::invalid_argument);
  WorldParams wp;
  wp.downwash.min_vertical_m = -1.0;
  EXPECT_THROW(World{wp}, std::invalid_argument);
  wp = {};
  wp.ground_effect.min_height_over_radius = 0.1;
  EXPECT_THROW(World{wp}, std::invalid_argument);
}

// --- in the World ------------------------------------------------------------------------------

// The autopilot's position loop has no integrator (docs/sim.md): a constant vertical force F
// (N, up positive) settles the vehicle at z_sp + F / (m k_p), where a_des = k_p (z_sp - z)
// supplies exactly -F/m. With F depending on the height itself (downwash: F(dz); ground effect:
// a thrust factor), the offset d is the fixed point of that balance; solved by bisection here,
// independently of the simulator.
double bisect(const std::function<double(double)>& f, double lo, double hi) {
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(lo) < 0) == (f(mid) < 0) ? lo = mid : hi = mid;
  }
  return 0.5 * (lo + hi);
}

struct Hover {
  VehicleState below, above;
};

Hover hover_under(double dz0, bool downwash_on, double seconds) {
  WorldParams wp;
  wp.downwash.enabled = downwash_on;
  World world(wp);
  const QuadrotorParams q;
  world.add_vehicle(q, AutopilotParams{}, Eigen::Vector3d(0.3, -0.2, 1.0), 0.0);
  world.add_vehicle(q, AutopilotParams{}, Eigen::Vector3d(0.3, -0.2, 1.0 + dz0), 0.0);
  world.step(static_cast<std::int64_t>(seconds * 400));
  return {world.state(0), world.state(1)};
}

TEST(AeroWorld, DownwashHoverLossMatchesTheModelsPrediction) {
  const QuadrotorParams q;
  const AutopilotParams ap;
  const double k_p = ap.k_p_per_s2(2), m = q.mass_kg;
  const DownwashParams dw;
  for (const double dz0 : {0.5, 1.0}) {
    SCOPED_TRACE(dz0);
    // m k_p d = |F(dz0 + d)|: the stiffness of the position loop against the model's force
    const double d = bisect(
        [&](double d) {
          const Eigen::Vector3d below(0, 0, 0), above(0, 0, dz0 + d);
          return m * k_p * d + downwash_force_z_N(dw, q.rotor_radius_m, below, above);
        },
        0.0, 3.0);
    const Hover h = hover_under(dz0, true, 20.0);
    const double loss = 1.0 - h.below.position_W_m.z();
    std::printf("  dz0 = %.2f m: altitude loss %.6f m, predicted %.6f m (force at rest %.4f N)\n",
                dz0, loss, d,
                -downwash_force_z_N(dw, q.rotor_radius_m, Eigen::Vector3d::Zero(),
                                    Eigen::Vector3d(0, 0, dz0 + d)));
    EXPECT_GT(d, 0.3);  // a large effect (the cf2x fit: 0.30 N at 0.5 m, more than the weight)
    EXPECT_NEAR(loss, d, 1e-4 * d);
    EXPECT_NEAR(h.below.velocity_W_mps.norm(), 0.0, 1e-6);
    // the wake is straight down: nothing sideways, and the vehicle above feels nothing
    EXPECT_NEAR(h.below.position_W_m.x(), 0.3, 1e-9);
    EXPECT_NEAR(h.below.position_W_m.y(), -0.2, 1e-9);
    const Hover off = hover_under(dz0, false, 20.0);
    EXPECT_EQ(bytes_of(h.above), bytes_of(off.above));
    // off: the vehicle below holds its altitude as if alone
    EXPECT_NEAR(off.below.position_W_m.z(), 1.0, 1e-9);
  }
}

TEST(AeroWorld, EffectsOffLeaveTheWorldBitIdentical) {
  // the defaults (every effect off) against a world whose switched-off effects have wild
  // parameters: same bytes (with wind, vehicles stacked where downwash would act and one near the
  // ground); and each effect switched on does change the run. (Against the world before the
  // effects existed: every scenario's trajectory hash is unchanged, docs/benchmarks.md.)
  auto run = [](const WorldParams& wp) {
    World world(wp);
    WindParams wind{0.003, 0.4};
    world.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(0, 0, 0.05), 0.0, wind);
    world.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(0, 0, 0.6), 0.3, wind);
    world.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(0.1, 0, 1.2), 0, wind);
    Setpoint sp;
    sp.position_W_m = Eigen::Vector3d(1.0, 0.0, 0.6);
    world.set_setpoint(1, sp);
    world.step(2000);
    std::vector<unsigned char> b;
    for (const auto& s : world.states()) {
      const auto x = bytes_of(s);
      b.insert(b.end(), x.begin(), x.end());
    }
    return b;
  };
  WorldParams defaults{1.0 / 400.0, 9.81, 5};
  WorldParams off = defaults;
  off.downwash.coeff_1_N = 1e6;  // parameters of a switched-off effect change nothing
  off.ground_effect.min_height_over_radius = 3.0;
  EXPECT_EQ(run(defaults), run(off));
  WorldParams on = defaults;
  on.downwash.enabled = true;
  EXPECT_NE(run(defaults), run(on));
  on = defaults;
  on.ground_effect.enabled = true;
  EXPECT_NE(run(defaults), run(on));
}

TEST(AeroWorld, GroundEffectLiftsALowHoverByThePredictedAmount) {
  // hovering with the hubs z above the ground, the thrust is factor(z) times the command; the
  // balance m (g + k_p (z_sp - z)) factor(z) = m g gives z - z_sp = (g / k_p)(1 - 1 / factor(z))
  const QuadrotorParams q;
  const AutopilotParams ap;
  const double g = 9.81, k_p = ap.k_p_per_s2(2), z_sp = 0.05;
  WorldParams wp;
  wp.ground_effect.enabled = true;
  const double d = bisect(
      [&](double d) {
        return d -
               g / k_p *
                   (1.0 - 1.0 / ground_effect_factor(wp.ground_effect, q.rotor_radius_m, z_sp + d));
      },
      0.0, 0.2);
  World world(wp);
  world.add_vehicle(q, ap, Eigen::Vector3d(0, 0, z_sp), 0.0);
  world.step(400 * 20);
  const double rise = world.state(0).position_W_m.z() - z_sp;
  std::printf("  rise %.6f m, predicted %.6f m\n", rise, d);
  EXPECT_GT(d, 0.01);
  EXPECT_NEAR(rise, d, 1e-4 * d);
}

TEST(AeroWorld, TurbulencePushesEachVehicleWithItsOwnSeededGusts) {
  auto run = [](std::uint64_t seed, bool on) {
    World world(WorldParams{1.0 / 400.0, 9.81, seed});
    WindParams wind;
    wind.turbulence.enabled = on;
    wind.turbulence.mean_wind_mps = 3.0;
    wind.turbulence.sigma_mps = Eigen::Vector3d(1.0, 1.0, 0.5);
    wind.turbulence.scale_length_m = Eigen::Vector3d(15.0, 15.0, 2.0);
    for (int i = 0; i < 2; ++i)
      world.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(2.0 * i, 0, 1), 0.0,
                        wind);
    world.step(4000);
    return std::make_pair(world.states(), world.turbulence_wind_W_mps(0));
  };
  const auto [a, wa] = run(3, true);
  const auto [b, wb] = run(3, true);
  const auto [c, wc] = run(4, true);
  const auto [off, woff] = run(3, false);
  for (int i = 0; i < 2; ++i) EXPECT_EQ(bytes_of(a[i]), bytes_of(b[i]));
  EXPECT_NE(bytes_of(a[0]), bytes_of(c[0]));
  EXPECT_NE(bytes_of(a[0]), bytes_of(a[1]));  // not the same gusts for both
  EXPECT_EQ(woff, Eigen::Vector3d::Zero());
  EXPECT_NE(wa, Eigen::Vector3d::Zero());
  // off: hovers in place; on: blown downwind by the mean wind's drag, about
  // c_x V / (m k_p) = 5.57e-3 * 3 / (0.027 * 4) = 0.155 m, give or take the gusts
  EXPECT_NEAR(off[0].position_W_m.x(), 0.0, 1e-12);
  EXPECT_GT(a[0].position_W_m.x(), 0.05);
}

}  // namespace
}  // namespace skein::sim
