#include "controller/obstacle.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace skein::controller {

ObstacleSpec obstacle_from_polytope(std::string name, const geometry::ConvexPolytope& shape, int dims,
                                    bool known_in_advance, double altitude_m) {
  ObstacleSpec o;
  o.name = std::move(name);
  o.known_in_advance = known_in_advance;
  if (dims == 2 && shape.is_vertical_prism()) {
    geometry::FacesXY f = shape.faces_xy();
    o.A = f.A;
    o.b = f.b;
  } else {
    o.A = shape.A();
    o.b = shape.b();
    (void)altitude_m;  // a non-prism in a planar run is cut at the configured altitude later
  }
  return o;
}

namespace {

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument(what); }

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace

ControllerObstacle to_controller_obstacle(const ObstacleSpec& s, int dims, double altitude, size_t index) {
  const std::string where = "obstacles[" + std::to_string(index) + "] ('" + s.name + "')";
  if (s.A.rows() == 0 || s.A.rows() != s.b.size() || !s.A.allFinite() || !s.b.allFinite())
    bad(where + ": A must be faces×dims and b faces, finite (A is " + std::to_string(s.A.rows()) + "×" +
        std::to_string(s.A.cols()) + ", b " + std::to_string(s.b.size()) + ")");
  ControllerObstacle o;
  o.name = s.name;
  o.known_in_advance = s.known_in_advance;
  if (s.A.cols() == dims) {
    o.A = s.A;
    o.b = s.b;
  } else if (dims == 2 && s.A.cols() == 3) {
    // cut at the flight altitude: a'p_xy ≤ b − a_z z0
    std::vector<int> keep;
    for (int r = 0; r < s.A.rows(); ++r) {
      const double nxy = s.A.row(r).head(2).norm();
      const double rhs = s.b(r) - s.A(r, 2) * altitude;
      if (nxy < 1e-9) {
        if (rhs < 0.0) o.present = false;  // the horizontal face excludes this altitude
        continue;
      }
      keep.push_back(r);
    }
    o.A.resize(static_cast<Eigen::Index>(keep.size()), 2);
    o.b.resize(static_cast<Eigen::Index>(keep.size()));
    for (size_t k = 0; k < keep.size(); ++k) {
      const int r = keep[k];
      const double nxy = s.A.row(r).head(2).norm();
      o.A.row(static_cast<Eigen::Index>(k)) = s.A.row(r).head(2) / nxy;
      o.b(static_cast<Eigen::Index>(k)) = (s.b(r) - s.A(r, 2) * altitude) / nxy;
    }
    if (keep.empty()) o.present = false;
  } else {
    bad(where + ": A has " + std::to_string(s.A.cols()) + " columns, controller dims = " + std::to_string(dims));
  }
  for (int r = 0; r < o.A.rows(); ++r) {
    const double nr = o.A.row(r).norm();
    if (std::abs(nr - 1.0) > 1e-6) bad(where + ": row " + std::to_string(r) + " of A has norm " + num(nr) + " (must be 1)");
  }
  return o;
}

}  // namespace skein::controller
