// Small mesh builders for drawing (test scenes, the built-in vehicle, obstacles given as
// polygons in a scenario). Real obstacle meshes come from files via geometry/.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "geometry/mesh.h"

namespace skein::render {

// An axis-aligned box centred at the origin with the given half extents (metres, each > 0).
geometry::TriangleMesh box_mesh(const Eigen::Vector3d& half_extents_m);

// A vertical prism: the simple polygon `outline_xy_m` (counter-clockwise seen from +z, >= 3
// points, convex or not: the caps are ear-clipped) extruded from z_bottom_m to z_top_m.
// The paper's obstacles (Figs. 7-10) are such prisms seen from above.
// Throws std::invalid_argument for fewer than 3 points, z_top_m <= z_bottom_m or non-finite input.
geometry::TriangleMesh prism_mesh(const std::vector<Eigen::Vector2d>& outline_xy_m,
                                  double z_bottom_m, double z_top_m);

}  // namespace skein::render
