// `skein identify` (docs/identify.md; docs/robust_design.md §4; the robust-guarantee issue, item 3:
// "W identified from the vehicles, not assumed").
//
// Flies a scenario's vehicles on the Bullet physics with the scenario's own controller, but with
// the position kicks switched off (wind stays: it is part of the physics), and measures the
// one-step prediction residual of the controller's model against the physics. At each update k of
// vehicle i (a tick at which it received a new command u_k) the controller's own model predicts
// its state at its next update k⁺:
//   x_pred = A x_k + B u_k,   (A, B) = discretize(model_i, (k⁺ − k)·τ) (controller/vehicle_model.h)
// with x_k = [p; v] the state the controller measured at k and k⁺ − k its prediction step
// (UpdateSequence::step_ticks). The residual is e = x_meas(k⁺) − x_pred, per axis, position and
// velocity: what the disturbance set W must contain for the tightening (22) to hold on the physics.
//
// The states come from the run's own trajectory log, decimated to exactly one sample per tick
// (outputs.trajectory_every_steps = steps_per_tick): the sample at physics step k·steps_per_tick is
// the state the controller measured at tick k (with kicks off nothing happens in between). The
// commands come from CoSimulation::commands(), fallbacks from events(). No new accessor is needed.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "controller/vehicle_model.h"
#include "cosim/cosim.h"
#include "cosim/scenario.h"

namespace skein::cosim {

struct IdentifyOptions {
  double safety_factor = 1.2;  // suggested W box = max |e| per component × this (≥ 1)
  // fly the scenario's kicks and remove each from the residual exactly (a kick is a position jump
  // at a tick: the residual is taken tick by tick over the step and the kick left out of the tick
  // it lands in). W's residual must hold on kicked runs, whose commands differ (§9.2).
  bool keep_kicks = false;
  ProgressHook progress;  // progress lines of the run (unset: none)
};

// One residual: vehicle i, its update at tick k → its next update at k + gap_ticks, one axis.
struct Residual {
  int vehicle = 0;
  int64_t tick = 0;           // k
  int64_t gap_ticks = 0;      // prediction step in ticks (the actual gap to the next update)
  int axis = 0;               // 0 = x, 1 = y, 2 = z
  double position_m = 0.0;    // e_p = p_meas(k⁺) − p_pred
  double velocity_mps = 0.0;  // e_v = v_meas(k⁺) − v_pred
  double accel_mps2 = 0.0;    // e_a = a_meas(k⁺) − a_pred with the lag state (0 without it)
  // the model's acceleration at k, k_p (u_k − p_k) − k_d v_k (what the autopilot is asked for), and
  // the same at the vehicle's previous update (NaN at its first): the residual's main regressor
  // (an attitude lag, docs/robust_design.md §4)
  double command_accel_mps2 = 0.0;
  double previous_accel_mps2 = std::numeric_limits<double>::quiet_NaN();
  bool fallback = false;        // u_k came from a fallback (the solve at k failed)
  bool after_fallback = false;  // the vehicle fell back at its previous update
  bool near_fallback() const { return fallback || after_fallback; }
};

// Quantiles of |e| over a set of residuals, nearest rank (q = the ⌈q·n⌉-th smallest); q100 = max.
struct AbsQuantiles {
  int64_t count = 0;
  double q50 = 0.0, q90 = 0.0, q99 = 0.0, q100 = 0.0;
};
AbsQuantiles abs_quantiles(std::vector<double> values);

// The residual statistics of one group of updates: one vehicle, one preset or the fleet, at one
// prediction step length (gap_ticks = 0: every step length pooled).
struct ResidualGroup {
  std::string kind;  // "vehicle", "preset", "fleet"
  std::string name;  // the vehicle's or preset's name, "fleet"
  int64_t gap_ticks = 0;
  double step_s = 0.0;                                 // gap_ticks · τ (0 when pooled)
  int64_t updates = 0;                                 // one residual per axis each
  std::vector<AbsQuantiles> position_m, velocity_mps;  // per axis
};

// A box W = {w : |w_p,a| ≤ position_m[a], |w_v,a| ≤ velocity_mps[a]}, per axis half-widths.
struct ResidualBox {
  std::vector<double> position_m, velocity_mps;
  std::vector<double> acceleration_mps2;  // the lag state's part (empty without it)
  int64_t updates = 0;                    // how many updates it was taken over
};

struct IdentifiedVehicle {
  std::string name, preset;
  controller::AutopilotModel model;  // what the controller predicts with
  Eigen::Vector3d autopilot_kp_per_s2 = Eigen::Vector3d::Zero();  // what the physics flies
  Eigen::Vector3d autopilot_kd_per_s = Eigen::Vector3d::Zero();
  double autopilot_max_accel_mps2 = 0.0;
  int64_t updates = 0;           // commands received
  int64_t residual_updates = 0;  // updates with a next update in the run (the residuals)
};

struct IdentifyReport {
  bool kicks_kept = false;  // IdentifyOptions::keep_kicks
  std::string scenario, variant;
  std::string file;
  std::vector<std::string> overrides;
  uint64_t seed = 0;
  int dims = 2;
  double tick_s = 0.0, physics_step_s = 0.0, duration_s = 0.0;
  std::string scheme, update_sequence;
  bool kicks_in_scenario = false;  // the scenario had kicks (switched off for the identification)
  double wind_max_force_N = 0.0;
  bool robust = false;
  double w_bar_max_m = 0.0;   // the largest entry of the controller's W bounds (kick or residual)
  std::string w_description;  // the controller's W in words (ControllerConfig::w_description)
  std::vector<IdentifiedVehicle> vehicles;
  // the run
  int64_t solves = 0, infeasible_solves = 0, fallbacks = 0;
  int64_t schedule_mismatches = 0;  // updates whose actual gap ≠ step_ticks of the initial σ
  std::string trajectory_hash;
  // the residuals, in (vehicle, tick, axis) order, and their statistics
  std::vector<Residual> residuals;
  std::vector<ResidualGroup> regular;  // updates with no fallback at k or at the update before
  std::vector<ResidualGroup> near_fallback;  // the others (empty without fallbacks)
  double safety_factor = 1.2;
  ResidualBox max_regular;                // max |e| over the regular updates, fleet-wide
  ResidualBox suggested_w;                // max_regular × safety_factor
  ResidualBox suggested_w_with_fallback;  // the same over every update (equal without fallbacks)
  std::vector<std::pair<std::string, ResidualBox>> suggested_w_per_preset;  // regular updates
};

// Runs the scenario (kicks off) and computes the report. Throws std::invalid_argument if the
// controller refuses the scenario (as CoSimulation), or for a safety factor < 1 or not finite;
// a scenario without updates (no commands) gives an empty report, not an error.
IdentifyReport identify(const Scenario& scenario, const IdentifyOptions& options = {});

// identify.json: the scenario's identity, the method, the run's figures, the groups and the
// boxes. Deterministic (no wall-clock figures): same scenario and seed → identical text.
std::string identify_json(const IdentifyReport& report);
// identify.csv: every residual, one line per (vehicle, update, axis).
std::string identify_csv(const IdentifyReport& report);
// The table printed by `skein identify` (markdown): the groups and the suggested W.
std::string identify_table(const IdentifyReport& report);

// Creates `dir` if needed (std::invalid_argument naming it if that fails or it is not a folder).
void prepare_identify_dir(const std::filesystem::path& dir);
// Writes identify.json and identify.csv into `dir` (each atomically: temp file + rename; replaces
// earlier ones, touches nothing else). Throws std::runtime_error naming the file on a write error.
void write_identify(const IdentifyReport& report, const std::filesystem::path& dir);

}  // namespace skein::cosim
