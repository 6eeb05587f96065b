// The vehicle as the MPC sees it (paper Sec. 3.1, eq. (1)-(6); controller.md §2).
//
// Per axis the autopilot's outer loop is modelled as
//   p' = v,   v' = k_p (u - p) - k_d v,
// with u the commanded position (the autopilot setpoint). The state is ordered
// x = [p_1 .. p_d, v_1 .. v_d] (all positions, then all velocities), u in R^d.
// With a lag (lag_s > 0, docs/robust_design.md §9.2) the real acceleration a follows the commanded
// one through a first-order lag, and the state gains a third block:
//   p' = v,   v' = a,   a' = (k_p (u - p) - k_d v - a) / lag_s,   x = [p; v; a].
// Every size, selector and rest state of the controller goes through AutopilotModel (state_size,
// position_of, velocity_of, rest_state): nothing else may assume 2d states.
// Discretisation is exact under a zero-order hold on u.
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace skein::controller {

// Continuous-time autopilot model (per axis identical). Units: k_p in 1/s^2, k_d in 1/s.
struct AutopilotModel {
  double kp_per_s2 = 4.0;
  double kd_per_s = 3.0;
  int dims = 2;  // d, number of position axes (1..3; the project flies 2 or 3)
  // time constant of the real acceleration behind the commanded one, s (attitude loop and motors;
  // robust_design.md §9.2). 0 = no lag state: x = [p; v], the paper's model. (Last, so that
  // {kp, kd, dims} initialisers keep their meaning.)
  double lag_s = 0.0;
  // The tube's feedback between updates (robust_design.md §9.3): at every tick of length
  // feedback_tick_s the setpoint is u = r + K (x − [r; 0; 0]), K = [feedback_p, feedback_v,
  // feedback_a] on every axis (feedback_a with the lag state only), r the plan's reference held
  // over its step. All zero: the hold law u = r. With a feedback, the model below is the closed
  // loop: what the MPC plans is r, and its prediction is exactly what the vehicle flies.
  double feedback_p = 0.0, feedback_v = 0.0, feedback_a = 0.0;
  double feedback_tick_s = 0.0;

  bool has_lag() const { return lag_s > 0.0; }
  bool has_feedback() const { return feedback_p != 0.0 || feedback_v != 0.0 || feedback_a != 0.0; }
  int state_blocks() const { return has_lag() ? 3 : 2; }
  int state_size() const { return state_blocks() * dims; }
};

// Views of a state x of `model` (x.size() == model.state_size()).
inline Eigen::VectorXd position_of(const AutopilotModel& model, const Eigen::VectorXd& x) {
  return x.head(model.dims);
}
inline Eigen::VectorXd velocity_of(const AutopilotModel& model, const Eigen::VectorXd& x) {
  return x.segment(model.dims, model.dims);
}
// At rest at p: [p; 0] or [p; 0; 0] (the equilibrium of "hold u = p").
Eigen::VectorXd rest_state(const AutopilotModel& model, const Eigen::VectorXd& p);
// The state of `model` from a measured position, velocity and (with a lag) acceleration.
Eigen::VectorXd make_state(const AutopilotModel& model, const Eigen::VectorXd& p,
                           const Eigen::VectorXd& v, const Eigen::VectorXd& a);
// The setpoint the vehicle flies at a tick with reference r and measured state x:
// u = r + K (x − rest_state(r)) (= r without a feedback).
Eigen::VectorXd setpoint_of(const AutopilotModel& model, const Eigen::VectorXd& r,
                            const Eigen::VectorXd& x);
// The open loop over one tick of the feedback and its closed loop: Φ = A_τ + B_τ K (the error
// map of a tick), Γ = B_τ (I − K_p) (the reference's input). Throws without a feedback tick.
struct TickLoop {
  Eigen::MatrixXd Phi, Gamma;
};
TickLoop tick_loop(const AutopilotModel& model);
// Row selecting position axis `axis` / velocity axis `axis` of a state (size state_size()).
Eigen::RowVectorXd position_row(const AutopilotModel& model, int axis);
Eigen::RowVectorXd velocity_row(const AutopilotModel& model, int axis);

// Continuous-time matrices x' = Ac x + Bc u of the model above.
struct ContinuousModel {
  Eigen::MatrixXd Ac, Bc;
};
ContinuousModel continuous_model(const AutopilotModel& model);

// Discrete-time model x+ = A x + B u over one step of length step_s.
struct LinearModel {
  Eigen::MatrixXd A, B;
  double step_s = 0.0;
};

// Exact ZOH discretisation: expm([[Ac, Bc], [0, 0]] * step_s) = [[A, B], [0, I]]. With a
// feedback (has_feedback()) the closed loop over step_s / feedback_tick_s ticks, the reference
// held: A = Φ^g, B = Σ_{i<g} Φ^i Γ (step_s must be a whole number of ticks).
// step_s = 0 gives A = I, B = 0. Throws std::invalid_argument for step_s < 0 or non-finite,
// kp_per_s2 <= 0, kd_per_s < 0, dims outside 1..3.
LinearModel discretize(const AutopilotModel& model, double step_s);

// One model per step length (a vehicle's periodic prediction model when its updates are unevenly
// spaced). Every step must be > 0.
std::vector<LinearModel> discretize_steps(const AutopilotModel& model,
                                          const std::vector<double>& steps_s);

// Condensed prediction over a horizon of N = steps.size() (possibly unequal) steps:
//   X = Phi x0 + Gamma U,  X = [x_1; ...; x_N],  U = [u_0; ...; u_{N-1}].
// Phi is (N n) x n, Gamma is (N n) x (N m), block-lower-triangular.
struct Condensed {
  Eigen::MatrixXd Phi, Gamma;
};
// Throws for an empty horizon, inconsistent dimensions, or a step_s <= 0.
Condensed condense(const std::vector<LinearModel>& steps);

// The paper's separation and communication distances, (13)/(28) and (14)/(29) (∞-norm, Sec. 6),
// and the polygon inscribed in the spatial horizon (27): written once, the defaults of
// ControllerConfig and of a VehicleMpcInput built by hand.
struct AvoidanceDefaults {
  static constexpr double d_safe_m = 0.5;
  static constexpr double d_com_m = 10.0;
  static constexpr int popup_polygon_sides = 8;
};

// Constraints (5)-(6) and the workspace box (26).
struct VehicleLimits {
  double v_max_mps = 5.0;  // |v_a| <= v_max per axis (paper Sec. 6)
  // |k_p (u_a - p_a) - k_d v_a| <= a_max per axis. The paper gives no number; 10 m/s^2 is about
  // a 45 degree tilt. +infinity drops these rows (needed for Case 3's w_bar = 1 m, see docs).
  double a_max_mps2 = 10.0;
  Eigen::VectorXd workspace_lo_m, workspace_hi_m;  // size d; empty = no workspace rows
};

// Stage constraints over (x, u):  Gx x + Gu u <= h, one row per (kind, axis, sign), in this order:
//   velocity  +v_a <= v_max, -v_a <= v_max                     (a = 0..d-1, 2d rows)
//   accel     +(k_p(u_a-p_a) - k_d v_a) <= a_max, -(...) <= a_max  (2d rows, if a_max finite):
//             the commanded acceleration; with a lag the real one is a first-order filter of it
//             and stays within the same bound (robust_design.md §9.2)
//   workspace +p_a <= hi_a, -p_a <= -lo_a                      (2d rows, if a workspace is given)
// The acceleration is the one at the sample instant (start of the step), as the paper's (6).
struct StageConstraints {
  Eigen::MatrixXd Gx, Gu;
  Eigen::VectorXd h;
  int velocity_rows = 0, acceleration_rows = 0, workspace_rows = 0, inner_acceleration_rows = 0;
};
// Throws for v_max <= 0, a_max <= 0 or NaN, workspace of wrong size or lo >= hi.
// With a feedback the setpoint moves at every tick: the acceleration rows then hold at the
// update instant through the feedback (the rows on (x, r)), and — when step_s spans g > 1 ticks —
// at each inner tick too, as rows on (x, r) at the step's start (`inner_acceleration_rows`, after
// the workspace rows).
StageConstraints stage_constraints(const AutopilotModel& model, const VehicleLimits& limits,
                                   double step_s = 0.0);

// Only the rows that do not involve u (velocity and workspace), as a state polytope, for x_N.
struct StateRows {
  Eigen::MatrixXd G;
  Eigen::VectorXd h;
};
StateRows state_only_rows(const StageConstraints& c);

}  // namespace skein::controller
