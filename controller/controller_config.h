// THE description of the fleet's controller (docs/architecture.md): the value types the scenario
// loader fills and the controller consumes. Every default exists here once; the scenario schema
// (docs/scenarios.md) documents the same defaults. Units are SI; indices are vehicle indices.
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "controller/formation_tree.h"
#include "controller/schedule.h"
#include "controller/solver/miqp.h"
#include "controller/task_manager.h"
#include "controller/tightening.h"
#include "controller/vehicle_model.h"

namespace skein::controller {

struct VehicleSpec {
  std::string name;
  AutopilotModel model;            // kp, kd (controller/vehicle_model.h); model.dims must equal
                                   // ControllerConfig::dims
  double radius_m = 0.3;           // bounding radius + margin (r_v in eq. (25)); ≥ 0
  double detection_range_m = 3.0;  // H_i (Sec. 5.2); > 0
};

// The MPC's node limit unless the scenario says otherwise: enough for N ≤ 5 with a few
// neighbours and obstacles (docs/miqp.md), small enough that a pathological tick stays bounded.
inline solver::MiqpSettings default_mpc_solver_settings() {
  solver::MiqpSettings s;
  s.node_limit = 2000;
  s.node_qp = solver::NodeQpBackend::dense;
  return s;
}

// The admissible values of one setting, written once (visit_settings): the scenario loader checks a
// file's value against it before any narrowing to int, and validate() checks the struct's.
struct Bound {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;  // lo < x (else lo ≤ x)
  bool hi_open = false;  // x < hi (else x ≤ hi)
  static Bound any() { return {}; }
  static Bound positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Bound at_least(double lo) { return {lo, std::numeric_limits<double>::infinity()}; }
  static Bound in(double lo, double hi) { return {lo, hi}; }
  static Bound in_half_open(double lo, double hi) { return {lo, hi, false, true}; }
  // "" when x is admissible (finite and within), else why not: "must be > 0", "must be ≥ 0",
  // "must be in [1, 50]", "must be in [0, 1)"
  std::string why_not(double x) const;
};

struct ControllerConfig;
// Every scalar setting of the controller, by the path the scenario file gives it below
// `controller.` (docs/scenarios.md), with its bound: the one table through which the loader reads
// a file (cosim/scenario_control.cc) and validate() checks a config, after Drake's Serialize.
// `a.b` is key b of the file's mapping a; a section whose first entry is `a.enabled` is a switch,
// `a: true|false` or a mapping whose `enabled` defaults to true. The defaults are the members'
// initializers. Compound settings (the scheme, σ, the weights, W, the groups, the timeline) are
// read by the loader's own code. Adding a scalar setting: a member, one line here, its use.
template <class Config, class Visitor>
void visit_settings(Config& c, Visitor&& v) {
  static_assert(std::is_same_v<std::remove_const_t<Config>, ControllerConfig>);
  v("tick_s", c.tick_s, Bound::positive());
  v("horizon", c.horizon, Bound::in(1, 50));
  v("limits.v_max_mps", c.limits.v_max_mps, Bound::positive());
  v("limits.a_max_mps2", c.limits.a_max_mps2, Bound::positive());
  v("d_safe_m", c.d_safe_m, Bound::positive());
  v("d_com_m", c.d_com_m, Bound::positive());
  v("robust.enabled", c.robust, Bound::any());
  v("robust.eps", c.model_uncertainty_eps, Bound::in_half_open(0, 1));
  v("popup_constraint.enabled", c.popup_constraint, Bound::any());
  v("popup_constraint.polygon_sides", c.popup_polygon_sides, Bound::in(3, 64));
  v("inter_sample", c.inter_sample, Bound::any());
  v("bevel_faces", c.bevel_faces, Bound::any());
  v("obstacle_max_faces", c.obstacle_max_faces, Bound::in(6, 4096));
  v("stale_plan_margin", c.stale_plan_margin, Bound::any());
  v("plan_commit.enabled", c.plan_commit, Bound::any());
  v("plan_commit.relay", c.plan_relay, Bound::any());
  v("plan_commit.velocities", c.plan_velocities, Bound::any());
  v("cost_to_go.enabled", c.cost_to_go, Bound::any());
  v("cost_to_go.weight", c.cost_to_go_weight, Bound::at_least(0));
  v("cost_to_go.wingmen", c.cost_to_go_wingmen, Bound::any());
  v("cost_to_go.wingmen_rest_speed", c.cost_to_go_wingmen_rest_speed, Bound::in(0, 1));
  v("neighbour_count", c.neighbour_count, Bound::in(1, 16));
  v("terminal.leader_set", c.leader_terminal_set, Bound::any());
  v("terminal.hold_set", c.terminal_hold_set, Bound::any());
  v("terminal.hold_radius_m", c.terminal_hold_radius_m, Bound::at_least(0));
  v("solver.node_limit", c.solver.node_limit, Bound::at_least(1));
  v("tube.gain_p", c.tube_gain_p, Bound::in(-10, 0.99));
  v("tube.gain_v", c.tube_gain_v, Bound::in(-10, 10));
  v("tube.gain_a", c.tube_gain_a, Bound::in(-2, 2));
}

struct ControllerConfig {
  int dims = 2;  // 2 (planar, flown at planar_altitude_m) or 3
  double planar_altitude_m = 0.0;
  Scheme scheme = Scheme::multiplexed;
  UpdateSequence update_sequence;  // σ (validated when made); required
  double tick_s = 0.1;             // τ
  int horizon = 3;                 // N
  Eigen::MatrixXd Q_target;        // d×d, leader's position weight Q_f (empty → I)
  Eigen::MatrixXd Q_formation;     // d×d, wingman's separation weight Q_l (empty → I)
  Eigen::MatrixXd R;               // d×d, input weight (empty → 0.1 I)
  VehicleLimits limits;            // v_max, a_max, workspace box (vehicle_model.h); same for all.
                                   // A workspace is required (targets are checked against it).
  double d_safe_m = AvoidanceDefaults::d_safe_m;  // (13)/(28), ∞-norm
  double d_com_m =
      AvoidanceDefaults::d_com_m;  // (14)/(29), per axis; also the neighbour search radius
  int neighbour_count = 2;         // "two closest visible" (P4)
  bool robust = false;             // true: tightened against W (below); false: nominal, W = {0}
  // W, used when robust: x+ = A x + B u + D w, |w_l| ≤ w̄_l (tightening.h; position_disturbance
  // for kicks alone, kick_residual_disturbance with the velocity part). No columns: W = {0}.
  BoxDisturbance disturbance;
  double model_uncertainty_eps = 0.0;  // ‖ΔA‖ ≤ ε‖A‖, folded into W over the workspace
  std::string w_description;           // what W is and where it came from, in words (the scenario
                              // loader's; messages, `skein check`, summary.json). Empty: "w̄"
  bool popup_constraint = true;  // spatial horizon (27) for pop-up obstacles; Case 4 switches it
  int popup_polygon_sides = AvoidanceDefaults::popup_polygon_sides;  // inscribed regular polygon
                                                                     // for ‖p_1 − p_0‖₂ ≤ H*; ≥ 3
  // Beyond the paper: every obstacle also gets its axis-aligned supporting halfspaces as faces
  // (obstacle_from_polytope's bevel_faces): sound separating rows that cut the spike a sharp corner
  // makes when faces are inflated one at a time (docs/mpc.md "Bevel faces").
  bool bevel_faces = false;
  // At most this many faces per obstacle in the MPC and the cost-to-go (beyond the paper): a shape
  // with more (a scanned rock, a fine mesh) is replaced by an outer approximation that contains
  // it (obstacle_from_polytope's max_faces; the ground truth keeps the exact shape), so the
  // controller's cost does not grow with the mesh. 6 is a box; `skein check` prints what it gives
  // away (docs/mpc.md "Bounded obstacle polytopes").
  int obstacle_max_faces = 20;
  bool inter_sample = false;  // p_t and p_{t+1} on the same face, and neighbours' axis-side
                              // held at both ends of each step (beyond the paper)
  // Plans over a radio (plan_mailbox.h; only with a PlanChannel): a neighbour's plan older than
  // its latest broadcast is widened by its speed × age (docs/mpc.md "Stale plans"); false: used
  // as received (re-sampled, its own margins), for comparison.
  bool stale_plan_margin = true;
  // Plans over a radio, robust with the hover ingredient (docs/robust_design.md §8): the commit
  // protocol — each vehicle flies a committed plan, a new plan acts one update after it is made
  // and only if it is clear of every relevant vehicle's latest message (else it is aborted), and
  // messages are re-sent every tick. Off: the plans are used as received (with
  // stale_plan_margin), for comparison. plan_relay: every vehicle also relays the newest message
  // it holds of each other vehicle (a mesh). plan_velocities: which neighbours are relevant to a
  // check is decided from their measured states (robust_design.md §8.8); false: from the speed
  // bound alone (every neighbour may be at v_max), for comparison.
  bool plan_commit = true;
  bool plan_relay = true;
  bool plan_velocities = true;
  // The tube (docs/robust_design.md §9.3): at every tick each vehicle's setpoint corrects its
  // measured state against its own plan, u = r + K (x − [r; 0; 0]), K = [gain_p, gain_v, gain_a]
  // per axis (gain_a with the lag state); the vehicles' models become that closed loop. All
  // zero: the hold law (the paper's). The loader copies them into every vehicle's
  // AutopilotModel (feedback_*), with feedback_tick_s = tick_s.
  double tube_gain_p = 0.0, tube_gain_v = 0.0, tube_gain_a = 0.0;
  bool leader_terminal_set = true;  // x_N in the tightened terminal set about the target, for the
                                    // leader, when the target is within reach (docs/mpc.md)
  bool terminal_hold_set = true;    // every vehicle: x_N can come to rest at its last command
                                    // u_{N−1} within the (tightened) constraints (docs/mpc.md)
  double terminal_hold_radius_m = 1.0;  // b, the hover box: the hold trajectory stays within b
                                        // of u_{N−1}. > 0: this b if it admits a set, else the
                                        // smallest b with one + 0.1 m (bisection); 0: always the
                                        // latter (~0.1 m nominal: a near stop at N, slow at N = 3)
  // Obstacle-aware cost-to-go beyond the horizon for leaders whose target is hidden (mpc.h
  // CostToGoTerm; with the hold set only). weight 0: 2 q_target v_max T (T the horizon's
  // length), the slope of the quadratic terms at the horizon's reach (robust_design.md §3).
  bool cost_to_go = true;
  double cost_to_go_weight = 0.0;
  // The same term for a formation member that has come to rest (speed < 5 % of v_max) with its
  // slot (the parent's plan at step N, + L) hidden behind an obstacle: its terminal cost and
  // references follow the shortest path to the slot instead of the straight line into the face
  // (else it stays pressed against the face, and a leader whose connectivity to it is latched
  // stops too), until it sees the slot again. A moving wingman keeps its formation cost.
  bool cost_to_go_wingmen = true;
  // "At rest" for that rule: speed below this fraction of v_max. Measured (case 2, the L-prism of
  // docs/results.md): a wingman pressed against the face moves at 0.02-0.07 m/s under the kicks;
  // hidden-slot wingmen that are passing an obstacle, in cases 1, 2, 4 and 6, at 0.30 m/s and
  // more (v_max 5 m/s: 0.05 is 0.25 m/s). Kicks that keep a stuck wingman above it keep it stuck.
  double cost_to_go_wingmen_rest_speed = 0.05;
  TighteningFeedback tightening_feedback = TighteningFeedback::hold;
  solver::MiqpSettings solver = default_mpc_solver_settings();
  int threads = 1;                  // workers for the solves of one tick (a group entry, or the
                                    // whole fleet in the simultaneous scheme); results do not
                                    // depend on it. < 1 is read as 1. Not a scenario key: set by
                                    // the caller (`skein run --threads N`).
  std::vector<GroupSpec> groups;    // initial groups, formations and targets (every vehicle in one)
  std::vector<TaskEvent> timeline;  // the task manager (P12)
};

// The weights with their defaults applied (empty → I, I, 0.1 I), d×d.
Eigen::MatrixXd target_weight(const ControllerConfig& config);
Eigen::MatrixXd formation_weight(const ControllerConfig& config);
Eigen::MatrixXd input_weight(const ControllerConfig& config);

// Checks everything that needs no initial state (throws std::invalid_argument, "field = value:
// why"): sizes, limits, weights, W, the groups and formation trees, targets inside the workspace,
// the timeline, the solver settings. The FormationController runs it on construction; the
// scenario loader runs it at load so that `skein check` refuses what `skein run` would.
void validate(const ControllerConfig& cfg, const std::vector<VehicleSpec>& vehicles);

// Whether a radio (a PlanChannel) runs the commit protocol (docs/robust_design.md §8) with this
// configuration: plan_commit on, robust, the hover terminal ingredient, plans made at updates
// (multiplexed or simultaneous). (At the first tick the controller also needs every vehicle's
// hover box; otherwise it keeps the received plans.)
inline bool plan_commit_applies(const ControllerConfig& c) {
  return c.plan_commit && c.robust && c.terminal_hold_set &&
         (c.scheme == Scheme::multiplexed || c.scheme == Scheme::simultaneous);
}

}  // namespace skein::controller
