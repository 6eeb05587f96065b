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

}  // namespace skein::controller
