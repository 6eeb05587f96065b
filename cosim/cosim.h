// The co-simulation loop (architecture.md "data flow of one run"): the only place where the
// physics (sim/), the controller (controller/), the ground truth (geometry/) and the renderer
// (render/) meet.
//
// Time is integer physics steps n = 0, 1, ... and integer ticks k = n / steps_per_tick. At the
// start of every step n with n mod steps_per_tick = 0 (tick k):
//   1. position kicks due at tick k are drawn from the run's seeded RNG and applied (so the
//      controller measures the disturbed state, x⁺ = Ax + Bu + Dw);
//   2. the controller's on_tick(k) runs from the measured states (it applies the timeline's events
//      itself: the loop reads groups, formation and pop-up detections from it, never replays them);
//      its new commands become the autopilots' setpoints (planar: at the fixed altitude), held
//      until the vehicle's next update.
// Rooms: cosim.cc (set-up and the loop), cosim_metrics.cc (what the summary reports),
// cosim_snapshot.cc (the scene handed to the renderer); cosim_impl.h holds their shared state.
// Then every step: World::step (autopilots track, Bullet integrates, wind), GroundTruth::step (FCL
// clearances and collision episodes), logging, the frame hook.
//
// Nothing throws after construction: failures become statuses and events (only the step API's
// set_external_commands and controller_commands refuse a bad call). Same scenario and seed
// → bit-identical trajectory (the trajectory hash in the summary).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "controller/solver/miqp.h"
#include "cosim/scenario.h"
#include "render/figure.h"
#include "render/scene.h"
#include "sim/autopilot.h"

namespace skein::cosim {

enum class RunEventKind {
  collision,   // FCL contact episode (ground truth)
  infeasible,  // the controller's events (controller/formation_controller.h), same names
  fallback,
  popup_detected,
  popup_relaxed,
  candidate_used,
  task,
  target_reached,  // a success-criterion vehicle came within tolerance of its target
  notice,          // something the loop refused or could not do (named in detail)
  crash,           // solid world: a vehicle touched an obstacle, the ground or a vehicle in Bullet
  vehicle_lost,    // the controller's answer to a crash (its group without the vehicle)
  fault,           // a scheduled fault began or ended (`faults:`, docs/cosim.md "Faults")
  plan_aborted,    // the controller's: a pending plan not committed (robust_design.md §8)
};
const char* to_string(RunEventKind kind);

enum class CollisionWith { none, obstacle, vehicle, ground };
const char* to_string(CollisionWith with);

// One entry of events.jsonl.
struct RunEvent {
  int64_t physics_step = 0;
  double time_s = 0.0;
  RunEventKind kind = RunEventKind::notice;
  int vehicle = -1;  // −1: fleet-wide
  int other = -1;    // collisions: the obstacle index or the second vehicle; pop-ups: obstacle
  CollisionWith other_kind = CollisionWith::none;  // collisions and crashes
  double depth_m = 0.0;  // collisions: penetration depth at the first sample
  // crashes: |v_vehicle − v_other| and FCL's signed clearance of the pair (negative: penetration;
  // the ground: z − r, exact) at the pose Bullet found the contact at (the start of the step)
  double relative_speed_mps = 0.0;
  double fcl_clearance_m = 0.0;
  std::string detail;
};

// One crash (solid world, docs/cosim.md "Crashes"): the first contact of a vehicle in Bullet. From
// then on its motors are off, it falls, and it is out of the mission (the controller is told).
struct CrashRecord {
  int vehicle = -1;
  CollisionWith with_kind = CollisionWith::none;
  int with = -1;                  // obstacle index or the other vehicle; −1: the ground
  int64_t physics_step = 0;       // the step whose solver answered the contact
  double time_s = 0.0;            // its end
  double relative_speed_mps = 0;  // at the contact pose (the step's start)
  double fcl_clearance_m = 0;     // FCL at the contact pose (ground: z − r)
  double bullet_distance_m = 0;   // Bullet's smallest contact distance (same pose)
  double impulse_Ns = 0;          // the normal impulse Bullet's solver applied in the step
  Eigen::Vector3d position_W_m = Eigen::Vector3d::Zero();  // the vehicle at the contact pose
};

struct SolveLogRow {
  int vehicle = -1;
  int64_t tick = 0;
  solver::MiqpStatus status = solver::MiqpStatus::error;
  int64_t nodes = 0;
  double solve_time_s = 0.0;
  double build_time_s = 0.0;
  double cost = 0.0;
  int disjunctions = 0;
};

struct CommandLogRow {
  int64_t tick = 0;
  int vehicle = 0;
  Eigen::Vector3d command_m = Eigen::Vector3d::Zero();
};

struct KickLogRow {
  int64_t tick = 0;
  int vehicle = 0;
  Eigen::Vector3d kick_m = Eigen::Vector3d::Zero();
};

// One plan of plans.csv: the predicted positions of a solve that produced a plan (world frame;
// planar runs at their altitude), what the viewer draws at each controller tick.
struct PlanLogRow {
  int64_t tick = 0;  // the tick of the solve
  int vehicle = 0;
  std::vector<double> t_s;                  // the time each point is planned for, N+1
  std::vector<Eigen::Vector3d> position_m;  // N+1 predicted positions, W
  double hover_box_m = 0.0;  // half-width of the terminal hover box (∞-norm); 0: none
};

struct TrajectorySample {
  int64_t physics_step = 0;
  std::vector<sim::VehicleState> states;
};

// One row of clearances.csv: a vehicle at a trajectory sample (the same physics steps as
// trajectory.csv), what the time-series plots need that the other logs do not hold.
struct ClearanceLogRow {
  int64_t physics_step = 0;
  int vehicle = 0;
  // ‖p_i − p_leader − offset_i‖ in the group the controller flies at the sample (the summary's
  // formation error is the mean / max of these); NaN for a leader or a vehicle in no group
  double formation_error_m = std::numeric_limits<double>::quiet_NaN();
  int nearest_vehicle = -1;  // the closest other vehicle (sphere clearance); −1: no other vehicle
  double nearest_vehicle_clearance_m = std::numeric_limits<double>::infinity();  // FCL, signed
  // FCL signed clearance to each obstacle, in order; +inf when the vehicle's sphere is more than
  // kClearanceLogRange_m from the obstacle's bounding box (not measured: far, and a 100-vehicle
  // fleet among 20 obstacles would otherwise spend more time here than in the physics)
  std::vector<double> obstacle_clearance_m;
};
inline constexpr double kClearanceLogRange_m = 5.0;

// The controller's constraint tightening of one vehicle at tick 0 (controller.md §6), as numbers:
// what the summary's robustness lines say in words.
struct TighteningFigures {
  std::string vehicle;
  std::vector<double> step_s;             // its prediction steps
  std::vector<double> position_margin_m;  // m_t, ∞-norm, t = 0..N (zeros when nominal)
  double d_safe_tightened_m = 0.0;        // d_safe + 2·m_N
};

struct TargetResult {
  std::string vehicle;
  Eigen::VectorXd position_m;
  double tolerance_m = 0.0;
  double deadline_s = 0.0;
  std::optional<double> reached_s;  // first time within tolerance
  bool reached_in_time = false;
  double final_distance_m = 0.0;
  double min_distance_m = 0.0;
};

struct PairMinimum {
  std::string a, b;            // vehicle names / obstacle name
  double min_clearance_m = 0;  // FCL signed clearance (negative: penetration)
  bool exact = false;          // false: a lower bound (never narrowphased, so it stayed far)
  double time_s = 0;
};

// What the summary reports; computed from the logs at the end of a run.
// What the scenario's faults did (docs/cosim.md "Faults"); in summary.json only when it has any.
struct FaultMetrics {
  struct RotorFailure {
    int vehicle = -1;
    int rotor = 0;
    double factor = 0.0;
    double time_s = 0.0;
  };
  std::vector<RotorFailure> rotor_failures;  // the rotor faults that happened (probability drawn)
  int64_t noisy_measurements = 0;            // controller measurements with noise or bias added
  // radio: the controller's counts (controller/plan_mailbox.h RadioStats) and the channel's
  int64_t broadcasts = 0;
  int64_t link_sends = 0;    // (broadcast, receiver) pairs handed to the channel
  int64_t lost = 0;          // by radio_loss
  int64_t out_of_range = 0;  // by radio_range (and not lost before)
  int64_t delayed = 0;       // delivered with a delay > 0
  int64_t stale_views = 0;
  int64_t max_stale_ticks = 0;
  // the commit protocol (docs/robust_design.md §8): pending plans committed and aborted
  int64_t commits = 0;
  int64_t aborts_missing = 0;   // a relevant vehicle's message had not arrived
  int64_t aborts_conflict = 0;  // not clear of (or out of range of) a relevant vehicle's plan
};

struct RunMetrics {
  int64_t collisions = 0;  // FCL contact episodes
  int64_t vehicle_obstacle_collisions = 0;
  int64_t vehicle_vehicle_collisions = 0;
  double max_penetration_m = 0.0;
  double min_clearance_vehicle_vehicle_m = 0.0;      // +inf if one vehicle
  double min_clearance_vehicle_obstacle_m = 0.0;     // +inf if no obstacles
  bool min_clearance_vehicle_vehicle_exact = false;  // false: no pair came within the FCL
  bool min_clearance_vehicle_obstacle_exact =
      false;  //   broadphase cutoff; the value is a lower bound
  std::vector<PairMinimum> pair_minima;
  double formation_error_mean_m = 0.0;  // ‖p_i − p_leader − offset_i‖ over wingmen and samples
  double formation_error_rms_m = 0.0;
  double formation_error_max_m = 0.0;
  double formation_error_final_m = 0.0;  // mean over wingmen at the end
  std::vector<CrashRecord> crashes;      // in order (solid world)
  std::vector<TargetResult> targets;
  bool all_targets_reached = true;
  int64_t solves = 0;
  int64_t infeasible_solves = 0;  // status infeasible / node_limit_no_feasible / error
  int64_t node_limit_solves = 0;
  double solve_time_median_s = 0.0, solve_time_p99_s = 0.0, solve_time_max_s = 0.0;
  int64_t ground_truth_uncertified_steps = 0;
  int64_t autopilot_refused_steps = 0;
  double wall_time_s = 0.0;
  double sim_time_s = 0.0;
  double real_time_factor = 0.0;  // sim time / wall time
  double cpu_time_s = 0.0;        // process CPU time over the run (std::clock)
  double real_time_factor_cpu =
      0.0;                      // sim time / CPU time (what the code costs on a loaded machine)
  std::string trajectory_hash;  // FNV-1a 64 over every physics step's state, hex
  bool success = false;         // the scenario's criteria all met
  std::vector<std::string> failures;  // which criteria failed
  // spectral radius of the monodromy matrix of the initial update sequence (B.6)-(B.7); filled by
  // run_scenario (NaN when not computed)
  double monodromy_spectral_radius = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::string> robustness;  // CoSimulation::robustness_lines() at tick 0 (run_scenario)
  std::vector<TighteningFigures> tightening;  // CoSimulation::tightening() at tick 0 (run_scenario)
  bool interrupted = false;                   // stopped before duration_s (figures are up to then)
  FaultMetrics faults;
};

// FCL signed clearances at the current poses (metres, negative = penetration): the same
// narrowphase as the ground truth's step, evaluated now (CoSimulation::clearances).
struct Clearances {
  Eigen::MatrixXd vehicle_obstacle_m;  // vehicles x obstacles
  Eigen::MatrixXd vehicle_vehicle_m;   // vehicles x vehicles, symmetric, +inf on the diagonal
};

// Called every frame period (outputs.fps) with the scene of that instant.
using FrameHook = std::function<void(const render::SceneSnapshot&)>;
// Called with progress lines (already formatted, no newline).
using ProgressHook = std::function<void(const std::string&)>;

class CoSimulation {
 public:
  // Builds the world, the ground truth and the controller. Throws std::invalid_argument if a part
  // refuses the configuration (the message names it); after that nothing throws.
  explicit CoSimulation(const Scenario& scenario);
  ~CoSimulation();
  CoSimulation(const CoSimulation&) = delete;
  CoSimulation& operator=(const CoSimulation&) = delete;

  void set_frame_hook(FrameHook hook, double fps);
  void set_progress_hook(ProgressHook hook);

  // One physics step (the tick's work first when a tick starts at this step). False when done.
  bool step();
  // All remaining steps, then the metrics.
  const RunMetrics& run();
  // Ends the run here (before duration_s): the metrics are computed from what was simulated;
  // nothing steps after it (done() is then true).
  void stop();
  bool done() const;
  int64_t physics_step() const;
  double time_s() const;

  // --- The step API (python/, docs/python.md): a run driven one controller tick at a time, with
  // the commands optionally coming from outside the controller. A tick boundary is the instant
  // just before a tick's controller runs: the tick's position kicks are already applied, so the
  // states there are what the controller measures. Stepping tick by tick and letting the
  // controller command is bit-identical to step()/run(); so is forwarding its commands.

  // Brings a fresh simulation to its first tick boundary (the initial sample, tick 0's kicks).
  // Idempotent; step_tick() and the calls below do it themselves.
  void prepare_tick();
  // The current tick's commands (the controller's, or those of set_external_commands), its
  // physics steps up to the next tick boundary, and that tick's kicks. False when the run has
  // ended (then nothing is done). From inside a tick (after step()), finishes that tick.
  bool step_tick();
  // True at a tick boundary (always between step_tick() calls; not after a step() inside a tick).
  bool at_tick_boundary() const;
  int64_t tick() const;  // the tick about to run (at a boundary) or running
  // The controller's commands for the tick about to run, one per vehicle (dims coordinates): its
  // new command where it gave one, else the one the vehicle holds. Runs the controller's on_tick
  // now (once per tick; solves and events are logged as in a run); unless set_external_commands
  // replaces them, these are what the tick flies. Throws std::logic_error when the run has ended
  // or the simulation is inside a tick.
  std::vector<Eigen::VectorXd> controller_commands();
  // Fly the tick about to run with these position commands (one per vehicle, dims coordinates;
  // planar: flown at altitude_m) instead of the controller's, which is then not consulted unless
  // controller_commands() was called. Ground truth, kicks, wind and logs are unchanged; a command
  // enters commands() when it differs from what the vehicle held. Throws std::invalid_argument
  // naming the vehicle and value for a wrong count, size or a non-finite value (nothing changes
  // then), std::logic_error when the run has ended or the simulation is inside a tick.
  void set_external_commands(const std::vector<Eigen::VectorXd>& commands);
  int64_t external_command_ticks() const;  // ticks flown on set_external_commands so far
  Clearances clearances() const;           // FCL, at the current poses
  std::string trajectory_hash() const;     // of the steps so far (metrics() at the end)

  const Scenario& scenario() const;
  const RunMetrics& metrics() const;                        // final after run()
  const std::vector<TrajectorySample>& trajectory() const;  // decimated, plus the last step
  const std::vector<RunEvent>& events() const;
  const std::vector<SolveLogRow>& solves() const;
  const std::vector<CommandLogRow>& commands() const;
  const std::vector<KickLogRow>& kicks() const;
  const std::vector<ClearanceLogRow>& clearance_log() const;  // one row per vehicle per sample
  const std::vector<PlanLogRow>& plan_log() const;  // every new plan of a solve with a solution
  // The scene at the current instant (what the frame hook receives).
  render::SceneSnapshot snapshot() const;
  // The static part of figures: obstacles (as FigureObstacle data) and targets.
  std::vector<std::shared_ptr<const geometry::TriangleMesh>> obstacle_meshes() const;
  std::vector<Eigen::Vector3d> all_targets_m() const;  // every target any group had, in order
  // Now: every vehicle's state, and the controller's groups (empty without a controller). What
  // the run's figure snapshots record at outputs.snapshots_s.
  std::vector<sim::VehicleState> states() const;
  std::vector<controller::FormationTree> formation() const;
  // The figure's formation snapshots taken so far, at snapshot_times(scenario()) (cosim/run.h)
  // as the run passed them, however it is driven (run(), step(), the step API).
  const std::vector<render::FigureSnapshot>& figure_snapshots() const;
  // The controller's robustness figures at tick 0 (controller.md §6: tightening margins per
  // prediction step, tightened d_safe, Schur check of A + ΔA + BK), one line per vehicle; empty
  // without an MPC.
  std::vector<std::string> robustness_lines();
  // The same figures as numbers (the margins and tightened d_safe); empty without an MPC.
  std::vector<TighteningFigures> tightening();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The trajectory hash: FNV-1a 64 over the raw bytes of every vehicle's position, quaternion and
// velocity at every physics step (update one state at a time).
struct TrajectoryHasher {
  uint64_t h = 1469598103934665603ULL;
  void add(const sim::VehicleState& s);
  std::string hex() const;
};

}  // namespace skein::cosim
