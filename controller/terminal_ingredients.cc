#include "controller/terminal_ingredients.h"

#include <sstream>
#include <stdexcept>

namespace skein::controller {

VehicleTerminalIngredients build_vehicle_terminal(const VehicleTerminalProblem& p) {
  const int d = p.model.dims;
  VehicleTerminalIngredients out;
  out.models = discretize_steps(p.model, p.prediction_steps_s);
  out.constraints = stage_constraints(p.model, p.limits);
  Eigen::MatrixXd Q = p.Q, R = p.R;
  if (Q.size() == 0) {
    Q = Eigen::MatrixXd::Zero(2 * d, 2 * d);
    Q.topLeftCorner(d, d).setIdentity();
  }
  if (R.size() == 0) R = 0.1 * Eigen::MatrixXd::Identity(d, d);
  if (p.target_m.size() != d) {
    std::ostringstream os;
    os << "target_m.size() = " << p.target_m.size() << ": must equal dims = " << d;
    throw std::invalid_argument(os.str());
  }
  out.cost = terminal_cost(out.models, Q, R, p.target_m);
  BoxDisturbance W = p.disturbance;
  if (W.D.size() == 0 && W.w_bar.size() == 0) {
    W.D = Eigen::MatrixXd::Zero(2 * d, 0);
    W.w_bar = Eigen::VectorXd::Zero(0);
  }
  if (p.model_uncertainty > 0.0)
    W = fold_model_uncertainty(W, out.models[0].A, p.model_uncertainty,
                               state_bound(p.model, p.limits));
  out.disturbance = W;
  if (p.tightening_feedback == TighteningFeedback::lq) {
    out.tightening = tighten_periodic(out.models, out.cost.K, W, out.constraints, p.horizon);
  } else {
    const std::vector<Eigen::MatrixXd> zero(out.models.size(), Eigen::MatrixXd::Zero(d, 2 * d));
    out.tightening = tighten_periodic(out.models, zero, W, out.constraints, p.horizon);
  }
  // the terminal set uses the phase-0 model and gain (exact when the vehicle's updates are evenly
  // spaced, L = 1; see docs/controller_math.md for uneven sequences)
  out.terminal_set = terminal_set(out.models[0], out.cost.K[0], out.constraints, out.cost.x_e,
                                  out.cost.u_e, W, p.horizon, p.set_settings);
  if (p.model_uncertainty > 0.0)
    out.uncertainty = check_uncertain_closed_loop(out.models[0].A, out.models[0].B, out.cost.K[0],
                                                  p.model_uncertainty);
  else
    out.uncertainty =
        check_uncertain_closed_loop(out.models[0].A, out.models[0].B, out.cost.K[0], 0.0);
  return out;
}

}  // namespace skein::controller
