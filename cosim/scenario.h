// A scenario as plain, validated data (architecture.md: "a scenario is data"). Loaded once from a
// YAML file (docs/scenarios.md documents the schema), with a named variant and `--set` overrides
// applied to the YAML tree BEFORE validation, so every value goes through the same checks.
//
// Errors are std::invalid_argument with the message "<file>[ (variant V | --set k=v)]: <field
// path>: <what is wrong>, got <value>", e.g.
//   scenarios/case1.yaml: controller.horizon: must be >= 1, got 0
// Unknown keys are errors. Nothing in this header depends on Bullet, FCL, the solver or YAML.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "geometry/mesh.h"
#include "geometry/polytope.h"
#include "sim/autopilot.h"
#include "sim/quadrotor.h"

namespace skein::cosim {

// How the fleet's MPCs are scheduled (controller.md §1). `direct` is not an MPC: every tick each
// leader is commanded straight at its target and each wingman at its leader's position plus its
// separation vector (no obstacle avoidance). It is the baseline that shows what the MPC adds.
enum class SchemeKind { multiplexed, simultaneous, centralized, direct };
const char* to_string(SchemeKind s);

enum class ShapeKind { line, column, v, wedge, custom };
const char* to_string(ShapeKind s);

// A formation's geometry. Separation vectors are world-frame offsets from the group leader.
struct FormationShape {
  ShapeKind kind = ShapeKind::line;
  double spacing_m = 1.0;        // line/column/v/wedge
  double heading_rad = 0.0;      // direction of travel the named shapes are laid out for (0: +x)
  std::map<std::string, Eigen::VectorXd> separations_m;  // custom: member -> offset from leader
};

struct GroupConfig {
  std::string name;
  std::string leader;
  std::vector<std::string> members;        // wingmen, leader excluded, in shape order
  FormationShape shape;
  std::optional<Eigen::VectorXd> target_m;  // the leader's target (dims)
};

// The separation vector of every member of `group` (world frame, relative to the leader), and the
// formation parent (a tree rooted at the leader, controller.md §5), with the conventions of
// controller/formation_tree.h: line (abreast to the right) and column chain member k to member k−1;
// v: odd wingmen left, even right, each arm a chain; wedge: the V's slots with every parent the
// leader; custom: the given offsets from the leader, parent the leader.
struct MemberSlot {
  std::string vehicle;
  std::string parent;
  Eigen::VectorXd offset_from_leader_m;  // dims
  Eigen::VectorXd offset_from_parent_m;  // dims (L_ij of eq. (15))
};
std::vector<MemberSlot> formation_slots(const GroupConfig& group, int dims);

struct VehicleConfig {
  std::string name;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // planar: z = altitude_m
  double yaw_rad = 0.0;
  std::string preset = "crazyflie2";               // sim/quadrotor.h preset name
  sim::QuadrotorParams quadrotor;                  // the preset with the file's overrides
  sim::AutopilotParams autopilot;                  // defaults with the file's overrides
  double radius_m = 0.0;            // FCL sphere radius; 0 in the file = the preset's bounding radius
  double margin_m = 0.1;            // added to radius_m for the MPC's r_v (eq. (25))
  double detection_range_m = 3.0;   // H_i (Sec. 5.2)
  double model_kp = 4.0;            // the MPC's model of the autopilot's outer loop (controller.md §2);
  double model_kd = 3.0;            //   defaults: the autopilot's x-axis gains
};

struct ObstacleConfig {
  std::string name;
  std::string mesh;                 // as written in the file
  std::filesystem::path mesh_path;  // resolved: relative to the scenario file, else to assets/
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy_rad = Eigen::Vector3d::Zero();  // roll, pitch, yaw (applied z·y·x)
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  bool known_in_advance = true;     // false: pop-up, known inside the detection range (eq. (27))
  // Filled at load (LoadOptions::check_meshes): the convex mesh in its own frame, as loaded, and
  // the obstacle in the world frame (pose and scale applied).
  std::shared_ptr<const geometry::TriangleMesh> mesh_B;
  std::shared_ptr<const geometry::ConvexPolytope> polytope_W;
  std::vector<std::string> mesh_warnings;  // e.g. "hulled: volume grew 12%"
};

struct ControllerSettings {
  SchemeKind scheme = SchemeKind::multiplexed;
  std::vector<std::vector<std::string>> update_sequence;  // by vehicle name; groups per tick
  double tick_s = 0.1;
  int horizon = 3;
  double q_target = 1.0, q_formation = 1.0, r = 0.1;  // Q_f = q I, Q_l = q I, R = r I (eq. (15))
  double v_max_mps = 5.0;
  double a_max_mps2 = 10.0;
  double d_safe_m = 0.5;
  double d_com_m = 10.0;
  bool robust = false;
  double w_bar_m = 0.0;             // disturbance bound per position axis (‖w‖∞ ≤ w̄)
  double model_uncertainty_eps = 0.0;
  bool popup_constraint = true;
  int popup_polygon_sides = 8;
  bool inter_sample = false;
  int64_t node_limit = 2000;
  int neighbour_count = 2;          // "two closest visible neighbours" (P4)
  // terminal ingredients (docs/mpc.md §3)
  bool leader_terminal_set = true;  // leader's x_N in the terminal set about the target, near it
  bool terminal_hold_set = true;    // every vehicle's x_N can come to rest at its last command
  double terminal_hold_radius_m = 1.0;
  std::string tightening_feedback = "hold";  // candidate feedback in (22): hold (K = 0) | lq
};

enum class TaskKind { set_target, set_formation, split, merge, set_sequence };
const char* to_string(TaskKind k);

struct TaskConfig {
  double at_s = 0.0;
  int64_t at_tick = 0;                  // at_s / tick_s, exact (validated)
  TaskKind kind = TaskKind::set_target;
  std::string group;                    // set_target, set_formation, split
  Eigen::VectorXd target_m;             // set_target
  FormationShape shape;                 // set_formation
  std::vector<GroupConfig> into;        // split: the new groups; merge: one group
  std::vector<std::string> merge_groups;  // merge
  std::vector<std::vector<std::string>> sequence;  // set_sequence
};

struct KickConfig {
  bool enabled = false;
  double bound_m = 0.0;                 // each kicked axis gets U(−bound, bound)
  std::vector<int> axes;                // 0 = x, 1 = y, 2 = z
  int64_t every_ticks = 3;              // period in controller ticks
  int64_t start_tick = 1;               // first kick (ticks); kicks land just before a tick's solves
  std::vector<std::string> vehicles;    // empty: all
};

struct WindConfig {                    // sim/disturbance.h WindParams, same vehicles for all
  double max_force_N = 0.0;             // per-axis bound of the random force; 0 = no wind
  double correlation_time_s = 1.0;
};

struct DisturbanceConfig {
  uint64_t seed = 1;
  KickConfig kicks;
  WindConfig wind;
};

struct TargetCriterion {
  std::string vehicle;
  Eigen::VectorXd position_m;           // dims
  double tolerance_m = 0.5;
  double deadline_s = 0.0;
};

struct SuccessCriteria {
  std::vector<TargetCriterion> targets;
  bool expect_collisions = false;       // false: zero FCL collisions expected
  bool expect_infeasible = false;       // true: the run is expected to report infeasible solves
  bool expect_targets_reached = true;   // false: the targets are reported, and expected to be missed
};

enum class CameraKind { top, perspective };
struct OutputSettings {
  bool video = false;
  int fps = 30;
  int width_px = 1280, height_px = 720;
  CameraKind camera = CameraKind::top;
  int trajectory_every_steps = 10;      // trajectory.csv decimation (physics steps)
  double trail_s = 0.0;                 // trail length in the video (0: whole run)
};

struct Scenario {
  std::string name;
  std::string description;
  std::string variant;                  // "" when the base
  std::vector<std::string> variant_names;  // every variant the file defines
  std::filesystem::path file;
  std::filesystem::path assets_dir;
  int dims = 2;                         // 2: planar at altitude_m; 3: full 3D
  double altitude_m = 1.0;
  double physics_step_s = 0.0025;
  int64_t steps_per_tick = 40;          // tick_s / physics_step_s, exact (validated)
  double duration_s = 10.0;
  int64_t total_steps = 4000;           // duration_s / physics_step_s, rounded (validated exact)
  Eigen::Vector3d workspace_min_m = Eigen::Vector3d::Constant(-100);
  Eigen::Vector3d workspace_max_m = Eigen::Vector3d::Constant(100);
  std::vector<VehicleConfig> vehicles;
  std::vector<ObstacleConfig> obstacles;
  ControllerSettings controller;
  std::vector<GroupConfig> groups;
  std::vector<TaskConfig> timeline;     // sorted by at_tick (stable)
  DisturbanceConfig disturbances;
  SuccessCriteria success;
  OutputSettings outputs;

  int vehicle_index(const std::string& name) const;  // −1 if absent
  double tick_s() const { return controller.tick_s; }
};

struct LoadOptions {
  std::string variant;                  // "" = base
  std::vector<std::string> overrides;   // "key.path=value" (value parsed as YAML)
  std::optional<uint64_t> seed;         // overrides disturbances.seed
  std::filesystem::path assets_dir;     // "" = <repo>/assets (SKEIN_ASSETS_DIR or compiled default)
  bool check_meshes = true;             // load meshes, check obstacle/start overlaps
};

// Load, merge variant and overrides, validate. Throws std::invalid_argument (see top).
Scenario load_scenario(const std::filesystem::path& file, const LoadOptions& options = {});

// Only the variant names of a file (throws on YAML syntax errors).
std::vector<std::string> list_variants(const std::filesystem::path& file);

// One screen of text describing a validated scenario (for `skein check`).
std::string describe(const Scenario& scenario);

}  // namespace skein::cosim
