// Disturbances: a bounded random wind force per vehicle, and bounded random position kicks
// (the paper's Case 3 injects ||w||_inf < 1 m into the x, y position, Sec. 6 / Remark 4).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>

#include "sim/aero.h"

namespace skein::sim {

struct WindParams {
  // Per world axis bound: |F_a| <= max_force_N for every axis a, at every step. 0 disables wind.
  double max_force_N = 0.0;
  // Time between redraws of the random target force, and the time constant with which the
  // force follows it.
  double correlation_time_s = 1.0;
  // Dryden turbulence and its mean wind (sim/aero.h), felt through the vehicle's linear drag;
  // off by default. Its gusts come from their own seeded stream (World: from (seed, i)).
  TurbulenceParams turbulence{};
};

// Throws std::invalid_argument naming the field: max_force_N < 0 or non-finite,
// correlation_time_s <= 0 or non-finite, invalid turbulence (when enabled).
void validate(const WindParams& params);

// Bounded, first-order-filtered random force in W. Every round(correlation_time_s / step_s) steps a
// new target is drawn uniformly from the box [-max_force, max_force]^3; the force follows it as
// F <- F + (1 - exp(-step_s / correlation_time_s)) (target - F), starting from F = 0. Each update
// is a convex combination of points in the box, so |F_a| <= max_force_N holds exactly.
// The state (force, target, step counter, RNG) is explicit and owned; copies evolve identically.
class WindModel {
 public:
  WindModel(const WindParams& params, double step_s, std::uint64_t seed);

  // Advances one physics step and returns the force to apply during it, N in W.
  Eigen::Vector3d step();
  const Eigen::Vector3d& force_W_N() const { return force_W_N_; }
  const WindParams& params() const { return params_; }

 private:
  WindParams params_;
  std::int64_t redraw_every_steps_;
  double blend_;
  std::int64_t steps_ = 0;
  Eigen::Vector3d force_W_N_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_W_N_ = Eigen::Vector3d::Zero();
  std::mt19937_64 rng_;
};

// A kick w with w_a uniform in [-bound_a, bound_a) per axis, so ||w||_inf <= max bound_a; axes
// with bound 0 get exactly 0. Throws std::invalid_argument if a bound is negative or non-finite.
Eigen::Vector3d draw_bounded_kick(std::mt19937_64& rng, const Eigen::Vector3d& bound_m);

}  // namespace skein::sim
