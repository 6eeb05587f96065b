#include "sim/disturbance.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/errors.h"

namespace skein::sim {
namespace {

[[noreturn]] void fail(const std::string& what, double value, const std::string& why) {
  throw_invalid_value(what, value, why);
}

// Uniform in [0, 1) from the top 53 bits: the same sequence with every standard library
// (std::uniform_real_distribution is implementation-defined).
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Uniform in [-b, b); exactly 0 when b == 0 (the draw is still taken, to keep streams aligned).
double uniform_symmetric(std::mt19937_64& rng, double b) {
  return b * (2.0 * uniform01(rng) - 1.0);
}

}  // namespace

void validate(const WindParams& p) {
  if (!std::isfinite(p.max_force_N) || p.max_force_N < 0.0) {
    fail("WindParams.max_force_N", p.max_force_N, "must be finite and >= 0");
  }
  if (!std::isfinite(p.correlation_time_s) || !(p.correlation_time_s > 0.0)) {
    fail("WindParams.correlation_time_s", p.correlation_time_s, "must be finite and positive");
  }
  validate(p.turbulence);
}

WindModel::WindModel(const WindParams& params, double step_s, std::uint64_t seed)
    : params_(params), rng_(seed) {
  validate(params_);
  if (!std::isfinite(step_s) || !(step_s > 0.0)) {
    fail("WindModel step_s", step_s, "must be finite and positive");
  }
  redraw_every_steps_ =
      std::max<std::int64_t>(1, std::llround(params_.correlation_time_s / step_s));
  blend_ = -std::expm1(-step_s / params_.correlation_time_s);  // 1 - exp(-dt / T_c), in (0, 1)
}

Eigen::Vector3d WindModel::step() {
  if (params_.max_force_N == 0.0) return force_W_N_;  // stays exactly zero
  if (steps_ % redraw_every_steps_ == 0) {
    for (int a = 0; a < 3; ++a) target_W_N_(a) = uniform_symmetric(rng_, params_.max_force_N);
  }
  ++steps_;
  // convex combination of two points of the box: stays in the box
  force_W_N_ += blend_ * (target_W_N_ - force_W_N_);
  for (int a = 0; a < 3; ++a) {
    // guard against the last ulp of rounding
    force_W_N_(a) = std::clamp(force_W_N_(a), -params_.max_force_N, params_.max_force_N);
  }
  return force_W_N_;
}

Eigen::Vector3d draw_bounded_kick(std::mt19937_64& rng, const Eigen::Vector3d& bound_m) {
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(bound_m(a)) || bound_m(a) < 0.0) {
      fail("draw_bounded_kick bound_m(" + std::to_string(a) + ")", bound_m(a),
           "must be finite and >= 0");
    }
  }
  Eigen::Vector3d w;
  for (int a = 0; a < 3; ++a) w(a) = uniform_symmetric(rng, bound_m(a));
  return w;
}

}  // namespace skein::sim
