#include "controller/terminal_ingredients.h"

#include <cmath>
#include <exception>
#include <sstream>
#include <stdexcept>

namespace skein::controller {

VehicleTerminalIngredients build_vehicle_terminal(const VehicleTerminalProblem& p) {
  const int d = p.model.dims, nx = p.model.state_size();
  VehicleTerminalIngredients out;
  out.models = discretize_steps(p.model, p.prediction_steps_s);
  // the tube's rows at the inner ticks need one step length (robust_design.md §9.3, A10)
  double inner_step_s = 0.0;
  if (p.model.has_feedback()) {
    for (double s : p.prediction_steps_s)
      if (s != p.prediction_steps_s.front())
        throw std::invalid_argument(
            "the tube's feedback needs evenly spaced updates (every prediction step the same); "
            "this vehicle's steps differ");
    inner_step_s = p.prediction_steps_s.front();
  }
  out.constraints = stage_constraints(p.model, p.limits, inner_step_s);
  Eigen::MatrixXd Q = p.Q, R = p.R;
  if (Q.size() == 0) {
    Q = Eigen::MatrixXd::Zero(nx, nx);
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
    W.D = Eigen::MatrixXd::Zero(nx, 0);
    W.w_bar = Eigen::VectorXd::Zero(0);
  }
  if (p.model_uncertainty > 0.0)
    W = fold_model_uncertainty(W, out.models[0].A, p.model_uncertainty,
                               state_bound(p.model, p.limits));
  out.disturbance = W;
  reserve_inner_tick_disturbance(out.constraints, W);
  if (p.tightening_feedback == TighteningFeedback::lq) {
    out.tightening = tighten_periodic(out.models, out.cost.K, W, out.constraints, p.horizon);
  } else {
    const std::vector<Eigen::MatrixXd> zero(out.models.size(), Eigen::MatrixXd::Zero(d, nx));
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

namespace {
// S for one box half-width b, or false when it is empty (or cannot be computed)
bool hold_set_at(const AutopilotModel& model, const LinearModel& step, const VehicleLimits& nows,
                 const BoxDisturbance& W, int horizon, double b, Polyhedron* set) {
  const int d = model.dims, nx = model.state_size();
  try {
    StageConstraints sc = stage_constraints(model, nows, model.has_feedback() ? step.step_s : 0.0);
    reserve_inner_tick_disturbance(sc, W);
    const int r0 = static_cast<int>(sc.h.size());
    sc.Gx.conservativeResize(r0 + 2 * d, Eigen::NoChange);
    sc.Gu.conservativeResize(r0 + 2 * d, Eigen::NoChange);
    sc.h.conservativeResize(r0 + 2 * d);
    sc.Gx.bottomRows(2 * d).setZero();
    sc.Gu.bottomRows(2 * d).setZero();
    for (int a = 0; a < d; ++a) {
      sc.Gx(r0 + 2 * a, a) = 1.0;
      sc.Gx(r0 + 2 * a + 1, a) = -1.0;
      sc.h(r0 + 2 * a) = b;
      sc.h(r0 + 2 * a + 1) = b;
    }
    InvariantSetResult r =
        terminal_set(step, Eigen::MatrixXd::Zero(d, nx), sc, Eigen::VectorXd::Zero(nx),
                     Eigen::VectorXd::Zero(d), W, horizon);
    if (r.status != InvariantSetStatus::converged || r.set.A.rows() == 0 || is_empty(r.set))
      return false;
    *set = std::move(r.set);
    return true;
  } catch (const std::exception&) {
    return false;  // no set at this radius
  }
}
}  // namespace

HoverTerminal hover_terminal(const AutopilotModel& model, const LinearModel& step,
                             const VehicleLimits& limits, const BoxDisturbance& W, int horizon,
                             double min_box_m) {
  constexpr double kMaxBox = 64.0;     // m: beyond this no scenario fits a hover box
  constexpr double kBisectTol = 1e-3;  // m
  constexpr double kExtra = 0.1;       // m above b_min (§1.4)
  if (!(min_box_m >= 0.0) || !std::isfinite(min_box_m))
    throw std::invalid_argument("hover_terminal: min_box_m = " + std::to_string(min_box_m) +
                                ": must be >= 0");
  VehicleLimits nows = limits;
  nows.workspace_lo_m.resize(0);
  nows.workspace_hi_m.resize(0);
  HoverTerminal h;
  if (min_box_m > 0.0 && hold_set_at(model, step, nows, W, horizon, min_box_m, &h.set)) {
    h.exists = true;
    h.box_m = min_box_m;
    return h;
  }
  constexpr double kFirst = 0.05;  // m: the first box tried by doubling when min_box_m = 0
  double lo = min_box_m;           // no set at lo (or lo = 0)
  double hi = std::max(min_box_m, kFirst / 2.0);
  bool found = false;
  while (hi < kMaxBox && !found) {
    const double next = std::min(2.0 * hi, kMaxBox);
    found = hold_set_at(model, step, nows, W, horizon, next, &h.set);
    if (!found) lo = next;
    hi = next;
  }
  if (!found) return h;
  while (hi - lo > kBisectTol) {
    const double mid = 0.5 * (lo + hi);
    Polyhedron s_mid;
    if (hold_set_at(model, step, nows, W, horizon, mid, &s_mid))
      hi = mid;
    else
      lo = mid;
  }
  h.box_min_m = hi;
  h.box_m = hi + kExtra;
  h.exists = hold_set_at(model, step, nows, W, horizon, h.box_m, &h.set);
  return h;
}

}  // namespace skein::controller
