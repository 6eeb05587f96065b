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
    // The hover terminal ingredient (docs/robust_design.md §1.4): S = the maximal (robust)
    // invariant set of the hold law u = c in dx = x − [c; 0], inside the velocity and
    // acceleration rows and |dp_a| ≤ b. terminal_set() tightens every row, the b rows too, by the
    // step-N margin and the error accumulated after it, so b bounds the *actual* deviation from
    // c for ever: the box c ± b is what obstacles, the workspace and the neighbours must clear.
    // A robust S exists only for b above the position extent of the minimal RPI set; below the
    // configured radius it is found by bisection (to 1 mm) and b = b_min + 0.1 m, which gives S a
    // velocity extent short horizons can reach (§2.4).
    VehicleLimits nows = cfg.limits;
    nows.workspace_lo_m.resize(0);
    nows.workspace_hi_m.resize(0);
    const size_t ph = static_cast<size_t>(cfg.horizon) % ing.t.models.size();
    auto hold_set_at = [&](double b, Polyhedron* set) {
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
          sc.h(r0 + 2 * a) = b;
          sc.h(r0 + 2 * a + 1) = b;
        }
        InvariantSetResult r = terminal_set(ing.t.models[ph], Eigen::MatrixXd::Zero(d, 2 * d), sc,
                                            Eigen::VectorXd::Zero(2 * d), Eigen::VectorXd::Zero(d),
                                            ing.t.disturbance, cfg.horizon);
        if (r.status != InvariantSetStatus::converged || r.set.A.rows() == 0 || is_empty(r.set))
          return false;
        *set = std::move(r.set);
        return true;
      } catch (const std::exception&) {
        return false;  // no set at this radius
      }
    };
    constexpr double kMaxBox = 64.0;     // m: beyond this no scenario fits a hover box
    constexpr double kBisectTol = 1e-3;  // m
    constexpr double kExtra = 0.1;       // m above b_min (§1.4)
    Polyhedron set;
    double b = cfg.terminal_hold_radius_m;
    if (hold_set_at(b, &set)) {
      ing.have_hold = true;
    } else {
      double lo = b, hi = b;
      bool found = false;
      while (hi < kMaxBox && !found) {
        lo = hi;
        hi = std::min(2.0 * hi, kMaxBox);
        found = hold_set_at(hi, &set);
      }
      while (found && hi - lo > kBisectTol) {
        const double mid = 0.5 * (lo + hi);
        Polyhedron s_mid;
        if (hold_set_at(mid, &s_mid))
          hi = mid;
        else
          lo = mid;
      }
      if (found) {
        ing.hold_radius_min_m = hi;
        b = hi + kExtra;
        ing.have_hold = hold_set_at(b, &set);
      }
    }
    if (ing.have_hold) {
      ing.hold = std::move(set);
      ing.hold_radius_m = b;
    }
  }
  return cache.emplace(key, std::move(ing)).first->second;
}

}  // namespace skein::controller
