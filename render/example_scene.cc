#include "render/example_scene.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "render/primitives.h"

namespace skein::render {
namespace {

double smoothstep(double a, double b, double x) {
  const double t = std::clamp((x - a) / (b - a), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

std::shared_ptr<const geometry::TriangleMesh> prism(std::vector<Eigen::Vector2d> outline,
                                                    double height) {
  return std::make_shared<const geometry::TriangleMesh>(prism_mesh(outline, 0.0, height));
}

}  // namespace

ExampleScene example_formation_split(int samples) {
  if (samples < 2)
    throw std::invalid_argument("example_formation_split: samples must be >= 2, got " +
                                std::to_string(samples));
  ExampleScene s;
  s.names = {"Leader", "Wingman1", "Wingman2", "Wingman3", "Wingman4"};
  for (int i = 0; i < 5; ++i) s.colors.push_back(vehicle_color(i));
  // initial y on the y axis; formation offsets behind the leader (x back, y out). Group 2
  // (wingman3, wingman4) flies on the right-hand side so that it can peel off without crossing.
  const double y0[5] = {0.0, 2.0, -2.0, -4.0, -6.0};
  const Eigen::Vector2d offset[5] = {{0, 0}, {-2, 2}, {-2, -2}, {-4, -4}, {-6, -6}};
  s.paths_m.assign(5, {});
  for (int k = 0; k < samples; ++k) {
    const double u = static_cast<double>(k) / (samples - 1);
    // leader: along x with detours over the obstacles near (22.5, -2.5) and (36, -4.3), a small
    // overshoot past (50, 0) as in Fig. 8
    const double xl = 52.0 * smoothstep(0.0, 1.0, u) - 2.0 * smoothstep(0.9, 1.0, u);
    const double yl = 3.0 * std::exp(-std::pow((xl - 22.0) / 5.0, 2)) +
                      1.5 * std::exp(-std::pow((xl - 36.0) / 4.0, 2));
    const double into_formation =
        smoothstep(0.0, 12.0, xl);                    // line → formation over the first 12 m
    const double split = smoothstep(15.0, 40.0, xl);  // group 2 heads for (50, -15) after (15, 0)
    for (int i = 0; i < 5; ++i) {
      const double x = xl + offset[i].x() * into_formation;
      double y = (1.0 - into_formation) * y0[i] + into_formation * (yl + offset[i].y());
      if (i >= 3) y = (1.0 - split) * y + split * (i == 3 ? -15.0 : -17.0);
      // a little deterministic wobble, as real trajectories have
      y += 0.06 * std::sin(9.0 * u * (i + 1) + i) * into_formation;
      s.paths_m[i].emplace_back(x, y, 1.0 + 0.05 * i);
    }
  }
  auto add = [&](const std::string& name, std::vector<Eigen::Vector2d> outline, double h,
                 bool popup) {
    MeshInstance m;
    m.name = name;
    m.mesh = prism(std::move(outline), h);
    m.color = popup ? Rgba{0.93f, 0.45f, 0.10f, 1.0f} : kObstacleRed;
    m.popup = popup;
    s.obstacles.push_back(m);
  };
  // placed in the gaps of the paths above: >= 1.3 m clearance from every path
  add("obstacle1", {{20.5, -4.0}, {24.5, -4.0}, {22.5, -1.3}}, 2.5,
      false);  // the triangle between the groups
  add("obstacle2", {{34.5, -5.5}, {37.5, -5.5}, {37.5, -3.2}, {34.5, -3.2}}, 3.0, false);
  add("obstacle3", {{18.0, 6.8}, {23.0, 6.6}, {23.5, 9.5}, {18.5, 10.0}}, 2.0, false);
  add("popup1", {{38.4, -12.9}, {39.6, -12.9}, {39.6, -11.7}, {38.4, -11.7}}, 2.0, true);
  s.targets = {{{15.0, 0.0, 1.0}, kTargetGreen, 9.0, "(15, 0)"},
               {{50.0, 0.0, 1.0}, kTargetGreen, 9.0, "(50, 0)"},
               {{50.0, -15.0, 1.0}, kTargetGreen, 9.0, "(50, -15)"}};
  s.extent_m = Box3{Eigen::Vector3d(-1.0, -18.5, 0.0), Eigen::Vector3d(53.0, 10.5, 3.0)};
  return s;
}

SceneSnapshot example_snapshot(const ExampleScene& scene, int k, int trail_samples) {
  SceneSnapshot snap;
  const int n = static_cast<int>(scene.paths_m.empty() ? 0 : scene.paths_m[0].size());
  k = std::clamp(k, 0, std::max(n - 1, 0));
  snap.obstacles = scene.obstacles;
  snap.targets = scene.targets;
  for (size_t i = 0; i < scene.paths_m.size(); ++i) {
    const auto& path = scene.paths_m[i];
    VehicleVisual v;
    v.name = scene.names[i];
    v.color = scene.colors[i];
    v.pose.p_WB_m = path[static_cast<size_t>(k)];
    const Eigen::Vector3d d = path[static_cast<size_t>(std::min(k + 1, n - 1))] -
                              path[static_cast<size_t>(std::max(k - 1, 0))];
    const double yaw = d.head<2>().norm() > 1e-9 ? std::atan2(d.y(), d.x()) : 0.0;
    v.pose.R_WB = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    v.pose.scale = Eigen::Vector3d::Constant(1.6);  // visible at the whole-run zoom
    snap.vehicles.push_back(v);
    Polyline trail;
    trail.color = scene.colors[i];
    trail.width_px = 2.0;
    const int first = trail_samples > 0 ? std::max(0, k - trail_samples) : 0;
    trail.points_m.assign(path.begin() + first, path.begin() + k + 1);
    snap.trails.push_back(std::move(trail));
  }
  if (!scene.paths_m.empty()) {
    Circle detection;
    detection.center_m = scene.paths_m[0][static_cast<size_t>(k)];
    detection.radius_m = 4.0;
    detection.color = Rgba{0.2f, 0.4f, 0.9f, 0.10f};
    detection.filled = true;
    snap.circles.push_back(detection);
  }
  snap.heads_up.time_s = n > 1 ? scene.duration_s * k / (n - 1) : 0.0;
  snap.heads_up.scenario = "example_formation_split";
  snap.heads_up.scheme = "multiplexed 1,2,3,4,5";
  snap.heads_up.collisions = 0;
  snap.framing_m = scene.extent_m;
  return snap;
}

}  // namespace skein::render
