// Robust constraint tightening (paper Remark 4, eq. (21)-(22); controller.md §6).
//
// Disturbed model x+ = (A + dA) x + B u + D w, w in W = {|w_l| <= w_bar_l}. With the candidate
// feedback u = v + K e the prediction error after t steps lies in
//   R_t = (+)_{s<t} Phi^s D W,   Phi = A + B K,
// and a row a'x + c'u <= b at step t is tightened to  a'x + c'u <= b - m_t,
//   m_t = sum_{s<t} h_W(D' (Phi^s)' (a + K'c)),   h_W(y) = sum_l w_bar_l |y_l|.
// (The error in u is K e, so an input row acts on the error through a + K'c.)
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "controller/vehicle_model.h"

namespace skein::controller {

// The candidate error feedback K in the tightening (22).
enum class TighteningFeedback {
  hold,  // K = 0: the autopilot's own loop; with the hold terminal set this keeps the candidate
         // inside the hold set by construction, at larger position margins (docs/mpc.md §3)
  lq,    // the periodic LQ gain (controller.md §6)
};
const char* to_string(TighteningFeedback feedback);

// Box disturbance through D: x+ = ... + D w, |w_l| <= w_bar_l. w_bar >= 0.
struct BoxDisturbance {
  Eigen::MatrixXd D;      // n x q
  Eigen::VectorXd w_bar;  // q
};
// D injecting into every position axis (x = [p; v], or [p; v; a] with state_blocks = 3),
// |w| <= w_bar_m per axis (Case 3).
BoxDisturbance position_disturbance(int dims, double w_bar_m, int state_blocks = 2);

// W with a velocity part (docs/robust_design.md §1.1), per axis:
//   kicks: a position kick |w| ≤ w_bar_m may land 0..kick_lag_ticks ticks before an update; it
//     then reaches the update as e^{A_c·l·τ}[w; 0] (the hold law carries it on). lag 0 is the
//     position-only W; lag 1 gives the parallelogram hull of ±[w; 0] and ±e^{A_c τ}[w; 0]
//     exactly (generators (v0 ± v1)/2); more lags give the chain zonotope with generators
//     (v_0 + v_L)/2 and (v_l − v_{l−1})/2, which contains their hull and has the hull's support
//     in every direction along which the lags' responses are unimodal (robust_design.md §9.7);
//   residual: the identified one-step model residual (skein identify), a box |e_p| ≤ r_p,
//     |e_v| ≤ r_v (and with the lag state |e_a| ≤ r_a) on every axis (zero: no columns).
// With the lag state (model.lag_s > 0) the columns have a third block per axis (the kick's
// response of a; robust_design.md §9.2).
// Throws std::invalid_argument naming the argument for negative, non-finite or out-of-range
// values (kick_lag_ticks 0..16, tick_s > 0).
BoxDisturbance kick_residual_disturbance(const AutopilotModel& model, double tick_s, double w_bar_m,
                                         int kick_lag_ticks, double residual_p_m,
                                         double residual_v_mps, double residual_a_mps2 = 0.0);

// The tube's acceleration rows at a step's inner ticks (stage_constraints with a step): a kick or
// residual can land inside the step, after the update that made the plan and before that tick,
// which the margins (W at the updates, propagated) do not see. W's support on the acceleration row
// at the tick's own state is reserved from their bound (robust_design.md §9.3). No inner rows: no
// change.
void reserve_inner_tick_disturbance(StageConstraints& c, const BoxDisturbance& W);

struct TighteningResult {
  std::vector<Eigen::VectorXd> margins;       // margins[t][row], t = 0..N (margins[0] = 0)
  std::vector<double> position_margin_inf_m;  // t = 0..N: inf-norm radius of R_t on position
  // error_maps[t][s], s < t <= N: the map from w_s to the error at step t,
  // Phi_{t-1} ... Phi_{s+1} D (= Phi^{t-1-s} D for a time-invariant model). n x q each.
  std::vector<std::vector<Eigen::MatrixXd>> error_maps;
  Eigen::VectorXd w_bar;
  int dims = 0;
  int state_size = 0;  // n (2 dims, or 3 dims with the lag state)
};

// Time-invariant model (one step length). horizon N >= 1. Throws std::invalid_argument for
// N < 1, step_s <= 0, a negative or non-finite w_bar entry, mismatched dimensions.
TighteningResult tighten(const LinearModel& model, const Eigen::MatrixXd& K,
                         const BoxDisturbance& W, const StageConstraints& constraints, int horizon);

// Periodic model: step t uses models[t % L] and gains[t % L] (a vehicle with uneven gaps).
// The error after t steps is sum_{s<t} Phi_{t-1} ... Phi_{s+1} D w_s.
TighteningResult tighten_periodic(const std::vector<LinearModel>& models,
                                  const std::vector<Eigen::MatrixXd>& gains,
                                  const BoxDisturbance& W, const StageConstraints& constraints,
                                  int horizon);

// Margin for an arbitrary state row a'x at step t (0..N) of a tightening result, e.g. an obstacle
// face: pass row_x = [a_p; 0]. Same formula as above.
double support_margin(const TighteningResult& tr, const Eigen::VectorXd& row_x, int step);
// Margin for a position row a_p'p at step t (size d).
double position_row_margin(const TighteningResult& tr, const Eigen::VectorXd& a_p, int step);

// Model uncertainty folded into W (conservative). We take the uncertainty set elementwise,
// |dA_ij| <= eps |A_ij|; it implies ||dA|| <= eps ||A|| in the induced 1- and inf-norms and in the
// Frobenius norm, i.e. it lies inside the paper's set (4). Over the state bounds |x_j| <= x_bar_j,
//   |(dA x)_i| <= eps sum_j |A_ij| x_bar_j,
// which enters as an extra disturbance through the identity: D' = [D, I], w_bar' = [w_bar; that].
// x_bar comes from the workspace box (max |lo|, |hi| per position axis) and v_max (velocities).
BoxDisturbance fold_model_uncertainty(const BoxDisturbance& W, const Eigen::MatrixXd& A,
                                      double epsilon, const Eigen::VectorXd& x_bar);
// x_bar for the autopilot model from the limits (needs a workspace).
Eigen::VectorXd state_bound(const AutopilotModel& model, const VehicleLimits& limits);

// Schur check of A + dA + B K over the vertices of the elementwise set above (2^nnz(A) vertices,
// nnz counted on |A_ij| > 0). The spectral radius is not convex in dA, so this is the paper's
// check (Remark 4), a necessary condition, not a proof for the interior or time-varying dA.
struct UncertaintyCheck {
  double nominal_spectral_radius = 0.0;  // of A + B K
  double worst_spectral_radius = 0.0;    // max over vertices
  Eigen::MatrixXd worst_delta_A;
  long vertices_checked = 0;
  bool schur_nominal = false;
  bool schur_all_vertices = false;
};
// Throws for epsilon < 0 or non-finite, or more than max_uncertain_entries nonzeros in A.
UncertaintyCheck check_uncertain_closed_loop(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                             const Eigen::MatrixXd& K, double epsilon,
                                             int max_uncertain_entries = 20);

}  // namespace skein::controller
