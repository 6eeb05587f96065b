// Faults (docs/cosim.md "Faults"). Entry k draws from its own stream, seeded from the scenario's
// seed and k only: adding a fault changes neither the kicks nor another entry's draws.
#include "cosim/fault_injector.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "core/input_error.h"
#include "sim/disturbance.h"

namespace skein::cosim {

FaultInjector::FaultInjector(const Scenario& sc) : faults_(sc.faults), dims_(sc.dims) {
  const int n = static_cast<int>(sc.vehicles.size());
  for (const auto& v : sc.vehicles) vehicle_names_.push_back(v.name);
  for (std::size_t k = 0; k < sc.faults.size(); ++k) {
    const FaultConfig& f = sc.faults[k];
    // the loader validated these; a Scenario built by hand is refused here, before the first step
    // (inside the loop nothing throws)
    auto refuse = [&](const std::string& what) {
      throw skein::InputError(sc.file.string() + ": faults[" + std::to_string(k) + "] (" +
                              to_string(f.kind) + "): " + what);
    };
    for (int v : f.vehicles)
      if (v < 0 || v >= n) refuse("vehicle index " + std::to_string(v) + " out of range");
    for (int v : f.receivers)
      if (v < 0 || v >= n) refuse("receiver index " + std::to_string(v) + " out of range");
    if (f.kind == FaultKind::rotor &&
        (f.vehicles.size() != 1 || f.rotor < 0 || f.rotor >= sim::kRotorCount ||
         !(f.factor >= 0.0 && f.factor <= 1.0)))
      refuse("needs one vehicle, a rotor 0.." + std::to_string(sim::kRotorCount - 1) +
             " and a factor in [0, 1]");
    if (!(f.probability >= 0.0 && f.probability <= 1.0)) refuse("probability must be in [0, 1]");
    if (f.delay_ticks < 0) refuse("delay_ticks must be >= 0");
    if (f.kind == FaultKind::clock_offset && controller::plan_commit_applies(sc.controller))
      refuse("a clock offset breaks the commit protocol's agreeing clocks (R4)");
    if (!f.position_m.allFinite() || !f.velocity_mps.allFinite() ||
        (f.kind == FaultKind::measurement_noise &&
         ((f.position_m.array() < 0).any() || (f.velocity_mps.array() < 0).any())))
      refuse("measurement bounds must be finite (and >= 0 for noise)");
    std::seed_seq seq{static_cast<uint32_t>(sc.disturbances.seed),
                      static_cast<uint32_t>(sc.disturbances.seed >> 32), 0xFA17u,
                      static_cast<uint32_t>(k)};
    rng_.emplace_back(seq);
    // a rotor fault happens with its probability, drawn once at set-up (always drawn)
    const double u = std::uniform_real_distribution<double>(0.0, 1.0)(rng_.back());
    rotor_fires_.push_back(f.kind == FaultKind::rotor && u < f.probability);
    measurement_faults_ = measurement_faults_ || f.kind == FaultKind::measurement_noise ||
                          f.kind == FaultKind::measurement_bias;
    radio_faults_ = radio_faults_ || is_radio(f.kind);
    clock_faults_ = clock_faults_ || f.kind == FaultKind::clock_offset;
  }
}

int64_t FaultInjector::clock_offset(int i, int64_t tick) const {
  int64_t o = 0;
  for (const FaultConfig& f : faults_)
    if (f.kind == FaultKind::clock_offset && f.active_at(tick) && f.applies_to(i))
      o += f.offset_ticks;
  return o;
}

std::vector<FaultInjector::RotorChange> FaultInjector::rotor_changes(int64_t tick, double time_s) {
  std::vector<RotorChange> out;
  for (std::size_t k = 0; k < faults_.size(); ++k) {
    const FaultConfig& f = faults_[k];
    if (f.kind != FaultKind::rotor || !rotor_fires_[k]) continue;
    if (tick != f.start_tick && tick != f.end_tick) continue;
    const int i = f.vehicles.front();
    const std::string who = "'" + vehicle_names_[static_cast<std::size_t>(i)] + "' rotor " +
                            std::to_string(f.rotor) + " (" + f.field + ")";
    if (tick == f.start_tick) {
      metrics_.rotor_failures.push_back({i, f.rotor, f.factor, time_s});
      char buf[64];
      std::snprintf(buf, sizeof(buf), " at %g of its thrust", f.factor);
      out.push_back({i, f.rotor, f.factor, who + buf});
    } else if (tick == f.end_tick) {
      out.push_back({i, f.rotor, 1.0, who + " healthy again"});
    }
  }
  return out;
}

// The active biases and noises added to the true [p; v] (FCL, the logs and the hash keep the true
// state). Noise is drawn for every vehicle an entry applies to, a wreck too, so the draws do not
// depend on crashes.
Eigen::VectorXd FaultInjector::measure(int i, Eigen::VectorXd x, int64_t tick) {
  bool touched = false;
  for (std::size_t k = 0; k < faults_.size(); ++k) {
    const FaultConfig& f = faults_[k];
    if (!f.active_at(tick) || !f.applies_to(i)) continue;
    if (f.kind == FaultKind::measurement_bias) {
      x.head(dims_) += f.position_m.head(dims_);
      x.segment(dims_, dims_) += f.velocity_mps.head(dims_);
      touched = true;
    } else if (f.kind == FaultKind::measurement_noise) {
      const Eigen::Vector3d np = sim::draw_bounded_kick(rng_[k], f.position_m);
      const Eigen::Vector3d nv = sim::draw_bounded_kick(rng_[k], f.velocity_mps);
      x.head(dims_) += np.head(dims_);
      x.segment(dims_, dims_) += nv.head(dims_);
      touched = true;
    }
  }
  if (touched) ++metrics_.noisy_measurements;
  return x;
}

// Every active radio fault of the link, in list order; a loss is drawn whenever its entry is
// active on the link (also when the plan is already lost), so draws do not depend on the other
// entries.
controller::PlanDelivery FaultInjector::deliver(int sender, int receiver, int64_t tick) {
  controller::PlanDelivery dl;
  ++metrics_.link_sends;
  bool lost = false, cut = false;
  for (std::size_t k = 0; k < faults_.size(); ++k) {
    const FaultConfig& f = faults_[k];
    if (!is_radio(f.kind) || f.kind == FaultKind::clock_offset || !f.active_at(tick) ||
        !f.applies_to_link(sender, receiver))
      continue;
    if (f.kind == FaultKind::radio_loss) {
      const double u = std::uniform_real_distribution<double>(0.0, 1.0)(rng_[k]);
      lost = lost || u < f.probability;
    } else if (f.kind == FaultKind::radio_range) {
      const auto& a = tick_states_[static_cast<std::size_t>(sender)].position_W_m;
      const auto& b = tick_states_[static_cast<std::size_t>(receiver)].position_W_m;
      cut = cut || (a - b).norm() > f.range_m;
    } else {
      dl.delay_ticks = std::max(dl.delay_ticks, f.delay_ticks);
    }
  }
  if (lost)
    ++metrics_.lost;
  else if (cut)
    ++metrics_.out_of_range;
  else if (dl.delay_ticks > 0)
    ++metrics_.delayed;
  dl.delivered = !lost && !cut;
  return dl;
}

}  // namespace skein::cosim
