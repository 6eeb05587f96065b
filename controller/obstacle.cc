#include "controller/obstacle.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "controller/errors.h"

namespace skein::controller {

namespace {

// The axis-aligned supporting halfspaces the face list lacks (obstacle.h, bevel_faces); the
// vertices are the shape's (3D) or its footprint's (2D), fixed-size vectors of the spec's dims.
template <class Vertices>
void add_bevel_faces(ObstacleSpec& o, const Vertices& vertices) {
  const int d = static_cast<int>(o.A.cols());
  if (vertices.empty()) return;
  for (int k = 0; k < d; ++k) {
    for (const double sign : {1.0, -1.0}) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(d);
      e(k) = sign;
      bool have = false;
      for (int r = 0; r < o.A.rows() && !have; ++r) have = o.A.row(r).dot(e) > 1.0 - 1e-9;
      if (have) continue;
      double h = -std::numeric_limits<double>::infinity();
      for (const auto& v : vertices) h = std::max(h, e.dot(v));
      o.A.conservativeResize(o.A.rows() + 1, Eigen::NoChange);
      o.b.conservativeResize(o.b.size() + 1);
      o.A.row(o.A.rows() - 1) = e.transpose();
      o.b(o.b.size() - 1) = h;
    }
  }
}

}  // namespace

ObstacleSpec obstacle_from_polytope(std::string name, const geometry::ConvexPolytope& shape,
                                    int dims, bool known_in_advance, double altitude_m,
                                    double band_half_height_m, bool bevel_faces) {
  const std::string where = "obstacle_from_polytope('" + name + "')";
  if (dims != 2 && dims != 3) throw_invalid(where + ".dims", dims, "must be 2 or 3");
  ObstacleSpec o;
  o.name = std::move(name);
  o.known_in_advance = known_in_advance;
  if (dims == 3) {
    o.A = shape.A();
    o.b = shape.b();
    if (bevel_faces) add_bevel_faces(o, shape.vertices());
    return o;
  }
  if (!std::isfinite(altitude_m))
    throw_invalid(where + ".altitude_m", altitude_m, "must be finite");
  if (!(band_half_height_m >= 0.0) || !std::isfinite(band_half_height_m))
    throw_invalid(where + ".band_half_height_m", band_half_height_m, "must be finite and >= 0");
  // planar: every point of the obstacle a vehicle centred in [alt − h, alt + h] could reach is in
  // the footprint's projection, so avoiding the footprint (inflated by the radius) avoids the
  // solid.
  const std::optional<geometry::FacesXY> f =
      shape.footprint_xy(altitude_m - band_half_height_m, altitude_m + band_half_height_m);
  if (!f) {
    o.present = false;
    o.A.resize(0, 2);
    o.b.resize(0);
    return o;
  }
  o.A = f->A;
  o.b = f->b;
  if (bevel_faces) add_bevel_faces(o, f->vertices_xy_m);
  return o;
}

ControllerObstacle to_controller_obstacle(const ObstacleSpec& s, int dims, double /*altitude*/,
                                          size_t index) {
  const std::string where = "obstacles[" + std::to_string(index) + "] ('" + s.name + "')";
  ControllerObstacle o;
  o.name = s.name;
  o.known_in_advance = s.known_in_advance;
  if (!s.present) {
    // outside the altitude band: nothing to avoid (the rows, if any, are not used)
    o.present = false;
    o.A.resize(0, dims);
    o.b.resize(0);
    return o;
  }
  if (s.A.rows() == 0 || s.A.rows() != s.b.size() || !s.A.allFinite() || !s.b.allFinite())
    throw_invalid(where + ".A",
                  std::to_string(s.A.rows()) + "×" + std::to_string(s.A.cols()) + ", b " +
                      std::to_string(s.b.size()),
                  "A must be faces×dims and b faces, finite");
  if (s.A.cols() != dims) {
    std::string hint;
    if (dims == 2 && s.A.cols() == 3)
      hint =
          " (a planar run needs the obstacle's 2D footprint over the altitude band: build the spec "
          "with "
          "obstacle_from_polytope(name, polytope, 2, known, altitude_m, band_half_height_m))";
    throw_invalid(where + ".A.cols()", s.A.cols(),
                  "controller dims = " + std::to_string(dims) + hint);
  }
  o.A = s.A;
  o.b = s.b;
  for (int r = 0; r < o.A.rows(); ++r) {
    const double nr = o.A.row(r).norm();
    if (std::abs(nr - 1.0) > 1e-6)
      throw_invalid(where + ".A.row(" + std::to_string(r) + ").norm()", nr, "must be 1");
  }
  return o;
}

}  // namespace skein::controller
