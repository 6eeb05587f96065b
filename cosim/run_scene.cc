// scene.json (run_internal.h): the static part of a run that the viewer (view/viewer.h) needs and
// the other files do not hold — the obstacles' meshes in the world frame above all.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "cosim/run.h"
#include "cosim/run_internal.h"

namespace skein::cosim {

namespace {

using json = nlohmann::json;

// 1 µm: a mesh in the viewer needs no more, and the file stays a third of %.17g's size
double rounded(double v) { return std::round(v * 1e6) / 1e6; }

json vec3(const Eigen::Vector3d& v) {
  return json::array({rounded(v.x()), rounded(v.y()), rounded(v.z())});
}

// The obstacle's mesh in W: scale, then rotation (z·y·x), then translation, as the figure and the
// ground truth place it. Over the cap: its world bounding box (12 triangles), with a note.
json obstacle_json(const ObstacleConfig& o, std::size_t index, std::vector<std::string>& notes) {
  json j;
  j["index"] = index;
  j["name"] = o.name;
  j["known_in_advance"] = o.known_in_advance;
  if (!o.piece_of.empty()) j["piece_of"] = o.piece_of;
  std::vector<double> v;
  std::vector<int> t;
  if (o.mesh_B) {
    const std::vector<Eigen::Vector3d> w = o.to_world(o.mesh_B->vertices_m);
    j["triangles_in_mesh"] = o.mesh_B->triangles.size();
    if (o.mesh_B->triangles.size() <= kSceneMaxTriangles) {
      for (const auto& p : w)
        for (int a = 0; a < 3; ++a) v.push_back(rounded(p(a)));
      for (const auto& tri : o.mesh_B->triangles) t.insert(t.end(), tri.begin(), tri.end());
      j["drawn_as"] = "mesh";
    } else {
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
      Eigen::Vector3d hi = -lo;
      for (const auto& p : w) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      for (int c = 0; c < 8; ++c)
        for (int a = 0; a < 3; ++a) v.push_back(rounded(((c >> a) & 1) ? hi(a) : lo(a)));
      // the box's 12 triangles, counter-clockwise seen from outside (corner bit a = axis a high)
      t = {0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4,
           2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5};
      j["drawn_as"] = "bounding_box";
      notes.push_back("scene.json: obstacle '" + o.name + "' has " +
                      std::to_string(o.mesh_B->triangles.size()) + " triangles (over " +
                      std::to_string(kSceneMaxTriangles) + "): the viewer draws its bounding box");
    }
  } else {
    j["drawn_as"] = "none";
  }
  j["vertices_m"] = v;
  j["triangles"] = t;
  return j;
}

}  // namespace

std::string scene_json(const CoSimulation& sim, std::vector<std::string>* run_notes) {
  const Scenario& sc = sim.scenario();
  std::vector<std::string> notes;
  json j;
  j["format"] = "skein-scene";
  j["version"] = 1;
  j["scenario"] = sc.name;
  j["variant"] = sc.variant;
  j["dims"] = sc.dims;
  j["altitude_m"] = sc.altitude_m;
  j["tick_s"] = sc.controller.tick_s;
  j["physics_step_s"] = sc.physics_step_s;
  j["duration_s"] = sc.duration_s;
  j["robust"] = sc.controller.robust;
  j["scheme"] = controller::to_string(sc.controller.scheme);
  j["workspace"] = {{"min_m", vec3(sc.workspace_min_m)}, {"max_m", vec3(sc.workspace_max_m)}};
  j["vehicles"] = json::array();
  for (const auto& v : sc.vehicles)
    j["vehicles"].push_back({{"name", v.name}, {"radius_m", v.radius_m}});
  // the first detection of each pop-up (events.jsonl's popup_detected do not carry the index)
  std::vector<double> detected(sc.obstacles.size(), std::numeric_limits<double>::quiet_NaN());
  for (const RunEvent& e : sim.events())
    if (e.kind == RunEventKind::popup_detected && e.other >= 0 &&
        e.other < static_cast<int>(detected.size()) &&
        std::isnan(detected[static_cast<std::size_t>(e.other)]))
      detected[static_cast<std::size_t>(e.other)] = e.time_s;
  j["obstacles"] = json::array();
  for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
    json o = obstacle_json(sc.obstacles[i], i, notes);
    o["detected_s"] = std::isnan(detected[i]) ? json(nullptr) : json(detected[i]);
    j["obstacles"].push_back(o);
  }
  j["targets_m"] = json::array();
  for (const auto& t : sim.all_targets_m()) j["targets_m"].push_back(vec3(t));
  j["notes"] = notes;
  if (run_notes) run_notes->insert(run_notes->end(), notes.begin(), notes.end());
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

void write_scene_json(const CoSimulation& sim, const std::filesystem::path& dir,
                      std::vector<std::string>& notes) {
  const std::string text = scene_json(sim, &notes);
  std::ofstream f(dir / "scene.json");
  f << text << "\n";
  if (!f) notes.push_back("could not write " + (dir / "scene.json").string());
}

}  // namespace skein::cosim
