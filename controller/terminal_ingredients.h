// Everything one vehicle's MPC needs beyond the horizon, built in one call (bench target).
#pragma once

#include <Eigen/Dense>

#include "controller/invariant_set.h"
#include "controller/periodic_lq.h"
#include "controller/tightening.h"
#include "controller/vehicle_model.h"

namespace skein::controller {

struct VehicleTerminalProblem {
  AutopilotModel model;
  VehicleLimits limits;
  std::vector<double> prediction_steps_s{0.3};  // one per update gap (periodic if several)
  Eigen::MatrixXd Q;               // 2d x 2d (empty = identity on positions, 0 on velocities)
  Eigen::MatrixXd R;               // d x d (empty = 0.1 I)
  Eigen::VectorXd target_m;        // equilibrium position, size d
  BoxDisturbance disturbance;      // D with 0 columns = nominal
  double model_uncertainty = 0.0;  // epsilon, folded into W over the workspace bounds
  int horizon = 3;
  // the candidate feedback of the tightening (22): the LQ gain of `cost`, or zero (the hold law)
  TighteningFeedback tightening_feedback = TighteningFeedback::lq;
  InvariantSetSettings set_settings;
};

struct VehicleTerminalIngredients {
  std::vector<LinearModel> models;
  StageConstraints constraints;
  TerminalCost cost;                // F(x) = (x - x_e)' P (x - x_e) per phase
  BoxDisturbance disturbance;       // after folding the model uncertainty
  TighteningResult tightening;      // steps 0..N, with problem.tightening_feedback
  InvariantSetResult terminal_set;  // robust MPI set about x_e (phase 0 gain)
  UncertaintyCheck uncertainty;     // phase 0 model and gain
};

VehicleTerminalIngredients build_vehicle_terminal(const VehicleTerminalProblem& problem);

// The hover terminal ingredient (docs/robust_design.md §1.4): S = the maximal (robust) invariant
// set of the hold law u = c (K = 0) in dx = x − [c; 0] for the step model `step`, inside the
// velocity and acceleration rows of `limits` (its workspace is ignored) and |dp_a| ≤ b, with the
// disturbance W entering after `horizon` steps (terminal_set()). terminal_set() tightens every
// row, the b rows too, by the step-N margin and the error accumulated after it, so b bounds the
// *actual* deviation from c for ever: the box c ± b is what obstacles, the workspace and the
// neighbours' boxes must clear. If min_box_m > 0 and the set is non-empty there, b = min_box_m;
// else (min_box_m = 0 included) the smallest b with a set is found by doubling and bisection (to
// 1 mm, up to 64 m) and b = b_min + 0.1 m, which gives S a velocity extent short horizons can
// reach (§2.4). With W = {0} b_min is ~0, so b ≈ 0.1 m.
struct HoverTerminal {
  bool exists = false;     // false: no set up to a 64 m box (W too large for these limits)
  Polyhedron set;          // S, rows over dx (2d)
  double box_m = 0.0;      // b
  double box_min_m = 0.0;  // the bisection's b_min (0 when min_box_m already worked)
};
HoverTerminal hover_terminal(const AutopilotModel& model, const LinearModel& step,
                             const VehicleLimits& limits, const BoxDisturbance& W, int horizon,
                             double min_box_m);

}  // namespace skein::controller
