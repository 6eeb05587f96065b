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
  auto key = std::make_tuple(i, leader ? 1 : 0, period, tkey);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const auto& v = vehicles[static_cast<size_t>(i)];
  VehicleTerminalProblem p;
  p.model = v.model;
  p.limits = cfg.limits;
  p.prediction_steps_s.clear();
  for (int64_t g : period) p.prediction_steps_s.push_back(static_cast<double>(g) * cfg.tick_s);
  p.Q = Eigen::MatrixXd::Zero(2 * d, 2 * d);
  p.Q.topLeftCorner(d, d) = leader ? Qt : Ql;
  p.R = R;
  p.target_m = leader ? target : Eigen::VectorXd(Eigen::VectorXd::Zero(d));
  p.disturbance = W;
  p.model_uncertainty = cfg.robust ? cfg.model_uncertainty_eps : 0.0;
  p.horizon = cfg.horizon;
  Ingredients ing;
  ing.period_ticks = period;
  p.tightening_feedback = cfg.tightening_feedback;
  ing.t = build_vehicle_terminal(p);
  ing.inf_margin.assign(static_cast<size_t>(cfg.horizon + 1), 0.0);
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
    // maximal (robust) invariant set of the hold law u = p_e in dx = x − [p_e; 0], inside the
    // velocity and acceleration rows and |dp_a| ≤ ρ (the hold trajectory stays within ρ of p_e,
    // so a box on p_e — the workspace shrunk by ρ — keeps it inside the workspace after the
    // horizon too). A robust set needs ρ above the accumulated disturbance: if it is empty at the
    // configured ρ, ρ is doubled (up to 8×) and the radius used is reported (robustness()).
    VehicleLimits nows = cfg.limits;
    nows.workspace_lo_m.resize(0);
    nows.workspace_hi_m.resize(0);
    const size_t ph = static_cast<size_t>(cfg.horizon) % ing.t.models.size();
    for (double rho = cfg.terminal_hold_radius_m;
         rho <= 8.0 * cfg.terminal_hold_radius_m + 1e-12 && !ing.have_hold; rho *= 2.0) {
      try {
        StageConstraints sc = stage_constraints(v.model, nows);
        const int r0 = static_cast<int>(sc.h.size());
        sc.Gx.conservativeResize(r0 + 2 * d, Eigen::NoChange);
        sc.Gu.conservativeResize(r0 + 2 * d, Eigen::NoChange);
        sc.h.conservativeResize(r0 + 2 * d);
        sc.Gx.bottomRows(2 * d).setZero();
        sc.Gu.bottomRows(2 * d).setZero();
        for (int a = 0; a < d; ++a) {
          sc.Gx(r0 + 2 * a, a) = 1.0;
          sc.Gx(r0 + 2 * a + 1, a) = -1.0;
          sc.h(r0 + 2 * a) = rho;
          sc.h(r0 + 2 * a + 1) = rho;
        }
        InvariantSetResult r = terminal_set(ing.t.models[ph], Eigen::MatrixXd::Zero(d, 2 * d), sc,
                                            Eigen::VectorXd::Zero(2 * d), Eigen::VectorXd::Zero(d),
                                            ing.t.disturbance, cfg.horizon);
        if (r.status == InvariantSetStatus::converged && r.set.A.rows() > 0 && !is_empty(r.set)) {
          ing.have_hold = true;
          ing.hold = r.set;
          ing.hold_radius_m = rho;
        }
      } catch (const std::exception&) {
        // no set at this radius; try the next
      }
    }
  }
  return cache.emplace(key, std::move(ing)).first->second;
}

}  // namespace skein::controller
