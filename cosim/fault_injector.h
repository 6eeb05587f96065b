// Internal to cosim/ (not installed): the scenario's faults (docs/cosim.md "Faults"), their RNG
// streams and what they did. The loop applies them: the rotor faults of a tick to the world, the
// measurement faults to what the controller measures, the radio faults as the plan channel.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "controller/formation_controller.h"
#include "cosim/cosim.h"
#include "cosim/scenario.h"
#include "sim/world.h"

namespace skein::cosim {

class FaultInjector {
 public:
  FaultInjector() = default;  // no faults
  // Checks the scenario's faults (std::invalid_argument naming the file and the entry: the loader
  // validated them, a Scenario built by hand is refused here, before the first step) and seeds
  // each entry's stream; a rotor fault's occurrence is drawn here, once.
  explicit FaultInjector(const Scenario& sc);

  bool has_measurement_faults() const { return measurement_faults_; }
  // true: plans reach the other vehicles through deliver() (set as the controller's plan channel)
  bool has_radio_faults() const { return radio_faults_; }

  // A rotor fault that begins or ends at a tick: the loop sets the rotor's thrust factor and logs
  // a `fault` event with `detail`.
  struct RotorChange {
    int vehicle = -1;
    int rotor = 0;
    double factor = 1.0;
    std::string detail;
  };
  // The rotor faults beginning or ending at `tick`, in list order (those beginning are recorded
  // in metrics() at `time_s`).
  std::vector<RotorChange> rotor_changes(int64_t tick, double time_s);
  // What the controller measures of vehicle i: its true [p; v] `x` plus the active biases and
  // noises.
  Eigen::VectorXd measure(int i, Eigen::VectorXd x, int64_t tick);
  // The true states at the tick, what the radio range is measured on (before the controller runs).
  void set_tick_states(std::vector<sim::VehicleState> states) { tick_states_ = std::move(states); }
  // true: some vehicle's clock is off at some tick (clock_offset)
  bool has_clock_faults() const { return clock_faults_; }
  // What vehicle i's clock reads minus the common tick, at `tick`: the sum of the active
  // clock_offset entries that name it.
  int64_t clock_offset(int i, int64_t tick) const;
  // The plan channel: what becomes of the plan `sender` broadcasts to `receiver` at `tick`.
  controller::PlanDelivery deliver(int sender, int receiver, int64_t tick);

  // What the faults did so far (the radio's own counts are the controller's: RunMetrics adds them)
  const FaultMetrics& metrics() const { return metrics_; }

 private:
  std::vector<FaultConfig> faults_;
  std::vector<std::string> vehicle_names_;
  int dims_ = 2;
  std::vector<std::mt19937_64> rng_;  // one stream per `faults:` entry, apart from the kicks'
  std::vector<bool> rotor_fires_;     // per entry: the rotor fault happens in this run
  bool measurement_faults_ = false, radio_faults_ = false, clock_faults_ = false;
  std::vector<sim::VehicleState> tick_states_;  // true states at the tick (radio range)
  FaultMetrics metrics_;
};

}  // namespace skein::cosim
