#include "tests/geometry/ground_truth_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

namespace skein::geometry::test {

const std::vector<std::string>& obstacle_assets() {
  static const std::vector<std::string> names{
      "triangle_prism.obj", "hex_prism.obj", "box.stl",    "pillar.obj",
      "rock.ply",           "thin_wall.stl", "l_shape.obj"};
  return names;
}

ConvexPolytope load_obstacle(const std::string& name) {
  return ConvexPolytope::from_mesh(load_mesh(asset(name)).mesh);
}

AgreementStats compare_random_poses(const std::string& asset_name, bool box_vehicle, int n,
                                    uint64_t seed) {
  const ConvexPolytope obstacle = load_obstacle(asset_name);
  const double radius = 0.15;
  const ConvexPolytope body =
      ConvexPolytope::box(Eigen::Vector3d(-0.15, -0.1, -0.05), Eigen::Vector3d(0.15, 0.1, 0.05));
  VehicleShape shape;
  shape.radius_m = radius;
  if (box_vehicle) shape.body = body;
  GroundTruth gt({obstacle}, {shape});
  const RefShape ref_obstacle = make_ref_shape(obstacle.mesh());
  const RefShape ref_body = make_ref_shape(body.mesh());

  std::mt19937_64 rng(seed);
  Eigen::AlignedBox3d region = obstacle.bounding_box();
  region.min().array() -= 0.4;
  region.max().array() += 0.4;
  std::uniform_real_distribution<double> ux(region.min().x(), region.max().x());
  std::uniform_real_distribution<double> uy(region.min().y(), region.max().y());
  std::uniform_real_distribution<double> uz(region.min().z(), region.max().z());

  AgreementStats st;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p(ux(rng), uy(rng), uz(rng));
    const Eigen::Matrix3d R = box_vehicle ? random_rotation(rng) : Eigen::Matrix3d::Identity();
    const double got = gt.vehicle_obstacle_clearance(0, p, R, 0);
    const double ref = box_vehicle
                           ? ref_convex_signed_distance(transformed(ref_body, R, p), ref_obstacle)
                           : ref_point_signed_distance(ref_obstacle, p) - radius;
    ++st.n;
    if (std::isnan(got)) {
      ++st.fcl_failures;
      continue;
    }
    if (std::abs(ref) > 1e-9 && ((got < 0) != (ref < 0))) {
      ++st.collision_mismatches;
      if (st.first_failure.empty()) {
        std::ostringstream s;
        s << "collision mismatch at p = " << p.transpose() << ": fcl " << got << ", ref " << ref;
        st.first_failure = s.str();
      }
    }
    const double err = std::abs(got - ref);
    if (ref >= 0) {
      ++st.separated;
      st.max_distance_error_m = std::max(st.max_distance_error_m, err);
      if (err > 1e-6 && st.first_failure.empty()) {
        std::ostringstream s;
        s << "distance error " << err << " at p = " << p.transpose() << ": fcl " << got << ", ref "
          << ref;
        st.first_failure = s.str();
      }
    } else {
      ++st.overlapping;
      st.max_depth_error_m = std::max(st.max_depth_error_m, err);
    }
  }
  return st;
}

}  // namespace skein::geometry::test
