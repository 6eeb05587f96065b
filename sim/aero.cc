#include "sim/aero.h"

#include <Eigen/Cholesky>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "sim/errors.h"

namespace skein::sim {
namespace {

[[noreturn]] void fail(const std::string& what, double value, const std::string& why) {
  throw_invalid_value(what, value, why);
}

bool finite_positive(double x) { return std::isfinite(x) && x > 0.0; }

constexpr double kFoot_m = 0.3048;

}  // namespace

// --- downwash -------------------------------------------------------------------------------

void validate(const DownwashParams& p) {
  if (!std::isfinite(p.coeff_1_N) || p.coeff_1_N < 0.0)
    fail("DownwashParams.coeff_1_N", p.coeff_1_N, "must be finite and >= 0");
  if (!std::isfinite(p.coeff_2)) fail("DownwashParams.coeff_2", p.coeff_2, "must be finite");
  if (!std::isfinite(p.coeff_3_m)) fail("DownwashParams.coeff_3_m", p.coeff_3_m, "must be finite");
  if (!finite_positive(p.min_vertical_m))
    fail("DownwashParams.min_vertical_m", p.min_vertical_m, "must be finite and positive");
  if (!finite_positive(p.max_horizontal_m))
    fail("DownwashParams.max_horizontal_m", p.max_horizontal_m, "must be finite and positive");
}

double downwash_force_z_N(const DownwashParams& p, double rotor_radius_above_m,
                          const Eigen::Vector3d& p_below_W_m, const Eigen::Vector3d& p_above_W_m) {
  const double dz_true = p_above_W_m.z() - p_below_W_m.z();
  if (!(dz_true > 0.0)) return 0.0;  // only a vehicle above blows down on this one
  const double dx = p_above_W_m.x() - p_below_W_m.x();
  const double dy = p_above_W_m.y() - p_below_W_m.y();
  const double r2 = dx * dx + dy * dy;
  if (!(r2 < p.max_horizontal_m * p.max_horizontal_m)) return 0.0;
  const double dz = std::max(dz_true, p.min_vertical_m);
  // gym-pybullet-drones BaseAviary._downwash: alpha = C1 (R / (4 dz))^2, beta = C2 dz + C3
  const double q = rotor_radius_above_m / (4.0 * dz);
  const double alpha = p.coeff_1_N * q * q;
  const double beta = p.coeff_2 * dz + p.coeff_3_m;
  const double beta2 = beta * beta;
  double gauss;
  if (beta2 > 0.0) {
    // exp(-e) underflows to exactly +0 for e > 745.2 (below half the smallest subnormal): skip
    // the call there (most far pairs), with the same result bit for bit
    const double e = 0.5 * r2 / beta2;
    gauss = e > 746.0 ? 0.0 : std::exp(-e);
  } else {
    gauss = r2 == 0.0 ? 1.0 : 0.0;  // the pointwise limit as beta -> 0
  }
  return -alpha * gauss;
}

// --- ground effect --------------------------------------------------------------------------

void validate(const GroundEffectParams& p) {
  if (!std::isfinite(p.min_height_over_radius) || !(p.min_height_over_radius > 0.25))
    fail("GroundEffectParams.min_height_over_radius", p.min_height_over_radius,
         "must be finite and > 0.25 (the Cheeseman-Bennett factor diverges at z = R/4)");
  if (!std::isfinite(p.ground_z_m))
    fail("GroundEffectParams.ground_z_m", p.ground_z_m, "must be finite");
}

double ground_effect_factor(const GroundEffectParams& p, double rotor_radius_m, double height_m) {
  // Cheeseman & Bennett (1955): T_IGE / T_OGE = 1 / (1 - (R / (4 z))^2), z floored
  const double z = std::max(height_m, p.min_height_over_radius * rotor_radius_m);
  const double q = rotor_radius_m / (4.0 * z);
  return 1.0 / (1.0 - q * q);
}

// --- Dryden turbulence ----------------------------------------------------------------------

void validate(const TurbulenceParams& p) {
  if (!p.enabled) return;
  if (!finite_positive(p.mean_wind_mps))
    fail("TurbulenceParams.mean_wind_mps", p.mean_wind_mps,
         "must be finite and positive (the mean wind carries the frozen turbulence)");
  if (!std::isfinite(p.direction_rad))
    fail("TurbulenceParams.direction_rad", p.direction_rad, "must be finite");
  const char* axis[] = {"u", "v", "w"};
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(p.sigma_mps(a)) || p.sigma_mps(a) < 0.0)
      fail(std::string("TurbulenceParams.sigma_mps.") + axis[a], p.sigma_mps(a),
           "must be finite and >= 0");
    if (!finite_positive(p.scale_length_m(a)))
      fail(std::string("TurbulenceParams.scale_length_m.") + axis[a], p.scale_length_m(a),
           "must be finite and positive");
  }
}

TurbulenceParams dryden_low_altitude(double wind_at_6m_mps, double altitude_m) {
  if (!std::isfinite(wind_at_6m_mps) || wind_at_6m_mps < 0.0)
    fail("dryden_low_altitude wind_at_6m_mps", wind_at_6m_mps, "must be finite and >= 0");
  if (!std::isfinite(altitude_m) || !(altitude_m > 0.0) || altitude_m > 1000.0 * kFoot_m)
    fail("dryden_low_altitude altitude_m", altitude_m,
         "must lie in (0, 304.8] m (MIL-F-8785C's low-altitude model: below 1000 ft)");
  // MIL-F-8785C 3.7.2.3, in feet
  const double h_ft = altitude_m / kFoot_m;
  const double k = 0.177 + 0.000823 * h_ft;
  const double L_uv_ft = h_ft / std::pow(k, 1.2);
  const double sigma_w = 0.1 * wind_at_6m_mps;  // the ratio is unit-free: m/s in, m/s out
  const double sigma_uv = sigma_w / std::pow(k, 0.4);
  TurbulenceParams t;
  t.sigma_mps = Eigen::Vector3d(sigma_uv, sigma_uv, sigma_w);
  t.scale_length_m = Eigen::Vector3d(L_uv_ft, L_uv_ft, h_ft) * kFoot_m;
  return t;
}

DrydenSecondOrderFilter dryden_second_order_filter(double sigma, double L, double V, double h) {
  const double p = V / L;
  DrydenSecondOrderFilter f;
  f.P << 1.0 / (4.0 * p * p * p), 0.0, 0.0, 1.0 / (4.0 * p);
  f.c << sigma * std::pow(p, 1.5), sigma * std::sqrt(3.0) * std::sqrt(p);
  Eigen::Matrix2d N;  // A + p I, nilpotent: (A + pI)^2 = 0 (char. polynomial (s + p)^2)
  N << p, 1.0, -p * p, -p;
  f.Phi = std::exp(-p * h) * (Eigen::Matrix2d::Identity() + N * h);
  // Q = int_0^h e^{-2ps} g(s) g(s)^T ds with e^{As} B = e^{-ps} g(s), g(s) = (s, 1 - p s):
  // composite 5-point Gauss-Legendre, 8 panels (the integrand is a polynomial times an
  // exponential; ~1e-16 relative at the steps and scales used)
  static constexpr std::array<double, 5> x = {0.0, -0.5384693101056831, 0.5384693101056831,
                                              -0.9061798459386640, 0.9061798459386640};
  static constexpr std::array<double, 5> w = {0.5688888888888889, 0.4786286704993665,
                                              0.4786286704993665, 0.2369268850561891,
                                              0.2369268850561891};
  constexpr int panels = 8;
  f.Q.setZero();
  const double half = 0.5 * h / panels;
  for (int k = 0; k < panels; ++k) {
    const double mid = (2 * k + 1) * half;
    for (std::size_t j = 0; j < x.size(); ++j) {
      const double s = mid + half * x[j];
      const Eigen::Vector2d g(s, 1.0 - p * s);
      f.Q += (w[j] * half * std::exp(-2.0 * p * s)) * (g * g.transpose());
    }
  }
  return f;
}

DrydenTurbulence::DrydenTurbulence(const TurbulenceParams& params, double step_s,
                                   std::uint64_t seed)
    : params_(params), rng_(seed) {
  TurbulenceParams checked = params_;
  checked.enabled = true;
  validate(checked);
  if (!finite_positive(step_s))
    fail("DrydenTurbulence step_s", step_s, "must be finite and positive");
  const double V = params_.mean_wind_mps;
  e_u_W_ = Eigen::Vector3d(std::cos(params_.direction_rad), std::sin(params_.direction_rad), 0.0);
  e_v_W_ = Eigen::Vector3d(-e_u_W_.y(), e_u_W_.x(), 0.0);
  // u: first-order Gauss-Markov, exact: u' = a u + sigma sqrt(1 - a^2) n, a = exp(-V h / L_u)
  a_u_ = std::exp(-V * step_s / params_.scale_length_m(0));
  b_u_ =
      params_.sigma_mps(0) * std::sqrt(-std::expm1(-2.0 * V * step_s / params_.scale_length_m(0)));
  auto second = [&](int axis) {
    const DrydenSecondOrderFilter f = dryden_second_order_filter(
        params_.sigma_mps(axis), params_.scale_length_m(axis), V, step_s);
    Second s;
    s.Phi = f.Phi;
    s.G = f.Q.llt().matrixL();
    s.c = f.c;
    s.x = Eigen::Vector2d(std::sqrt(f.P(0, 0)) * normal(), std::sqrt(f.P(1, 1)) * normal());
    return s;
  };
  // stationary start: every state drawn from its stationary distribution
  gust_uvw_mps_(0) = params_.sigma_mps(0) * normal();
  v_ = second(1);
  w_ = second(2);
  gust_uvw_mps_(1) = v_.c * v_.x;
  gust_uvw_mps_(2) = w_.c * w_.x;
}

double DrydenTurbulence::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Box-Muller from two uniforms of the top 53 bits; 1 - u lies in (0, 1], so the log is finite
  const double u1 = 1.0 - static_cast<double>(rng_() >> 11) * 0x1.0p-53;
  const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double t = 2.0 * std::numbers::pi * u2;
  spare_ = r * std::sin(t);
  has_spare_ = true;
  return r * std::cos(t);
}

const Eigen::Vector3d& DrydenTurbulence::step() {
  gust_uvw_mps_(0) = a_u_ * gust_uvw_mps_(0) + b_u_ * normal();
  for (Second* s : {&v_, &w_}) {
    const Eigen::Vector2d n(normal(), normal());
    s->x = s->Phi * s->x + s->G * n;
  }
  gust_uvw_mps_(1) = v_.c * v_.x;
  gust_uvw_mps_(2) = w_.c * w_.x;
  return gust_uvw_mps_;
}

Eigen::Vector3d DrydenTurbulence::wind_W_mps() const {
  return (params_.mean_wind_mps + gust_uvw_mps_(0)) * e_u_W_ + gust_uvw_mps_(1) * e_v_W_ +
         Eigen::Vector3d(0.0, 0.0, gust_uvw_mps_(2));
}

}  // namespace skein::sim
