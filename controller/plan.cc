// Sampling broadcast plans on another vehicle's grid (controller.md §3).
#include "controller/plan.h"

#include <algorithm>
#include <cmath>

namespace skein::controller {

Eigen::VectorXd sample_state(const Plan& plan, double tick) {
  if (plan.x.empty()) return Eigen::VectorXd();
  const double rel = tick - static_cast<double>(plan.start_tick);
  if (rel <= 0.0 || plan.t_ticks.size() < 2) return plan.x.front();
  const double t_end = static_cast<double>(plan.t_ticks.back());
  if (rel <= t_end) {
    // the grid point at or before rel, then linear interpolation to the next one
    size_t k = 0;
    while (k + 1 < plan.t_ticks.size() && static_cast<double>(plan.t_ticks[k + 1]) < rel) ++k;
    const double a = static_cast<double>(plan.t_ticks[k]);
    const double b = static_cast<double>(plan.t_ticks[k + 1]);
    const double s = (rel - a) / (b - a);
    return (1.0 - s) * plan.x[k] + s * plan.x[k + 1];
  }
  // beyond the horizon: the terminal law (19), step by step, interpolated
  const Eigen::VectorXd& xN = plan.x.back();
  if (plan.terminal_A_cl.size() == 0 || plan.terminal_step_ticks <= 0) return xN;
  const double h = static_cast<double>(plan.terminal_step_ticks);
  const double beyond = rel - t_end;
  const int steps = static_cast<int>(std::floor(beyond / h));
  const int capped = std::min(steps, 10000);
  Eigen::VectorXd x = xN;
  for (int s = 0; s < capped; ++s) x = plan.terminal_A_cl * x + plan.terminal_c;
  const double frac = (beyond - steps * h) / h;
  if (frac <= 0.0 || steps > capped) return x;
  Eigen::VectorXd x_next = plan.terminal_A_cl * x + plan.terminal_c;
  Eigen::VectorXd out = (1.0 - frac) * x + frac * x_next;
  return out.allFinite() ? out : xN;
}

Eigen::VectorXd sample_position(const Plan& plan, double tick) {
  Eigen::VectorXd x = sample_state(plan, tick);
  return x.head(x.size() / 2);
}

Eigen::VectorXd command_at(const Plan& plan, int64_t tick) {
  const int64_t rel = tick - plan.start_tick;
  if (plan.u.empty()) return plan.terminal_point_m;
  if (rel < 0) return plan.u.front();
  for (size_t t = 0; t + 1 < plan.t_ticks.size() && t < plan.u.size(); ++t)
    if (rel < plan.t_ticks[t + 1]) return plan.u[t];
  return plan.terminal_point_m;  // after the horizon: hold the plan's terminal point (§8)
}

Plan hold_plan(int vehicle, int64_t tick, double tick_s, const Eigen::VectorXd& x0) {
  Plan p;
  p.vehicle = vehicle;
  p.start_tick = tick;
  p.tick_s = tick_s;
  const int d = static_cast<int>(x0.size() / 2);
  Eigen::VectorXd x = x0;
  x.tail(d).setZero();
  p.t_ticks = {0, 1};
  p.x = {x0, x};
  p.u = {x0.head(d)};
  p.terminal_point_m = x0.head(d);
  return p;
}

}  // namespace skein::controller
