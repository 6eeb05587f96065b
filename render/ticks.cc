// Axis ticks: 1-2-5 steps, positions as integer multiples of the step, labels. One copy for the
// video grid and the figure axes (they used to carry one each, and drifted apart).
#include "render/ticks.h"

#include <cmath>
#include <cstdio>

namespace skein::render::detail {

double nice_tick_step(double span, double max_ticks) {
  if (!(span > 0.0) || !std::isfinite(span) || !(max_ticks > 0.0) || !std::isfinite(max_ticks))
    return 1.0;
  const double raw = span / max_ticks;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  // the relative slack keeps 7 m / 7 at 1 m although the division may land a rounding above it
  for (double m : {1.0, 2.0, 5.0}) {
    if (m * p >= raw * (1.0 - 1e-12)) return m * p;
  }
  return 10.0 * p;
}

double finer_tick_step(double step) {
  const double p = std::pow(10.0, std::floor(std::log10(step) + 1e-9));
  const double m = step / p;
  return m > 4.0 ? 2.0 * p : (m > 1.5 ? p : 0.5 * p);
}

AxisTicks axis_ticks(double lo, double hi, double step, TickRange range) {
  AxisTicks t;
  t.step = step;
  if (!(step > 0.0) || !std::isfinite(step) || !std::isfinite(lo) || !std::isfinite(hi)) return t;
  if (lo > hi) std::swap(lo, hi);
  // 1e-9 of a step: a limit that is a multiple of the step up to rounding still gets its tick
  const double k0 =
      range == TickRange::inside ? std::ceil(lo / step - 1e-9) : std::floor(lo / step + 1e-9);
  const double k1 =
      range == TickRange::inside ? std::floor(hi / step + 1e-9) : std::ceil(hi / step - 1e-9);
  if (!(k1 >= k0) || k1 - k0 > 10000.0) return t;
  for (double k = k0; k <= k1; k += 1.0) {
    const double v = k == 0.0 ? 0.0 : k * step;  // k * step, never -0
    t.values.push_back(v);
    t.labels.push_back(tick_label(v, step));
  }
  return t;
}

std::string tick_label(double value, double step) {
  // the fewest decimals that write every multiple of the step exactly (0.25 needs 2, 0.5 needs 1)
  int decimals = 0;
  if (step > 0.0 && std::isfinite(step)) {
    while (decimals < 6) {
      const double scaled = step * std::pow(10.0, decimals);
      if (std::abs(scaled - std::round(scaled)) <= 1e-6 * scaled) break;
      ++decimals;
    }
  }
  if (std::abs(value) < 1e-9 * step) value = 0.0;
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  std::string s(buf);
  if (!s.empty() && s[0] == '-') {
    // "-0.00" is zero: drop the sign; else a real minus sign
    if (s.find_first_not_of("-0.") == std::string::npos) return s.substr(1);
    s = "\u2212" + s.substr(1);
  }
  return s;
}

}  // namespace skein::render::detail
