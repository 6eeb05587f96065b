// Obstacles as the controller sees them (eq. (25), controller.md §5): H-representations in the
// controller's dims, with unit rows. The planar cut of 3D shapes lives here, in one place.
#pragma once

#include <Eigen/Dense>

#include <cstddef>
#include <string>

#include "geometry/polytope.h"

namespace skein::controller {

// A convex obstacle as the controller sees it (world frame, metres): H-representation
// {p : A p ≤ b}, rows with unit 2-norm (geometry::ConvexPolytope::A(), b()). A has 3 columns (3D)
// or `dims` columns. In planar runs (dims = 2) a 3D obstacle is cut at planar_altitude_m: faces
// with a vertical normal are dropped or folded into the offset, the rest renormalised.
struct ObstacleSpec {
  std::string name;
  Eigen::MatrixXd A;               // faces × (3 or dims), unit-norm rows
  Eigen::VectorXd b;               // faces
  bool known_in_advance = true;    // false: pop-up, known once inside detection range (eq. (27))
};

// From a geometry polytope: dims = 3 takes A(), b(); dims = 2 takes faces_xy() of a vertical
// prism (a non-prism is cut at `altitude_m`).
ObstacleSpec obstacle_from_polytope(std::string name, const geometry::ConvexPolytope& shape,
                                    int dims, bool known_in_advance = true, double altitude_m = 0.0);

// An obstacle in the controller's dims ({p : A p ≤ b}, unit rows); `present` false when the planar
// cut misses it (the obstacle is entirely above or below the flight altitude).
struct ControllerObstacle {
  std::string name;
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  bool known_in_advance = true;
  bool present = true;
};

// Validates a spec (sizes, finite, unit rows; throws std::invalid_argument naming
// obstacles[index]) and brings it to the controller's dims (planar: cut at `altitude`).
ControllerObstacle to_controller_obstacle(const ObstacleSpec& s, int dims, double altitude, size_t index);

}  // namespace skein::controller
