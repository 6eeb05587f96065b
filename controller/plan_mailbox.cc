// Plans over a radio: the staleness widening of a received plan (plan_mailbox.h); the mailbox
// itself lives in the FormationController (formation_controller.cc).
#include "controller/plan_mailbox.h"

#include <algorithm>
#include <cmath>

namespace skein::controller {

double plan_max_speed_mps(const Plan& plan) {
  if (plan.empty()) return 0.0;
  const int d = plan.dims();
  double v = 0.0;
  for (const auto& x : plan.x) v = std::max(v, x.tail(d).cwiseAbs().maxCoeff());
  for (size_t k = 0; k + 1 < plan.x.size() && k + 1 < plan.t_ticks.size(); ++k) {
    const double dt = static_cast<double>(plan.t_ticks[k + 1] - plan.t_ticks[k]) * plan.tick_s;
    if (dt > 0.0)
      v = std::max(v, (plan.x[k + 1].head(d) - plan.x[k].head(d)).cwiseAbs().maxCoeff() / dt);
  }
  return std::isfinite(v) ? v : 0.0;
}

void widen_for_staleness(Plan& plan, std::vector<double>& margins, int64_t stale_ticks) {
  if (stale_ticks <= 0 || plan.empty()) return;
  const double extra = plan_max_speed_mps(plan) * static_cast<double>(stale_ticks) * plan.tick_s;
  if (margins.empty()) margins.assign(plan.t_ticks.size(), 0.0);
  for (double& m : margins) m += extra;
  if (plan.hold_box_m >= 0.0) plan.hold_box_m += extra;
}

}  // namespace skein::controller
