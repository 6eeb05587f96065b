// Internal to view/ (not installed): a run folder read back and checked (run_reader.cc), what the
// page's data is made from (viewer.cc).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace skein::view {

struct SceneObstacle {
  std::string name;
  bool known_in_advance = true;
  double detected_s = -1.0;       // pop-ups: the first detection; < 0: never (or not a pop-up)
  std::vector<float> vertices_m;  // x, y, z per vertex, W
  std::vector<std::uint32_t> triangles;
  std::string drawn_as;  // "mesh", "bounding_box" (over scene.json's cap), "none"
};

struct RunEventMark {
  std::string kind;  // "crash" or "collision"
  int vehicle = -1;
  std::string with;
  double time_s = 0.0;
};

struct RunData {
  std::filesystem::path dir;
  // scene.json
  std::string scenario, variant, scheme;
  bool robust = false;
  int dims = 2;
  double altitude_m = 0.0, tick_s = 0.0, duration_s = 0.0;
  std::array<double, 3> workspace_min_m{}, workspace_max_m{};
  std::vector<std::string> vehicle_names;
  std::vector<double> vehicle_radius_m;
  std::vector<SceneObstacle> obstacles;
  std::vector<std::array<double, 3>> targets_m;
  // summary.json
  std::string summary_line;  // seed, verdict, hash: the page's title line
  std::string trajectory_hash;
  // trajectory.csv: samples × vehicles
  std::vector<double> times_s;
  std::vector<float> positions_m;  // [sample][vehicle][xyz]
  // clearances.csv at the same samples: the smallest of obstacle and vehicle clearance, and the
  // formation error (NaN: a leader or no group)
  std::vector<float> clearance_m, formation_error_m;
  // solves.csv
  std::vector<float> solve_time_s, solve_at_s, solve_vehicle, solve_ok;
  // plans.csv: one entry per plan, its points in plan_points (x, y, z) and plan_point_t_s
  std::vector<float> plan_at_s, plan_vehicle, plan_first, plan_count, plan_hover_box_m;
  std::vector<float> plan_points_m, plan_point_t_s;
  // disturbances.csv
  std::vector<float> kick_at_s, kick_vehicle, kick_m;  // kick_m: wx, wy, wz
  // events.jsonl
  std::vector<RunEventMark> marks;
};

// Reads and checks the folder; throws skein::InputError naming the file, line and field.
RunData read_run(const std::filesystem::path& dir);

}  // namespace skein::view
