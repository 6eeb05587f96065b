// Obstacles as the controller sees them (eq. (25), controller.md §5): H-representations in the
// controller's dims, with unit rows. The planar footprint of 3D shapes is made here, in one place.
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <optional>
#include <string>

#include "geometry/polytope.h"

namespace skein::controller {

// A convex obstacle as the controller sees it (world frame, metres): H-representation
// {p : A p ≤ b}, rows with unit 2-norm, A with `dims` columns (3D: geometry::ConvexPolytope::A(),
// b(); planar: the obstacle's footprint over the vehicles' altitude band, see below).
// What a bounded controller polytope gives away (obstacle_from_polytope's max_faces): the exact
// shape (3D) or footprint (2D) had more faces than allowed and was replaced by an outer
// approximation with at most max_faces faces that contains it.
struct FaceBound {
  int exact_faces = 0;           // faces of the exact shape or footprint
  int faces = 0;                 // faces kept (≤ max_faces)
  double exact_size = 0.0;       // volume (m³) in 3D, area (m²) in 2D, of the exact shape
  double size = 0.0;             // of the approximation (≥ exact_size)
  double clearance_given_m = 0;  // Hausdorff distance: the farthest point of the approximation
                                 // from the exact shape (attained at one of its vertices)
};

struct ObstacleSpec {
  std::string name;
  Eigen::MatrixXd A;             // faces × dims, unit-norm rows
  Eigen::VectorXd b;             // faces
  bool known_in_advance = true;  // false: pop-up, known once inside detection range (eq. (27))
  // false: planar run and the obstacle lies entirely above or below the altitude band, so no
  // vehicle can meet it (A and b are then empty and the controller ignores the obstacle).
  bool present = true;
  std::optional<FaceBound> bounded;  // set when the rows are an outer approximation
};

// From a geometry polytope. dims = 3 takes A(), b(). dims = 2 takes the footprint
// shape.footprint_xy(altitude_m − band_half_height_m, altitude_m + band_half_height_m): the
// xy hull of the part of the obstacle a vehicle flying at altitude_m can touch, with
// band_half_height_m = the largest vehicle radius (plus margin). Conservative for any convex
// shape; for a vertical prism that reaches the band it is exactly faces_xy() (bit for bit).
// band_half_height_m = 0 is the plain cut at altitude_m. Throws std::invalid_argument naming the
// obstacle for dims not 2 or 3, non-finite altitude_m or a negative/non-finite band.
// bevel_faces (beyond the paper): append, for each axis direction ±e_k with no face of that
// normal, the supporting halfspace e_k'p ≤ max over the shape's (footprint's) vertices — each a
// valid separating halfspace, so avoidance rows stay sound. Avoidance holds one face at a time
// with a per-face inflation (r_v, or r_v + b‖a‖₁ for a hover box, robust_design.md §1.3): near a
// sharp corner the region no single face clears then reaches far along the corner's bisector;
// with the bevels it is, in 2D, exactly the obstacle ⊕ the box (tighter in 3D). Boxes already
// have these faces: nothing is added.
// max_faces (beyond the paper; 0: no bound): a shape (3D) or footprint (2D) with more faces is
// replaced, before the bevels, by the outer approximation {p : a_k' p ≤ h(a_k)}, k ≤ max_faces,
// whose directions a_k are the area- (length-) weighted spherical k-means of the exact face
// normals and whose offsets are the exact support values h(a) = max over the vertices of a'v: so
// it contains the shape whatever the directions (each row is a supporting half-space), and avoiding
// it avoids the shape. Cost O(max_faces · (faces + vertices)) per refinement pass: the MPC's
// disjunction (25) and the cost-to-go then see max_faces faces, whatever the mesh. If the chosen
// directions do not bound a set, 2·dims of them are the axis directions (a box always bounds).
// `bounded` says what it gave away. Throws std::invalid_argument for max_faces in 1 .. 2·dims+1.
ObstacleSpec obstacle_from_polytope(std::string name, const geometry::ConvexPolytope& shape,
                                    int dims, bool known_in_advance = true, double altitude_m = 0.0,
                                    double band_half_height_m = 0.0, bool bevel_faces = false,
                                    int max_faces = 0);

// An obstacle in the controller's dims ({p : A p ≤ b}, unit rows); `present` false when the
// obstacle is outside the planar altitude band (ObstacleSpec::present).
struct ControllerObstacle {
  std::string name;
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  bool known_in_advance = true;
  bool present = true;
};

// Validates a spec (sizes, finite, unit rows, A with `dims` columns; throws std::invalid_argument
// naming obstacles[index]). A planar run needs 2-column specs: a 3D H-representation alone cannot
// give the footprint over the altitude band (that needs the vertices), so a 3-column spec with
// dims = 2 is refused, pointing to obstacle_from_polytope. `altitude` is unused (kept so the
// current caller compiles; it was the height of the old thin planar cut).
ControllerObstacle to_controller_obstacle(const ObstacleSpec& s, int dims, double altitude,
                                          size_t index);

}  // namespace skein::controller
