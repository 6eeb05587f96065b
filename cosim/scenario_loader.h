// Internal to cosim/ (not installed): the scenario loader's one pass over a YAML tree. Its
// sections live in rooms by subject:
//   scenario.cc          — entry (load_scenario: variants, --set), timing, disturbances, success,
//   outputs scenario_fleet.cc    — vehicles (presets, quadrotor, autopilot, model) and obstacles
//   (meshes) scenario_control.cc  — the controller's configuration, update sequences, groups, the
//   timeline scenario_describe.cc — the one-screen description (`skein check`, scenario.txt)
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cosim/scenario.h"
#include "cosim/yaml_reader.h"

namespace skein::cosim::detail {

inline std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

inline std::string fmt_vec(const Eigen::VectorXd& v) {
  std::string out = "(";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? ", " : "") + fmt(v(i));
  return out + ")";
}

// n = value / unit when whole (controller/task_manager.h: the one seconds → ticks rule)
using controller::whole_multiple;

// Practical bounds (hostile-input table in docs/hostile_input.md). A run longer than an hour of
// simulated time, or a fleet above 200, needs --allow-long (LoadOptions::allow_long).
inline constexpr double kMaxDurationS = 3600.0;
inline constexpr double kMaxDurationLongS = 30.0 * 86400.0;
inline constexpr std::size_t kMaxVehicles = 200;
inline constexpr std::size_t kMaxVehiclesLong = 2000;
inline constexpr std::size_t kMaxObstacles = 1000;

struct Loader {
  std::string origin;

  bool allow_long = false;

  std::filesystem::path file;

  std::filesystem::path assets_dir;

  bool check_meshes = true;
  StopToken stop;                         // LoadOptions::stop
  std::shared_ptr<MeshCache> mesh_cache;  // LoadOptions::mesh_cache

  Scenario sc;
  // --- helpers -------------------------------------------------------------------------
  Eigen::VectorXd read_point(const Reader& r) const;
  void check_in_workspace(const Reader& r, const Eigen::VectorXd& p, const std::string& what) const;
  int vehicle_or_fail(const Reader& r, const std::string& name) const;
  controller::UpdateSequence read_sequence(const Reader& r) const;
  // A formation for `members` (vehicle indices, leader first). The file's custom shape gives each
  // wingman's offset from the leader: parent = leader, L = offset (formation_tree.h).
  controller::FormationSpec read_shape(Reader& r, const std::vector<int>& members) const;
  // A group: members[0] is the leader; without target_m it holds at its leader's start position.
  controller::GroupSpec read_group(Reader r, std::set<std::string>* used);
  void note_target(const Eigen::VectorXd& t);
  // --- sections ------------------------------------------------------------------------
  // An enabled robot of a Crazyswarm2 crazyflies.yaml (`vehicles_from:`): its name and start
  // (initial_position + takeoff_height_m), and its initial_position's reader for messages.
  struct RobotStart {
    std::string name;
    Eigen::Vector3d position_m;
    Reader at;
  };
  std::vector<RobotStart> read_vehicles_from(Reader& root);  // scenario_fleet.cc
  // `robot`: the vehicle's start comes from it (then position_m must not be given)
  void read_vehicle_fields(Reader& r, VehicleConfig& v, bool is_default,
                           const RobotStart* robot = nullptr);
  void read_vehicles(Reader& root);
  std::filesystem::path resolve_mesh(const Reader& r, const std::string& mesh) const;
  void read_obstacles(Reader& root);
  double planar_band_half_height_m() const;
  // The obstacle's mesh loaded: one obstacle, or one per body of the file (ObstacleConfig::
  // split_bodies), each with its placed polytope, checked against the band and the starts.
  std::vector<ObstacleConfig> load_obstacle_pieces(const Reader& r, const ObstacleConfig& o) const;
  void place_obstacle_mesh(const Reader& r, ObstacleConfig& o,
                           const geometry::MeshLoadResult& res) const;
  // Planar runs: refuses (naming the band and the obstacle's span) an obstacle none of whose
  // pieces reaches the vehicles' altitude band; 3D: nothing to check.
  void check_reaches_band(const Reader& r,
                          const std::vector<const geometry::ConvexPolytope*>& pieces) const;
  // The controller section fills the controller's own configuration (controller_config.h): its
  // defaults are the schema's defaults.
  void read_controller(Reader& root);
  void check_accel_clamp(Reader& root);  // controller.limits.a_max_mps2 vs the autopilots
  void read_disturbance_set(Reader& b);  // controller.robust → ControllerConfig::disturbance
  void read_tube(Reader& controller);    // controller.tube → every vehicle's model (§9.3)
  void read_physics(Reader& root);
  void read_aero(Reader aero);              // physics.aero
  void read_turbulence(Reader turbulence);  // disturbances.wind.turbulence
  void read_timing(Reader& root);
  int64_t tick_of(const Reader& r, double t) const;
  void read_groups(Reader& root);
  std::set<std::string> member_names(const controller::GroupSpec& g) const;
  // The timeline (P12), checked event by event against the groups as they are at its time (so an
  // error names the event's own field); the controller's task manager applies the same events.
  void read_timeline(Reader& root);
  void read_split(Reader split, controller::TaskEvent& t,
                  std::vector<controller::GroupSpec>& groups);  // one timeline event's split
  void read_merge(Reader s, controller::TaskEvent& t,
                  std::vector<controller::GroupSpec>& groups);  // and merge
  void read_disturbances(Reader& root, const LoadOptions& opt);
  // `faults:` (scenario_faults.cc): each entry's kind, vehicles or links, times and parameters
  void read_faults(Reader& root);
  std::vector<int> read_vehicle_set(Reader& r, const std::string& key) const;
  void read_success(Reader& root);
  void read_outputs(Reader& root);
  void parse(const YAML::Node& doc, const LoadOptions& opt);
};

}  // namespace skein::cosim::detail
