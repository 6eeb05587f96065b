// The fleet's MPC coordination layer: the contract between controller/ and cosim/
// (docs/contract_controller_cosim.md). The co-simulation loop builds one FormationController per
// run and calls on_tick() once per tick τ with the measured states; the controller decides who
// solves (multiplexed / simultaneous / centralized schedule), runs the MPCs (controller/mpc.h),
// broadcasts the plans and returns the new position commands, solve records and events.
//
// Nothing in here throws after construction: failures are statuses and events (controller.md §8).
#pragma once

#include "controller/solver/miqp.h"
#include "controller/obstacle.h"
#include "controller/vehicle_model.h"
#include "controller/plan.h"
#include "controller/formation_tree.h"
#include "controller/schedule.h"
#include "controller/task_manager.h"

#include <Eigen/Dense>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace skein::controller {

struct VehicleSpec {
  std::string name;
  AutopilotModel model;            // kp, kd (controller/vehicle_model.h); model.dims must equal
                                   // ControllerConfig::dims
  double radius_m = 0.3;           // bounding radius + margin (r_v in eq. (25)); ≥ 0
  double detection_range_m = 5.0;  // H_i (Sec. 5.2); > 0
};

struct ControllerConfig {
  int dims = 2;                    // 2 (planar, flown at planar_altitude_m) or 3
  double planar_altitude_m = 0.0;
  Scheme scheme = Scheme::multiplexed;
  std::vector<std::vector<int>> update_sequence;  // σ; entries: one vehicle or a group (indices)
  double tick_s = 0.1;             // τ
  int horizon = 3;                 // N
  Eigen::MatrixXd Q_target;        // d×d, leader's position weight Q_f (empty → I)
  Eigen::MatrixXd Q_formation;     // d×d, wingman's separation weight Q_l (empty → I)
  Eigen::MatrixXd R;               // d×d, input weight (empty → 0.1 I)
  VehicleLimits limits;            // v_max, a_max, workspace box (vehicle_model.h); same for all.
                                   // A workspace is required (targets are checked against it).
  double d_safe_m = 0.5;           // (13)/(28), ∞-norm
  double d_com_m = 10.0;           // (14)/(29), per axis; also the neighbour search radius
  int neighbour_count = 2;         // "two closest visible" (P4)
  bool robust = true;              // false: nominal (W = {0}, ε = 0), same code
  Eigen::VectorXd w_bar_m;         // |w_l| ≤ w̄_l; empty → zero (nominal)
  Eigen::MatrixXd D;               // 2d × q disturbance input; empty → [I; 0] (into position)
  double model_uncertainty_eps = 0.0;  // ‖ΔA‖ ≤ ε‖A‖, folded into W over the workspace
  bool popup_constraint = true;    // spatial horizon (27) for pop-up obstacles; Case 4 switches it
  int popup_polygon_sides = 8;     // inscribed regular polygon for ‖p_1 − p_0‖₂ ≤ H*; ≥ 3
  bool inter_sample = false;       // p_t and p_{t+1} on the same face, and neighbours' axis-side
                                   // held at both ends of each step (beyond the paper)
  bool leader_terminal_set = true; // x_N in the tightened terminal set about the target, for the
                                   // leader, when the target is within reach (docs/mpc.md)
  bool terminal_hold_set = true;   // every vehicle: x_N can come to rest at its last command
                                   // u_{N−1} within the (tightened) constraints (docs/mpc.md)
  double terminal_hold_radius_m = 1.0;  // ρ: the hold trajectory stays within ρ of u_{N−1}
                                        // (doubled up to 8× when the robust set is empty)
  // Candidate error feedback for the tightening (22): "lq" (the periodic LQ gain, controller.md
  // §6) or "hold" (K = 0: the autopilot's own loop; with terminal_hold_set this makes the robust
  // MPC recursively feasible by construction, at larger position margins; docs/mpc.md).
  std::string tightening_feedback = "hold";
  solver::MiqpSettings solver;             // node limit etc.
  std::vector<GroupSpec> groups;   // initial groups, formations and targets (every vehicle in one)
  std::vector<TaskEvent> timeline; // the task manager (P12)
};

struct VehicleMeasurement {
  Eigen::VectorXd x;               // [p; v] in the controller's dims (2·dims entries), m, m/s
};

struct SolveRecord {
  int vehicle = -1;                // −1 for the centralized solve (all vehicles)
  int64_t tick = 0;
  solver::MiqpStatus status = solver::MiqpStatus::error;
  int64_t nodes = 0;
  double solve_time_s = 0.0;       // wall clock, logs only
  double build_time_s = 0.0;       // problem construction, logs only
  double cost = 0.0;               // objective (+inf without a solution)
  int disjunctions = 0;
};

struct ControllerEvent {
  int64_t tick = 0;
  double time_s = 0.0;
  std::string kind;                // infeasible, fallback, popup_detected, popup_relaxed, task
  int vehicle = -1;                // −1 for fleet-wide events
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
  std::vector<int64_t> step_ticks;          // its prediction period
  std::vector<double> position_margin_m;    // ∞-norm radius of R_t, t = 0..N
  double d_safe_tightened_m = 0.0;          // d_safe + 2·m_N (two such vehicles)
  double nominal_spectral_radius = 0.0;     // A + BK (LQ gain)
  double worst_spectral_radius = 0.0;       // over the vertices of ‖ΔA‖ ≤ ε‖A‖ (elementwise)
  bool schur_all_vertices = false;
  bool terminal_set_nonempty = false;       // the hold-law terminal set (terminal_hold_set)
  double terminal_hold_radius_m = 0.0;      // ρ used (configured ρ doubled until non-empty, ≤ 8×)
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

  const std::vector<Plan>& plans() const;   // latest broadcast plan per vehicle (for rendering)
  // Commanded position each vehicle currently holds (its initial position before its first solve).
  const std::vector<Eigen::VectorXd>& commands() const;
  // The current groups and formation trees (after the timeline events applied so far).
  const std::vector<FormationTree>& formation() const;
  // Neighbour sets used at each vehicle's latest solve.
  const std::vector<std::vector<int>>& neighbours() const;
  const ControllerConfig& config() const;
  // Per vehicle, for the schedule at tick 0 (computed on call; not for the per-tick loop).
  std::vector<VehicleRobustness> robustness();

 private:
  std::unique_ptr<FormationControllerImpl> impl_;
};

}  // namespace skein::controller
