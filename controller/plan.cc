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
  return x.head(plan.dims());
}

Eigen::VectorXd command_at(const Plan& plan, int64_t tick) {
  const int64_t rel = tick - plan.start_tick;
  if (plan.u.empty()) return plan.terminal_point_m;
  if (rel < 0) return plan.u.front();
  for (size_t t = 0; t + 1 < plan.t_ticks.size() && t < plan.u.size(); ++t)
    if (rel < plan.t_ticks[t + 1]) return plan.u[t];
  return plan.terminal_point_m;  // after the horizon: hold the plan's terminal point (§8)
}

std::vector<PlanSample> union_samples(const Plan& plan, const std::vector<double>& own_times,
                                      const std::vector<double>& margins) {
  std::vector<PlanSample> out;
  if (own_times.size() < 2 || plan.empty()) return out;
  const double t0 = own_times.front(), t1 = own_times.back();
  std::vector<double> inst = own_times;
  for (int64_t g : plan.t_ticks) {
    const double a = static_cast<double>(plan.start_tick + g);
    if (a > t0 + 1e-9 && a < t1 - 1e-9) inst.push_back(a);
  }
  std::sort(inst.begin(), inst.end());
  inst.erase(std::unique(inst.begin(), inst.end(),
                         [](double x, double y) { return std::abs(x - y) < 1e-9; }),
             inst.end());
  const int d = plan.dims();
  const bool box = plan.hold_box_m >= 0.0 && plan.terminal_point_m.size() == d;
  auto margin_at = [&](double rel) {
    // linear between the plan's grid points (the candidate's deviation is the same interpolation)
    if (margins.empty()) return 0.0;
    if (rel <= 0.0) return margins.front();
    for (size_t s = 0; s + 1 < plan.t_ticks.size(); ++s) {
      const double a = static_cast<double>(plan.t_ticks[s]);
      const double b = static_cast<double>(plan.t_ticks[s + 1]);
      if (rel <= b + 1e-9) {
        const double w = std::clamp((rel - a) / (b - a), 0.0, 1.0);
        return (1.0 - w) * margins[std::min(s, margins.size() - 1)] +
               w * margins[std::min(s + 1, margins.size() - 1)];
      }
    }
    return margins[std::min(plan.t_ticks.size() - 1, margins.size() - 1)];
  };
  const int N = static_cast<int>(own_times.size()) - 1;
  for (double g : inst) {
    int k = 0;
    while (k + 1 < N && own_times[static_cast<size_t>(k) + 1] < g - 1e-9) ++k;
    const double a = own_times[static_cast<size_t>(k)], b = own_times[static_cast<size_t>(k) + 1];
    PlanSample s;
    s.own_step = k + std::clamp((g - a) / (b - a), 0.0, 1.0);
    if (box && g > static_cast<double>(plan.end_tick()) + 1e-9) {
      s.p_m = plan.terminal_point_m;
      s.margin_m = plan.hold_box_m;
    } else {
      s.p_m = sample_position(plan, g);
      s.margin_m = margin_at(g - static_cast<double>(plan.start_tick));
    }
    out.push_back(std::move(s));
  }
  return out;
}

Plan hold_plan(int vehicle, int64_t tick, double tick_s, const Eigen::VectorXd& x0, int dims) {
  Plan p;
  p.vehicle = vehicle;
  p.start_tick = tick;
  p.tick_s = tick_s;
  const int d = dims;
  Eigen::VectorXd x = x0;
  x.tail(x0.size() - d).setZero();
  p.t_ticks = {0, 1};
  p.x = {x0, x};
  p.u = {x0.head(d)};
  p.terminal_point_m = x0.head(d);
  return p;
}

}  // namespace skein::controller
