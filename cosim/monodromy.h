// `skein monodromy`: the stability check (B.6)-(B.7) of a scenario's update sequence(s), from
// controller/formation_system.h, as text.
#pragma once

#include <string>

#include "cosim/scenario.h"

namespace skein::cosim {

struct MonodromySummary {
  double spectral_radius = 0.0;
  bool stable = false;
  std::string text;  // one screen: the sequence, gaps, the eigenvalues, the verdict
};

// The initial sequence and every set_sequence of the timeline. Weights: Q = diag(q_target I, 0)
// on each vehicle's [p; v], R = r I (the paper's Q = I, R = 0.1 I on positions). Throws
// std::invalid_argument if the controller library refuses the data.
MonodromySummary monodromy_report(const Scenario& scenario);

}  // namespace skein::cosim
