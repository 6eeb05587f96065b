// Internal to cosim/: the state one CoSimulation keeps, shared by its rooms (not installed).
//   cosim.cc          — set-up (world, FCL, controller) and the loop: steps, ticks, kicks, commands
//   cosim_metrics.cc  — what the summary reports: samples, targets, formation error, the criteria
//   cosim_snapshot.cc — the scene handed to the renderer every frame
#pragma once

#include <chrono>
#include <ctime>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "controller/formation_controller.h"
#include "cosim/cosim.h"
#include "geometry/ground_truth.h"
#include "sim/world.h"

namespace skein::cosim {

struct CoSimulation::Impl {
  Scenario sc;
  sim::World world;
  std::unique_ptr<geometry::GroundTruth> gt;
  std::vector<geometry::ConvexPolytope> obstacles_W;
  std::unique_ptr<controller::FormationController> ctrl;
  std::mt19937_64 rng;
  // faults (docs/cosim.md "Faults"): one RNG stream per `faults:` entry, apart from the kicks'
  std::vector<std::mt19937_64> fault_rng;
  std::vector<bool> rotor_fires;  // per entry: the rotor fault happens in this run
  bool measurement_faults = false, radio_faults = false;
  std::vector<sim::VehicleState> tick_states;  // true states at the tick (radio range)
  FaultMetrics fault_metrics;
  int dims = 2;
  int n = 0;
  int64_t step = 0;  // physics steps done

  std::vector<Eigen::Vector3d> commands_W;
  std::vector<bool> popup_detected;  // per obstacle, from the controller's events
  // solid world: crashes (a vehicle's first contact in Bullet), the states each step started from
  // (after kicks: the poses Bullet finds contacts at)
  bool solid = true;
  std::vector<bool> crashed;
  std::vector<CrashRecord> crashes;
  std::vector<sim::VehicleState> pre_step;
  // the figure's formation snapshots (snapshot_times), taken as the run passes their times
  std::vector<double> snapshot_times_s;
  std::size_t next_snapshot = 0;
  std::vector<render::FigureSnapshot> snapshots;

  // logs
  std::vector<TrajectorySample> trajectory;
  std::vector<RunEvent> events;
  std::vector<SolveLogRow> solves;
  std::vector<CommandLogRow> commands_log;
  std::vector<KickLogRow> kicks_log;
  std::vector<ClearanceLogRow> clearance_log;
  // the obstacles' world boxes (min, max corner): clearances.csv measures an obstacle only when
  // the vehicle's sphere is within kClearanceLogRange_m of its box
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> obstacle_boxes_W;
  std::vector<std::vector<Eigen::Vector3d>> trails;
  std::vector<int64_t> trail_steps;
  TrajectoryHasher hasher;
  std::vector<TargetResult> target_results;
  double ferr_sum = 0, ferr_sq = 0, ferr_max = 0;
  int64_t ferr_count = 0;
  double ferr_last = 0;
  int64_t uncertified_steps = 0;
  int64_t collisions_so_far = 0;
  int64_t infeasible_so_far = 0;
  std::string last_infeasible_note;

  std::optional<render::Box3> framing;
  FrameHook frame_hook;
  double fps = 0;
  int64_t next_frame = 0;
  ProgressHook progress;
  std::chrono::steady_clock::time_point wall_start;
  std::clock_t cpu_start = 0;
  bool started = false;
  double last_progress_wall = 0;
  int last_progress_decile = 0;
  RunMetrics metrics;
  bool finished = false;

  // a tick's work is split at its boundary (the step API stops there): kicks, then the commands
  int64_t prepared_tick = -1;    // the tick whose kicks have been applied
  int64_t controller_tick = -1;  // the tick whose controller ran (its commands pending below)
  std::vector<std::pair<int, Eigen::VectorXd>> pending_commands;
  int64_t external_tick = -1;  // the tick set_external_commands was given for
  std::vector<Eigen::VectorXd> external_commands;
  int64_t external_ticks = 0;

  explicit Impl(const Scenario& s);

  // cosim.cc
  double now_s() const { return static_cast<double>(step) * sc.physics_step_s; }
  void add_event(RunEventKind kind, int vehicle, const std::string& detail, int other = -1);
  Eigen::VectorXd measured_x(const sim::VehicleState& s) const;
  // faults: set-up (draws, the plan channel), the tick's rotor faults, what the controller measures
  void setup_faults();
  void apply_rotor_faults(int64_t tick);
  Eigen::VectorXd faulty_measurement(int i, const sim::VehicleState& s, int64_t tick);
  controller::PlanDelivery radio(int sender, int receiver, int64_t tick);
  void set_command(int i, const Eigen::VectorXd& u, int64_t tick);
  void start();                       // the first call: wall clock, ground truth at step 0, sample
  void prepare_tick();                // at a boundary: the tick's kicks (once)
  void run_controller(int64_t tick);  // the controller's on_tick (once), logs, pending commands
  void command_tick(int64_t tick);    // the tick's commands to the autopilots
  void require_boundary(const char* what) const;
  void apply_kicks(int64_t tick);
  void record_collisions(const geometry::StepReport& rep);
  void record_crashes();
  void crash(int i, const sim::Contact& c, CollisionWith with_kind, int with);
  void frame();
  void report_progress(bool force);
  bool do_step();

  // cosim_metrics.cc
  void init_targets();
  void record_sample(const std::vector<sim::VehicleState>& states);
  ClearanceLogRow clearance_row(const std::vector<sim::VehicleState>& states, int i) const;
  void update_targets(const std::vector<sim::VehicleState>& states);
  void finish();

  // cosim_snapshot.cc
  render::Box3 compute_framing() const;
  render::SceneSnapshot make_snapshot() const;
  void take_snapshots();
};

}  // namespace skein::cosim
