// Internal to cosim/: the state one CoSimulation keeps, shared by its rooms (not installed).
//   cosim.cc           — set-up (world, FCL, controller) and the loop: steps, ticks, kicks,
//   commands cosim_crashes.cc   — the solid world's crashes: Bullet's contacts → crash records and
//   events cosim_step_api.cc  — the step API: tick by tick, the controller's or external commands
//   cosim_metrics.cc   — what the summary reports: samples, targets, formation error, the criteria
//                        (its running sums: MetricsAccumulator, cosim_metrics.h)
//   cosim_snapshot.cc  — the scene handed to the renderer every frame
// and its parts: the faults (FaultInjector, fault_injector.h), the logs (LogSink, log_sink.h).
#pragma once

#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "controller/formation_controller.h"
#include "cosim/cosim.h"
#include "cosim/cosim_metrics.h"
#include "cosim/fault_injector.h"
#include "cosim/log_sink.h"
#include "geometry/ground_truth.h"
#include "sim/world.h"

namespace skein::cosim {

struct CoSimulation::Impl {
  Scenario sc;
  sim::World world;
  std::unique_ptr<geometry::GroundTruth> gt;
  std::vector<geometry::ConvexPolytope> obstacles_W;
  // the obstacles' world boxes (min, max corner): clearances.csv measures an obstacle only when
  // the vehicle's sphere is within kClearanceLogRange_m of its box
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> obstacle_boxes_W;
  std::unique_ptr<controller::FormationController> ctrl;
  std::mt19937_64 rng;  // the position kicks'
  FaultInjector faults;
  LogSink logs;
  std::vector<int64_t> logged_plan_start;  // per vehicle: start tick of its last plans.csv plan
  MetricsAccumulator acc;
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
  struct FigureSnapshots {
    std::vector<double> times_s;
    std::size_t next = 0;
    std::vector<render::FigureSnapshot> taken;
  } figure;
  // the frame hook's schedule and what the renderer's scene needs beyond the state
  struct Frames {
    FrameHook hook;
    double fps = 0;
    int64_t next = 0;
    std::optional<render::Box3> framing;
    std::vector<std::vector<Eigen::Vector3d>> trails;  // per vehicle, at the trajectory samples
    std::vector<int64_t> trail_steps;
  } frames;
  struct Progress {
    ProgressHook hook;
    double last_wall = 0;
    int last_decile = 0;
  } progress;

  bool started = false;
  RunMetrics metrics;
  bool finished = false;

  // a tick's work is split at its boundary (the step API stops there): kicks, then the commands
  struct TickWork {
    int64_t prepared = -1;    // the tick whose kicks have been applied
    int64_t controller = -1;  // the tick whose controller ran (its commands pending below)
    std::vector<std::pair<int, Eigen::VectorXd>> pending_commands;
    int64_t external_tick = -1;  // the tick set_external_commands was given for
    std::vector<Eigen::VectorXd> external_commands;
    int64_t external_ticks = 0;
  } tick_work;

  explicit Impl(const Scenario& s);

  // cosim.cc
  double now_s() const { return static_cast<double>(step) * sc.physics_step_s; }
  void add_event(RunEventKind kind, int vehicle, const std::string& detail, int other = -1);
  Eigen::VectorXd measured_x(int i, const sim::VehicleState& s) const;
  void set_command(int i, const Eigen::VectorXd& u, int64_t tick);
  void start();                       // the first call: wall clock, ground truth at step 0, sample
  void prepare_tick();                // at a boundary: the tick's rotor faults and kicks (once)
  void run_controller(int64_t tick);  // the controller's on_tick (once), logs, pending commands
  void command_tick(int64_t tick);    // the tick's commands to the autopilots
  void log_new_plans(int64_t tick, const std::vector<controller::SolveRecord>& solves);
  void require_boundary(const char* what) const;
  void apply_rotor_faults(int64_t tick);
  void apply_kicks(int64_t tick);
  void record_collisions(const geometry::StepReport& rep);
  void frame();
  void report_progress(bool force);
  bool do_step();

  // cosim_crashes.cc
  void record_crashes();
  void crash(int i, const sim::Contact& c, CollisionWith with_kind, int with);

  // cosim_metrics.cc
  void record_sample(const std::vector<sim::VehicleState>& states);
  // vehicle i's row; `nearest` its closest other vehicle by the spheres' gap (nearest_vehicles)
  ClearanceLogRow clearance_row(const std::vector<sim::VehicleState>& states, int i,
                                int nearest) const;
  // every vehicle's closest other vehicle by the spheres' gap ‖p_j − p_i‖ − r_i − r_j, the lowest
  // index on ties, −1 when alone
  std::vector<int> nearest_vehicles(const std::vector<sim::VehicleState>& states) const;
  void update_targets(const std::vector<sim::VehicleState>& states);
  void finish();

  // cosim_snapshot.cc
  render::Box3 compute_framing() const;
  render::SceneSnapshot make_snapshot() const;
  void take_snapshots();
};

}  // namespace skein::cosim
