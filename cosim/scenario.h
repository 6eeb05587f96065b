// A scenario as plain, validated data (architecture.md: "a scenario is data"). Loaded once from a
// YAML file (docs/scenarios.md documents the schema), with a named variant and `--set` overrides
// applied to the YAML tree BEFORE validation, so every value goes through the same checks.
//
// Errors are std::invalid_argument with the message "<file>[ (variant V | --set k=v)]: <field
// path>: <what is wrong>, got <value>", e.g.
//   scenarios/case1.yaml: controller.horizon: must be >= 1, got 0
// Unknown keys are errors. Nothing in this header depends on Bullet, FCL or YAML; the controller's
// part of a scenario IS the controller's own configuration (controller/controller_config.h).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "controller/controller_config.h"
#include "controller/obstacle.h"
#include "core/stop.h"
#include "geometry/decompose.h"
#include "geometry/mesh.h"
#include "geometry/polytope.h"
#include "sim/aero.h"
#include "sim/autopilot.h"
#include "sim/disturbance.h"
#include "sim/quadrotor.h"

namespace skein::cosim {

struct VehicleConfig {
  std::string name;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // planar: z = altitude_m
  double yaw_rad = 0.0;
  // `vehicles_from:` the Crazyswarm2 robot (crazyflies.yaml) whose initial_position this vehicle
  // starts at; "" when the scenario gives position_m
  std::string robot;
  std::string preset = "crazyflie2";  // sim/quadrotor.h preset name
  sim::QuadrotorParams quadrotor;     // the preset with the file's overrides
  sim::AutopilotParams autopilot;     // defaults with the file's overrides
  double radius_m = 0.0;  // FCL sphere radius; 0 in the file = the preset's bounding radius
  double margin_m = 0.1;  // added to radius_m for the MPC's r_v (eq. (25))
  // What the controller knows of this vehicle: its model of the autopilot's outer loop
  // (controller.md §2; defaults: the autopilot's x-axis gains), r_v = radius_m + margin_m and H_i.
  // Filled at load; name and radius_m are kept in step with the fields above.
  controller::VehicleSpec controller;
};

struct ObstacleConfig {
  std::string name;
  std::string mesh;                 // as written in the file
  std::filesystem::path mesh_path;  // resolved: relative to the scenario file, else to assets/
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy_rad = Eigen::Vector3d::Zero();  // roll, pitch, yaw (applied z·y·x)
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  bool known_in_advance = true;  // false: pop-up, known inside the detection range (eq. (27))
  // `pieces`: "bodies" (default) — a file holding several separate closed bodies (a gate's posts
  // and beam) becomes one obstacle per body, named "<name>#1", "#2", ... with piece_of = name, each
  // convex (or its own hull), so the union stays the authored shape; "hull" — the whole file is
  // replaced by one convex hull (as a single body always is when it is not convex).
  // "decompose": as "bodies", and a body that is one connected non-convex closed surface (an L, a
  // fused gate frame) is cut into exact convex pieces (geometry/decompose.h), at most
  // `max_pieces` of them, else refused; "bodies": such a body is replaced by its hull (what
  // "bodies" always did). Without `pieces` (the default since issue 24's decomposition): cut into
  // exact pieces where that works, else (a scanned rock, a torus: decompose_if_exact) into at most
  // `max_pieces` convex pieces that contain it (an approximate decomposition: the same cuts, most
  // concave part first; the controller avoids the pieces, the ground truth checks the exact
  // parts, exact_part_W below), with a warning that says why and how much volume it gives away;
  // the body's hull only where even that fails. `pieces: approximate` is that default, named.
  bool split_bodies = true;
  bool decompose = true;
  bool decompose_if_exact = true;  // the default: a body that cannot be cut exactly is approximated
  std::size_t max_pieces = 32;
  // The approximate decomposition's concavity threshold (metres, world frame): a part whose hull
  // lies within this of it everywhere is not cut further (geometry::ConvexDecompositionOptions::
  // concavity_m). 0 (the default): cut to max_pieces, the least clearance given away.
  double concavity_m = 0.0;
  std::string piece_of;  // the obstacle as written in the file, when this is one of its pieces
  // for a piece of a decomposed body: "body 1 of 1 cut into 3 exact convex pieces ..." (check)
  std::string decomposition;
  // Filled at load (LoadOptions::check_meshes): the convex mesh in its own frame, as loaded, and
  // the obstacle in the world frame (pose and scale applied).
  // mesh_B is what figures and videos draw: the convex mesh, or for a piece of an approximate
  // decomposition its exact (non-convex) part.
  std::shared_ptr<const geometry::TriangleMesh> mesh_B;
  std::shared_ptr<const geometry::ConvexPolytope> polytope_W;
  // A piece of an approximate decomposition only: its part of the body in the world frame, a
  // closed non-convex surface inside polytope_W. The FCL ground truth checks it (an FCL BVH
  // model) instead of polytope_W, so a collision is one with the body as authored; the
  // controller, the solid world's contact and the visibility tests use polytope_W (conservative).
  std::shared_ptr<const geometry::TriangleMesh> exact_part_W;
  // Every piece of an approximate decomposition: the controller adds the axis-aligned supporting
  // faces (controller.bevel_faces, for this obstacle only). Plane cuts through a curved body leave
  // thin wedges whose face-by-face inflation reaches metres along the wedge's edge (a ring gate's
  // opening closed that way: measured, docs/geometry.md); the bevels cut those spikes back.
  bool bevel_faces = false;
  std::vector<std::string> mesh_warnings;  // e.g. "hulled: volume grew 12%"

  // R_WB of rpy_rad (z·y·x), and points of the mesh's own frame placed in the world (scaled,
  // rotated, moved): the one placement every user of the obstacle applies
  Eigen::Matrix3d rotation() const;
  std::vector<Eigen::Vector3d> to_world(const std::vector<Eigen::Vector3d>& p_B_m) const;
};

struct KickConfig {
  bool enabled = false;
  double bound_m = 0.0;               // each kicked axis gets U(−bound, bound)
  std::vector<int> axes;              // 0 = x, 1 = y, 2 = z
  int64_t every_ticks = 3;            // period in controller ticks
  int64_t start_tick = 1;             // first kick (ticks); kicks land just before a tick's solves
  std::vector<std::string> vehicles;  // empty: all
};

struct DisturbanceConfig {
  uint64_t seed = 1;
  KickConfig kicks;
  // `disturbances.wind`: the world's own parameters (sim/disturbance.h), the same for every
  // vehicle; its turbulence (sim/aero.h) comes from the file's sigma_mps / scale_length_m, or from
  // wind_at_6m_mps and altitude_m through MIL-F-8785C's low-altitude formulas, and then
  // `turbulence_source` says so, for the description.
  sim::WindParams wind;
  std::string turbulence_source;
};

// `faults:` (docs/cosim.md "Faults"): seeded and scheduled faults, each entry one of these kinds.
// Times are whole ticks [start_tick, end_tick) (end_tick −1: to the end of the run); every entry
// draws from its own RNG stream, seeded from disturbances.seed and the entry's index, so a fault
// never changes the kicks, the wind or another fault's draws.
enum class FaultKind {
  rotor,  // a rotor delivers `factor` of its thrust (sim::World::set_rotor_thrust_factor)
  measurement_noise,  // uniform noise |n_a| ≤ bound on the position and velocity the controller
                      // gets
  measurement_bias,   // a constant offset on them
  radio_delay,        // a broadcast plan is usable `delay_ticks` ticks later than without the fault
  radio_loss,         // a broadcast plan is lost on a link with `probability`
  radio_range,   // a broadcast plan is lost on a link whose ends are further apart than range_m
  clock_offset,  // the vehicles date their messages and plans `offset_ticks` ticks off the others'
};
const char* to_string(FaultKind kind);
bool is_radio(FaultKind kind);

struct FaultConfig {
  FaultKind kind = FaultKind::rotor;
  std::string field;  // "faults[3]": what messages and notes call it
  int64_t start_tick = 0;
  int64_t end_tick = -1;  // exclusive; −1: never ends
  // rotor and measurement faults: the vehicles it applies to (rotor: exactly one); radio faults:
  // the senders (`from`). Empty: every vehicle.
  std::vector<int> vehicles;
  std::vector<int> receivers;  // radio faults (`to`); empty: every vehicle
  // rotor
  int rotor = 0;
  double factor = 0.0;       // the share of thrust left, [0, 1]
  double probability = 1.0;  // rotor: that the failure happens in this run; radio_loss: per link
                             // per broadcast
  // measurement (planar: x, y used): noise bounds (≥ 0) or bias (any sign)
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  // radio
  int64_t delay_ticks = 0;
  double range_m = 0.0;
  int64_t offset_ticks = 0;  // clock_offset: what the vehicles' clocks read minus the common tick

  bool active_at(int64_t tick) const {
    return tick >= start_tick && (end_tick < 0 || tick < end_tick);
  }
  bool applies_to(int vehicle) const;
  bool applies_to_link(int sender, int receiver) const;
};

struct TargetCriterion {
  std::string vehicle;
  Eigen::VectorXd position_m;  // dims
  double tolerance_m = 0.5;
  double deadline_s = 0.0;
};

struct SuccessCriteria {
  std::vector<TargetCriterion> targets;
  bool expect_collisions = false;      // false: zero FCL collisions expected
  bool expect_crashes = false;         // false: no vehicle expected to crash (solid world)
  bool expect_infeasible = false;      // true: the run is expected to report infeasible solves
  bool expect_targets_reached = true;  // false: the targets are reported, and expected to be missed
};

// `physics.obstacles` (docs/sim.md "Solid world"): solid — obstacles are static Bullet bodies (the
// same polytopes FCL and the controller use), the ground z = 0 is a plane, vehicles collide with
// them and with each other, and a contact is a crash; ghost — nothing collides in Bullet (the
// world before issue 13; FCL still measures everything), for analysis.
enum class ObstacleMode { solid, ghost };
const char* to_string(ObstacleMode mode);
// The ground plane of a solid world (z up; the renderer's ground grid is drawn there too).
inline constexpr double kGroundZ_m = 0.0;

// `physics.aero` (docs/sim.md "Aerodynamic interaction"): each effect off unless the file
// switches it on. The ground effect's ground is kGroundZ_m, in solid and ghost worlds alike (it is
// aerodynamics, not a collision).
struct AeroConfig {
  sim::DownwashParams downwash;           // model gym_pybullet_drones
  sim::GroundEffectParams ground_effect;  // model cheeseman_bennett
};

enum class CameraKind { top, perspective };
struct OutputSettings {
  bool video = false;
  int fps = 30;
  int width_px = 1280, height_px = 720;
  CameraKind camera = CameraKind::top;
  int trajectory_every_steps = 10;  // trajectory.csv decimation (physics steps)
  double trail_s = 0.0;             // trail length in the video (0: whole run)
  // The figure's formation snapshots (the vehicles joined along their formation's links, the
  // time written beside them). Unset: at 1/4, 1/2 and 3/4 of the run; empty: none.
  std::optional<std::vector<double>> snapshots_s;
  // Time marks along every trail, labelled on the first vehicle's. Unset: a round step giving
  // at most 10 marks; 0: none.
  std::optional<double> time_marks_s;
};

struct Scenario {
  std::string name;
  std::string description;
  std::string variant;                     // "" when the base
  std::vector<std::string> variant_names;  // every variant the file defines
  std::vector<std::string> overrides;      // the --set overrides applied, in order ("key=value")
  std::vector<std::string> notes;          // what the loader accepted but a user should hear of
  std::filesystem::path file;
  std::filesystem::path assets_dir;
  std::filesystem::path vehicles_from;  // the crazyflies.yaml the starts came from, "" if none
  int dims = 2;                         // 2: planar at altitude_m; 3: full 3D
  double altitude_m = 1.0;
  double physics_step_s = 0.0025;
  ObstacleMode obstacle_mode = ObstacleMode::solid;  // physics.obstacles
  AeroConfig aero;                                   // physics.aero
  int64_t steps_per_tick = 40;                       // tick_s / physics_step_s, exact (validated)
  double duration_s = 10.0;
  int64_t total_steps = 4000;  // duration_s / physics_step_s, rounded (validated exact)
  Eigen::Vector3d workspace_min_m = Eigen::Vector3d::Constant(-100);
  Eigen::Vector3d workspace_max_m = Eigen::Vector3d::Constant(100);
  std::vector<VehicleConfig> vehicles;
  std::vector<ObstacleConfig> obstacles;
  // The controller's configuration, filled directly by the loader (controller_config.h is the one
  // description: scheme, sequence, horizon, weights, limits, robustness, groups, timeline).
  controller::ControllerConfig controller;
  // controller.robust's W as the file gives it (controller.disturbance is built from these): what
  // `skein check` varies to say which w̄ would fit (cosim.cc w_bar_hint)
  struct RobustW {
    double w_bar_m = 0.0, residual_p_m = 0.0, residual_v_mps = 0.0, residual_a_mps2 = 0.0;
    int kick_lag_ticks = 0;
  } robust_w;
  // Every target the file names (groups' and the timeline's), in order, world frame (planar: at
  // altitude_m): what the pictures mark. A group without a target holds at its leader's start.
  std::vector<Eigen::Vector3d> targets_m;
  DisturbanceConfig disturbances;
  std::vector<FaultConfig> faults;  // `faults:`; empty: the run of a healthy fleet
  SuccessCriteria success;
  OutputSettings outputs;

  int vehicle_index(const std::string& name) const;  // −1 if absent
  std::vector<std::string> vehicle_names() const;
  std::vector<controller::VehicleSpec> controller_vehicles() const;
  // Planar runs: the vehicles fly in the band altitude_m ± this (the largest r_v = radius +
  // margin); the controller avoids each obstacle's footprint over the band (controller/obstacle.h).
  double planar_band_half_height_m() const;
  // Obstacle i as the controller sees it (controller/obstacle.h: its footprint in planar runs,
  // the bevels, the bounded polytope of controller.obstacle_max_faces). Needs the meshes loaded.
  controller::ObstacleSpec controller_obstacle(std::size_t i) const;
  double tick_s() const { return controller.tick_s; }
};

// The obstacle meshes a process has loaded, by file (path, size, modification time) and the
// options that shape the pieces: `skein check` and a sweep's validation load one file once per
// variant and grid point, and a 100 k-face body's decomposition takes seconds. Hand one to every
// load_scenario call that may share meshes (LoadOptions::mesh_cache); a file that changes on disk
// is loaded again. Not thread-safe: one loader at a time.
class MeshCache {
 public:
  struct Key {
    std::string path;
    std::uintmax_t size = 0;
    std::int64_t mtime_ns = 0;
    bool split_bodies = true, decompose = true, decompose_if_exact = true;
    std::size_t max_pieces = 0;
    double concavity = 0.0;  // in the file's units (ObstacleConfig::concavity_m / scale)
    friend bool operator<(const Key& a, const Key& b) {
      return std::tie(a.path, a.size, a.mtime_ns, a.split_bodies, a.decompose, a.decompose_if_exact,
                      a.max_pieces, a.concavity) <
             std::tie(b.path, b.size, b.mtime_ns, b.split_bodies, b.decompose, b.decompose_if_exact,
                      b.max_pieces, b.concavity);
    }
  };
  const std::vector<geometry::MeshPiece>* find(const Key& key) const;
  void insert(const Key& key, std::vector<geometry::MeshPiece> pieces);
  std::size_t size() const { return entries_.size(); }

 private:
  std::map<Key, std::vector<geometry::MeshPiece>> entries_;
};

struct LoadOptions {
  std::string variant;                 // "" = base
  std::vector<std::string> overrides;  // "key.path=value" (value parsed as YAML)
  std::optional<uint64_t> seed;        // overrides disturbances.seed
  std::filesystem::path assets_dir;    // "" = <repo>/assets (SKEIN_ASSETS_DIR or compiled default)
  bool check_meshes = true;            // load meshes, check obstacle/start overlaps
  bool allow_long = false;             // lift the practical bounds (duration > 1 h, > 200 vehicles)
  // polled while meshes load (a 1 M-triangle file takes seconds): a stop request throws
  // skein::Interrupted naming the file (core/stop.h)
  StopToken stop;
  // meshes loaded before (MeshCache above); null: every load reads its files
  std::shared_ptr<MeshCache> mesh_cache;
};

// Load, merge variant and overrides, validate. Throws std::invalid_argument (see top).
Scenario load_scenario(const std::filesystem::path& file, const LoadOptions& options = {});

// Only the variant names of a file (throws on YAML syntax errors).
std::vector<std::string> list_variants(const std::filesystem::path& file);

// One screen of text describing a validated scenario (for `skein check`).
std::string describe(const Scenario& scenario);

}  // namespace skein::cosim
