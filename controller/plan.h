// A vehicle's broadcast plan: the predicted states and inputs of its latest MPC solve on its own
// time grid, plus what it does beyond the horizon (controller.md §3, §8). Neighbours re-sample it
// on their own grids (wingman cost (15), avoidance (13)/(28), connectivity (14)/(29)).
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <vector>

namespace skein::controller {

struct Plan {
  int vehicle = -1;                  // index into the controller's vehicle list
  int64_t start_tick = 0;            // tick at which x[0] was measured and u[0] first applied
  double tick_s = 0.1;               // tick length τ, s (so absolute times are exact multiples)
  std::vector<int64_t> t_ticks;      // N+1 grid times, ticks after start_tick (t_ticks[0] = 0)
  std::vector<Eigen::VectorXd> x;    // N+1 predicted states [p; v] or [p; v; a] (the vehicle
                                     // model's state_size(); positions first, then velocities)
  std::vector<Eigen::VectorXd> u;    // N inputs (commanded positions, d), u[t] held on [t, t+1)
  Eigen::VectorXd terminal_point_m;  // p_e: where the terminal law drives the vehicle (d)
  // Terminal law beyond the horizon as a closed loop at a fixed step: x⁺ = A_cl x + c_cl every
  // terminal_step_ticks ticks (u = K(x − x_e) + u_e folded in, (19)); empty A_cl means "hold
  // terminal_point_m" is not modelled and the terminal state is kept constant.
  Eigen::MatrixXd terminal_A_cl;
  Eigen::VectorXd terminal_c;
  int64_t terminal_step_ticks = 1;
  // The hover box (docs/robust_design.md §1.4-§1.5): with the hover terminal ingredient the
  // vehicle stays within terminal_point_m ± hold_box_m (∞-norm, actual position under W) from the
  // end of the horizon on, for ever. < 0: no box is promised (neighbours see the terminal law).
  double hold_box_m = -1.0;
  double cost = 0.0;           // the MPC objective of the solve that produced it
  bool from_fallback = false;  // true when this plan is the fallback after a failed solve

  bool empty() const { return x.empty(); }
  // d, from the inputs (the state's size depends on the model: 2d or 3d)
  int dims() const {
    if (!u.empty()) return static_cast<int>(u.front().size());
    return static_cast<int>(terminal_point_m.size());
  }
  int horizon() const { return static_cast<int>(u.size()); }
  int64_t end_tick() const { return start_tick + (t_ticks.empty() ? 0 : t_ticks.back()); }
};

// State [p; v] the plan predicts at absolute tick `tick` (may be fractional: ticks + offset).
// Before start_tick: x[0]. Between grid points: linear interpolation (the grid is at most a few
// ticks; documented in docs/mpc.md). Beyond the horizon: the terminal state propagated under the
// terminal law, interpolated between its steps. Never NaN for a non-empty, finite plan.
Eigen::VectorXd sample_state(const Plan& plan, double tick);
Eigen::VectorXd sample_position(const Plan& plan, double tick);

// The command the plan applies at absolute tick `tick`: u[t] on [t_t, t_{t+1}), the terminal point
// after the horizon (the fallback of controller.md §8).
Eigen::VectorXd command_at(const Plan& plan, int64_t tick);

// A neighbour's plan sampled on the union of its grid and another vehicle's grid (robust_design.md
// §1.5; the hole the recursive-feasibility test found with offset grids, σ = (1, 2)): at every
// own grid instant and every instant of the plan's own grid (and its horizon's end) inside the
// own horizon. own_step is the instant in own steps (k + fraction, 0..N); position and margin are
// the plan's linear interpolation between its grid points, and after its horizon its hover box
// (terminal_point_m, hold_box_m) when it promised one.
struct PlanSample {
  double own_step = 0.0;
  Eigen::VectorXd p_m;
  double margin_m = 0.0;
};
// own_times: the own grid, absolute ticks (N+1, increasing). margins: the plan's robust ∞ position
// margin per grid point (empty = zeros).
std::vector<PlanSample> union_samples(const Plan& plan, const std::vector<double>& own_times,
                                      const std::vector<double>& margins);

// A plan for a vehicle that has not solved yet (or whose solve failed with no previous plan):
// it commands its current position p0 = x0's first `dims` entries; the predicted positions are p0
// at every time, at rest from the second grid point on.
Plan hold_plan(int vehicle, int64_t tick, double tick_s, const Eigen::VectorXd& x0, int dims);

}  // namespace skein::controller
