// A synthetic scene shaped like the paper's Case 2 (Fig. 8: five vehicles leave the y axis in a
// V, avoid obstacles and split into two groups heading to (50, 0) and (50, -15)). The paths are
// smooth curves made up here, NOT a simulation result: they exist so that the benchmark, the
// docs' example images and smoke tests have a realistic load without linking the simulator.
#pragma once

#include <string>
#include <vector>

#include "render/scene.h"

namespace skein::render {

struct ExampleScene {
  std::vector<std::string> names;                     // "Leader", "Wingman1", ...
  std::vector<Rgba> colors;                           // vehicle_color(i)
  std::vector<std::vector<Eigen::Vector3d>> paths_m;  // per vehicle, `samples` positions
  std::vector<MeshInstance> obstacles;                // 4 prisms (one pop-up)
  std::vector<TargetMarker> targets;                  // (15, 0), (50, 0), (50, -15)
  double duration_s = 40.0;
  Box3 extent_m;  // framing for the whole run
};

// samples >= 2 positions per vehicle over duration_s.
ExampleScene example_formation_split(int samples);

// The frame at sample index k: vehicles at paths[k] (heading along the path), trails of the
// last trail_samples positions (all of them if <= 0), targets, a detection circle around the
// leader, the heads-up line.
SceneSnapshot example_snapshot(const ExampleScene& scene, int k, int trail_samples = 0);

}  // namespace skein::render
