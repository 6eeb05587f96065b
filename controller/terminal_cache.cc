// The terminal-ingredient cache: per vehicle, role (leader or wingman), prediction period and
// (leaders) target, the models, constraints, terminal cost (10)-(11), tightening (22) and the
// terminal sets, built once and reused by every solve with the same key.
#include <cmath>
#include <exception>

#include "controller/formation_controller_impl.h"

namespace skein::controller {

const Ingredients& FormationControllerImpl::ingredients(int i, bool leader,
                                                        const std::vector<int64_t>& period,
                                                        const Eigen::VectorXd& target) {
  std::vector<double> tkey;
  if (leader) tkey.assign(target.data(), target.data() + target.size());
  // everything below reads of vehicle i only its model (AutopilotModel's fields, all of them: a
  // new field changes the struct's size and stops the build here until it joins the key)
  static_assert(sizeof(AutopilotModel) == 7 * sizeof(double) + 8, "AutopilotModel changed");
  const AutopilotModel& am = vehicles[static_cast<size_t>(i)].model;
  std::vector<double> mkey = {am.kp_per_s2,  am.kd_per_s,       static_cast<double>(am.dims),
                              am.lag_s,      am.feedback_p,     am.feedback_v,
                              am.feedback_a, am.feedback_tick_s};
  auto key = std::make_tuple(std::move(mkey), leader ? 1 : 0, period, tkey);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const auto& v = vehicles[static_cast<size_t>(i)];
  VehicleTerminalProblem p;
  p.model = v.model;
  p.limits = cfg.limits;
  p.prediction_steps_s.clear();
  for (int64_t g : period) p.prediction_steps_s.push_back(static_cast<double>(g) * cfg.tick_s);
  p.Q = Eigen::MatrixXd::Zero(v.model.state_size(), v.model.state_size());
  p.Q.topLeftCorner(d, d) = leader ? Qt : Ql;
  p.R = R;
  p.target_m = leader ? target : Eigen::VectorXd(Eigen::VectorXd::Zero(d));
  if (cfg.robust) p.disturbance = cfg.disturbance;  // else W = {0}
  p.model_uncertainty = cfg.robust ? cfg.model_uncertainty_eps : 0.0;
  p.horizon = cfg.horizon;
  Ingredients ing;
  ing.period_ticks = period;
  p.tightening_feedback = cfg.tightening_feedback;
  ing.t = build_vehicle_terminal(p);
  ing.inf_margin.assign(static_cast<size_t>(cfg.horizon) + 1, 0.0);
  for (int t = 0;
       t <= cfg.horizon && t < static_cast<int>(ing.t.tightening.position_margin_inf_m.size()); ++t)
    ing.inf_margin[static_cast<size_t>(t)] =
        ing.t.tightening.position_margin_inf_m[static_cast<size_t>(t)];
  if (leader && ing.t.terminal_set.status == InvariantSetStatus::converged &&
      ing.t.terminal_set.set.A.rows() > 0) {
    ing.have_set = true;
    ing.set = ing.t.terminal_set.set;
  }
  if (cfg.terminal_hold_set) {
    // the hover terminal ingredient (robust_design.md §1.4), for the phase after the horizon
    const size_t ph = static_cast<size_t>(cfg.horizon) % ing.t.models.size();
    HoverTerminal h = hover_terminal(v.model, ing.t.models[ph], cfg.limits, ing.t.disturbance,
                                     cfg.horizon, cfg.terminal_hold_radius_m);
    ing.have_hold = h.exists;
    if (h.exists) {
      ing.hold = std::move(h.set);
      ing.hold_radius_m = h.box_m;
      ing.hold_radius_min_m = h.box_min_m;
    }
  }
  ing.reach = plan_reach(v.model, ing.t.models, ing.t.constraints, ing.t.tightening,
                         ing.have_hold ? ing.hold_radius_m : 0.0, cfg.limits, cfg.horizon);
  return cache.emplace(key, std::move(ing)).first->second;
}

}  // namespace skein::controller
