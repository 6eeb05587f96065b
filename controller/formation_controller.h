// The fleet's MPC coordination layer: the contract between controller/ and cosim/
// (docs/contract_controller_cosim.md). The co-simulation loop builds one FormationController per
// run and calls on_tick() once per tick τ with the measured states; the controller decides who
// solves (multiplexed / simultaneous / centralized schedule), runs the MPCs (controller/mpc.h),
// broadcasts the plans and returns the new position commands, solve records and events.
//
// Nothing in here throws after construction: failures are statuses and events (controller.md §8).
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "controller/controller_config.h"
#include "controller/formation_tree.h"
#include "controller/obstacle.h"
#include "controller/plan.h"
#include "controller/plan_mailbox.h"
#include "controller/schedule.h"
#include "controller/task_manager.h"

namespace skein::controller {

struct VehicleMeasurement {
  Eigen::VectorXd x;  // [p; v] in the controller's dims (2·dims entries), m, m/s
};

struct SolveRecord {
  int vehicle = -1;  // −1 for the centralized solve (all vehicles)
  int64_t tick = 0;
  solver::MiqpStatus status = solver::MiqpStatus::error;
  int64_t nodes = 0;
  double solve_time_s = 0.0;  // wall clock, logs only
  double build_time_s = 0.0;  // problem construction, logs only
  double cost = 0.0;          // objective (+inf without a solution)
  int disjunctions = 0;
};

enum class ControllerEventKind {
  infeasible,      // a solve without a usable solution (status and diagnosis in detail)
  fallback,        // the vehicle flies its previous plan's remaining inputs, then holds (§8)
  popup_detected,  // a pop-up obstacle entered the vehicle's detection range (eq. (27))
  popup_relaxed,   // (27) was infeasible; solved with the inter-sample face constraints instead
  candidate_used,  // the search ended without a point; the shifted previous plan (feasible by
                   // check_solution) was flown instead (robust_design.md A9)
  task,            // a timeline event was applied (P12)
  vehicle_lost,    // mark_lost(): the vehicle left the mission; detail says how its group changed
  plan_aborted,  // the commit protocol (robust_design.md §8) did not commit the vehicle's pending
                 // plan: a relevant vehicle's message was missing or a plan not clear (detail)
};
const char* to_string(ControllerEventKind kind);

struct ControllerEvent {
  int64_t tick = 0;
  double time_s = 0.0;
  ControllerEventKind kind = ControllerEventKind::task;
  int vehicle = -1;   // −1 for fleet-wide events
  int obstacle = -1;  // popup_detected / popup_relaxed: the obstacle index
  std::string detail;
};

struct TickOutput {
  std::vector<std::pair<int, Eigen::VectorXd>> new_commands;  // vehicle → commanded position (dims)
  std::vector<SolveRecord> solves;
  std::vector<ControllerEvent> events;
};

// line_of_sight(p, q): true if the segment between positions p and q (controller dims) is not
// blocked by an obstacle. In planar runs the caller lifts them to planar_altitude_m.
using LineOfSight = std::function<bool(const Eigen::VectorXd&, const Eigen::VectorXd&)>;

// The robustness figures of one vehicle's MPC at its first update (controller.md §6): the
// tightening margins and the Schur check of A + ΔA + BK over the uncertainty vertices (Remark 4).
struct VehicleRobustness {
  int vehicle = -1;
  std::vector<int64_t> step_ticks;        // its prediction period
  std::vector<double> position_margin_m;  // ∞-norm radius of R_t, t = 0..N
  double d_safe_tightened_m = 0.0;        // d_safe + 2·m_N (two such vehicles)
  double nominal_spectral_radius = 0.0;   // A + BK (LQ gain)
  double worst_spectral_radius = 0.0;  // over the vertices of ‖ΔA‖ ≤ ε‖A‖ (elementwise)
  bool schur_all_vertices = false;
  bool terminal_set_nonempty = false;       // the hold-law terminal set (terminal_hold_set)
  double terminal_hold_radius_m = 0.0;      // b used: the hover box's half-width (actual position)
  double terminal_hold_radius_min_m = 0.0;  // robust: the smallest b with a non-empty set, when
                                            // the configured radius was too small (b = it + 0.1)
  // over a radio (the commit protocol): how far a hovering vehicle's unchecked plans can reach
  // from it, ρ of robust_design.md §8.8 at rest (+inf: no bound, e.g. no acceleration rows)
  double radio_reach_hover_m = 0.0;
};

class FormationControllerImpl;

class FormationController {
 public:
  // Validates everything (throws std::invalid_argument naming the field and the value): sizes,
  // limits, the update sequence, groups and formation trees (a cut-off wingman is refused), a
  // target outside the workspace, the timeline, solver settings (node_limit > 0).
  FormationController(ControllerConfig config, std::vector<VehicleSpec> vehicles,
                      std::vector<ObstacleSpec> obstacles, LineOfSight line_of_sight);
  ~FormationController();
  FormationController(FormationController&&) noexcept;
  FormationController& operator=(FormationController&&) noexcept;

  // Call once per tick, tick = 0, 1, 2, … (time = tick · tick_s), with one measurement per vehicle.
  // A measurement with the wrong size or NaN: that vehicle's solve is skipped and it falls back
  // (event "fallback"); it never throws. Commands are never NaN.
  TickOutput on_tick(int64_t tick, const std::vector<VehicleMeasurement>& measured);

  // The checks that need the initial states (call once before the loop, at scenario validation):
  // one measurement per vehicle of size 2·dims, finite; every vehicle inside the workspace and
  // outside every obstacle inflated by its radius. Throws std::invalid_argument naming the vehicle,
  // the obstacle and the value. (on_tick itself never throws: there a bad state is an event.)
  void check_initial_state(const std::vector<VehicleMeasurement>& measured) const;

  // The vehicle is out of the mission for good (it crashed: docs/cosim.md "Crashes"). From the
  // next tick on it is never solved for (its slot in the update sequence stays, idle), its plan
  // is dropped (plans()[v] empty), no neighbour includes it and its measurements are ignored.
  // Its group flies on without it (TaskManager::remove_vehicle): the other members keep their
  // slots; a lost wingman's children follow its nearest remaining ancestor; a lost leader is
  // replaced by the group's first remaining member, which flies the group's target. The next
  // on_tick reports a `vehicle_lost` event saying so. Calling it again for the same vehicle does
  // nothing. Throws std::out_of_range for a bad index (a caller's bug, never a run-time state).
  void mark_lost(int vehicle);
  bool is_lost(int vehicle) const;

  // Plans over a radio (plan_mailbox.h, docs/mpc.md "Stale plans"). Without a channel (the
  // default) every vehicle plans against the others' latest broadcasts. With one, each new or
  // changed plan goes through channel(sender, receiver, tick) to every other vehicle still in the
  // mission, and each vehicle's MPC uses the newest plan in its mailbox (the tick-0 hold plans
  // are known to all before the flight), its margins widened for staleness. A channel that
  // delivers everything with delay 0 flies bit-identically to no channel. Call before the first
  // on_tick (later calls apply from the next broadcast on).
  void set_plan_channel(PlanChannel channel);
  // A vehicle whose clock reads `ticks` ticks off the common one (a fault; docs/cosim.md
  // "Faults"): with a channel, the messages and plans it sends are dated by its clock (stamps,
  // plan start ticks, send ticks shifted by `ticks`); its updates stay on the common schedule.
  // What the receivers make of them is theirs. The commit protocol assumes agreeing clocks
  // (robust_design.md §8.1 R4): the scenario loader refuses the fault with it. Throws
  // std::out_of_range for a bad index.
  void set_clock_offset(int vehicle, int64_t ticks);
  const RadioStats& radio_stats() const;
  // The newest plan `receiver` holds from `sender` (the latest broadcast without a channel).
  // Throws std::out_of_range for a bad index.
  const Plan& received_plan(int receiver, int sender) const;

  const std::vector<Plan>& plans() const;  // latest broadcast plan per vehicle (for rendering)
  // Commanded position each vehicle currently holds (its initial position before its first solve).
  const std::vector<Eigen::VectorXd>& commands() const;
  // The current groups and formation trees (after the timeline events applied so far).
  const std::vector<FormationTree>& formation() const;
  // Neighbour sets used at each vehicle's latest solve.
  const std::vector<std::vector<int>>& neighbours() const;
  const ControllerConfig& config() const;
  // The update sequence in force (the initial one, or the last set_sequence applied).
  const UpdateSequence& update_sequence() const;
  // Per vehicle, for the schedule at tick 0 (computed on call; not for the per-tick loop).
  std::vector<VehicleRobustness> robustness();

 private:
  static TickOutput tick_body(FormationControllerImpl& impl, int64_t tick,
                              const std::vector<VehicleMeasurement>& measured);
  std::unique_ptr<FormationControllerImpl> impl_;
};

}  // namespace skein::controller
