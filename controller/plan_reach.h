// How far a vehicle's plans can get from its state at a grid instant (docs/robust_design.md §8.8):
// the relevance test of the commit protocol. Everything here is known before the flight — the
// plan's step model, its acceleration row, its error set R_N and its box — except the state the
// bound starts from.
#pragma once

#include <array>
#include <vector>

#include "controller/tightening.h"
#include "controller/vehicle_model.h"

namespace skein::controller {

// Per axis (every axis has the same model). The nominal grid state relative to the step's
// reference, x̃ = x − [r; 0; 0], is fixed by (α, v, a): α the commanded acceleration the row (6)
// bounds, v the velocity, a the lag's acceleration (0 without the lag state). One step then moves
// the position by chord·(α, v, a) at most and gives |v⁺| ≤ dv·(…), |a⁺| ≤ da·(…) (absolute
// values of the exact step model's coefficients; elementwise largest over the phases of an
// uneven period).
struct PlanReach {
  bool valid = false;  // false: no bound (no acceleration rows, or a model that is not
                       // translation-invariant); every use must then count the vehicle relevant
  int steps = 0;       // N
  double v_max_mps = 0.0, a_max_mps2 = 0.0;
  std::array<double, 3> chord{}, dv{}, da{};
  double error_p_m = 0.0;  // supports of R_N: position, velocity, lag acceleration
  double error_v_mps = 0.0;
  double error_a_mps2 = 0.0;
  double margin_m = 0.0;  // m_N, the largest position margin inside the horizon
  double box_m = 0.0;     // b (0: no box)
};

// The bound for one vehicle's ingredients: its step models (one per phase), its stage rows (the
// first acceleration row is used), its tightening (error maps up to step N) and its box b.
PlanReach plan_reach(const AutopilotModel& model, const std::vector<LinearModel>& steps,
                     const StageConstraints& rows, const TighteningResult& tightening, double box_m,
                     const VehicleLimits& limits, int horizon);

// The elementwise larger of two bounds (a vehicle whose plans come from several ingredients);
// an invalid one makes the result invalid, an empty one (steps 0, valid false from the start) is
// the identity.
PlanReach widest(const PlanReach& a, const PlanReach& b);

// D(V₀, A₀): how far, per axis, a plan's nominal point can get from its position at a grid
// instant over the N steps after it, given |v̄| ≤ v0 and |ā| ≤ a0 there (§8.8). +inf if invalid.
double travel_bound(const PlanReach& r, double v0_mps, double a0_mps2);

// ρ: every point of the plan's region (nominal ± margin, then its box) is within this of the
// vehicle's measured position at the grid instant, per axis. `v`, `a`: the measured velocity and
// (lag state) acceleration there, ∞-norm; `from_measurement`: the plan starts at that measurement
// (a plan about to be made: no error term). A negative v (unknown) uses the speed bound alone
// (V₀ = v_max + e_v, A₀ = a_max + e_a). +inf if invalid or the state is not finite.
double reach_radius(const PlanReach& r, double v_mps, double a_mps2, bool from_measurement);

}  // namespace skein::controller
