// The solid world (issue 13): obstacles and the ground as static Bullet bodies, vehicles as
// spheres of their collision radius, contacts reported; and the promise that a body touching
// nothing flies bit-identically to a world where nothing collides.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/world.h"
#include "tests/mesh_support.h"
#include "tests/sim/sim_test_support.h"

namespace skein::sim {
namespace {

constexpr double kG = 9.81;
constexpr int kStepsPerSecond = 400;

using testing::bytes_of;

// the 8 corners of the axis-aligned box [lo, hi]
std::vector<Eigen::Vector3d> box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::vector<Eigen::Vector3d> v;
  v.reserve(8);
  for (int k = 0; k < 8; ++k)
    v.emplace_back(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
  return v;
}

WorldParams params(bool solid, std::uint64_t seed = 3) {
  WorldParams p;
  p.physics_step_s = 1.0 / kStepsPerSecond;
  p.gravity_mps2 = kG;
  p.seed = seed;
  p.solid = solid;
  return p;
}

void fly_to(World& w, int i, const Eigen::Vector3d& p) {
  Setpoint sp;
  sp.position_W_m = p;
  w.set_setpoint(i, sp);
}

// Static bodies whose bounding boxes the vehicles cross (so Bullet's broadphase pairs them and its
// narrowphase runs), two vehicles whose boxes overlap while their spheres stay 1.5 cm apart, the
// ground, wind and a kick: as long as nothing touches, every state is bit for bit that of a world
// where nothing collides.
TEST(SolidWorld, WithoutContactIsBitIdenticalToGhost) {
  World ghost(params(false)), solid(params(true));
  // a diagonal slab along x − y = 2.4: its axis-aligned box holds the vehicles' end points, the
  // slab itself stays ≥ 0.24 m from their paths
  const std::vector<Eigen::Vector3d> slab = {{2.0, -0.4, 0.0}, {2.2, -0.4, 0.0}, {3.5, 1.1, 0.0},
                                             {3.7, 1.1, 0.0},  {2.0, -0.4, 3.0}, {2.2, -0.4, 3.0},
                                             {3.5, 1.1, 3.0},  {3.7, 1.1, 3.0}};
  solid.add_obstacle(slab);
  solid.add_obstacle(box({5.0, -1.0, 0.0}, {6.0, 1.0, 3.0}));  // never reached
  solid.add_ground(0.0);
  for (World* w : {&ghost, &solid}) {
    w->add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(0.0, 0.0, 1.0), 0.0,
                   WindParams{0.002, 0.5});
    // boxes overlap (0.1 < 2 r per axis), spheres do not (0.141 > 2 r = 0.126)
    w->add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(0.1, 0.1, 1.0), 0.0,
                   WindParams{0.002, 0.5});
    fly_to(*w, 0, Eigen::Vector3d(2.5, 0.5, 1.0));
    fly_to(*w, 1, Eigen::Vector3d(2.6, 0.6, 1.0));
  }
  double closest_vv = 1e9;
  for (int k = 0; k < 4 * kStepsPerSecond; ++k) {
    if (k == 200) {
      ghost.apply_position_kick(0, Eigen::Vector3d(0.05, -0.02, 0.0));
      solid.apply_position_kick(0, Eigen::Vector3d(0.05, -0.02, 0.0));
    }
    ghost.step();
    solid.step();
    ASSERT_TRUE(solid.contacts().empty()) << "step " << k;
    for (int i = 0; i < 2; ++i)
      ASSERT_EQ(bytes_of(ghost.state(i)), bytes_of(solid.state(i)))
          << "vehicle " << i << " step " << k;
    closest_vv =
        std::min(closest_vv, (solid.state(0).position_W_m - solid.state(1).position_W_m).norm());
  }
  EXPECT_LT(closest_vv, 0.2);  // they did fly close together
  EXPECT_EQ(solid.obstacle_count(), 2);
  EXPECT_TRUE(solid.has_ground());
}

TEST(SolidWorld, AVehicleFlownIntoAnObstacleTouchesItAndDoesNotPassThrough) {
  for (bool is_solid : {false, true}) {
    World w(params(is_solid));
    w.add_obstacle(box({1.5, -1.0, 0.0}, {2.5, 1.0, 3.0}));
    w.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(0.0, 0.0, 1.0), 0.0);
    fly_to(w, 0, Eigen::Vector3d(4.0, 0.0, 1.0));
    const double r = bounding_radius_m(QuadrotorParams{});
    double x_max = -1e9;
    int first_contact = -1;
    for (int k = 0; k < 3 * kStepsPerSecond; ++k) {
      w.step();
      x_max = std::max(x_max, w.state(0).position_W_m.x());
      if (!w.contacts().empty() && first_contact < 0) {
        first_contact = k;
        const Contact& c = w.contacts().front();
        EXPECT_EQ(c.vehicle, 0);
        EXPECT_EQ(c.other_kind, ContactBody::obstacle);
        EXPECT_EQ(c.other, 0);
        EXPECT_TRUE(c.distance_m < 0.0 || c.impulse_Ns > 0.0);
      }
    }
    if (is_solid) {
      EXPECT_GE(first_contact, 0) << "no contact reported";
      // stopped at the face x = 1.5 (to within one step's travel at ~3 m/s)
      EXPECT_LT(x_max, 1.5 - r + 0.02);
      EXPECT_GT(x_max, 1.5 - r - 0.005);
    } else {
      EXPECT_EQ(first_contact, -1) << "a world that is not solid has no contacts";
      EXPECT_GT(x_max, 2.5 + r);  // straight through
    }
  }
}

// A ring (torus, axis x, major radius 1.2 m, minor 0.2 m, at x = 2, centre z = 1.5) as Bullet's
// concave triangle mesh: through the opening nothing touches; into the tube the vehicle stops at
// its surface (not at its convex hull, a disc that would stop it at x = 1.8 on the axis).
TEST(SolidWorld, AConcaveMeshStopsAVehicleAtItsSurfaceAndLetsItThroughItsOpening) {
  const double R = 1.2, rt = 0.2, x0 = 2.0, zc = 1.5;
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<int, 3>> t;
  skein::test::torus(48, 12, R, rt, Eigen::Vector3d(x0, 0, zc), 0, v, t);
  const double r = bounding_radius_m(QuadrotorParams{});
  for (bool through : {true, false}) {
    SCOPED_TRACE(through ? "through the opening" : "into the tube");
    World w(params(true));
    EXPECT_EQ(w.add_obstacle_mesh(v, t), 0);
    // the tube's top at y = 0 is z = zc + R (its centre line); fly at it, or on the axis
    const double z = through ? zc : zc + R;
    w.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(0.0, 0.0, z), 0.0);
    fly_to(w, 0, Eigen::Vector3d(4.0, 0.0, z));
    double x_max = -1e9;
    bool touched = false;
    for (int s = 0; s < 3 * kStepsPerSecond; ++s) {
      w.step();
      x_max = std::max(x_max, w.state(0).position_W_m.x());
      for (const Contact& c : w.contacts()) {
        touched = true;
        EXPECT_EQ(c.other_kind, ContactBody::obstacle);
        EXPECT_EQ(c.other, 0);
      }
    }
    if (through) {
      EXPECT_FALSE(touched);
      EXPECT_GT(x_max, 3.5);
    } else {
      EXPECT_TRUE(touched);
      // stopped at the tube's surface x = x0 − rt (a sphere of radius r meets it at x0 − rt − r)
      EXPECT_LT(x_max, x0 - rt - r + 0.03);
      EXPECT_GT(x_max, x0 - rt - r - 0.02);
    }
  }
  // bad input, by name
  World w(params(true));
  EXPECT_THROW(w.add_obstacle_mesh(v, {}), std::invalid_argument);
  EXPECT_THROW(w.add_obstacle_mesh(v, {{0, 1, static_cast<int>(v.size())}}), std::invalid_argument);
  std::vector<Eigen::Vector3d> bad = v;
  bad[3].x() = std::numeric_limits<double>::quiet_NaN();
  try {
    w.add_obstacle_mesh(bad, t);
    ADD_FAILURE() << "a NaN vertex was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 3 is not finite"), std::string::npos) << e.what();
  }
  EXPECT_EQ(w.obstacle_count(), 0);
}

TEST(SolidWorld, TheCollisionSphereIsTheGivenRadius) {
  const double R = 0.3;
  World w(params(true));
  w.add_obstacle(box({2.0, -1.0, 0.0}, {3.0, 1.0, 3.0}));
  w.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(0.0, 0.0, 1.0), 0.0, {}, R);
  fly_to(w, 0, Eigen::Vector3d(4.0, 0.0, 1.0));
  double x_at_contact = -1.0;
  for (int k = 0; k < 3 * kStepsPerSecond && x_at_contact < 0; ++k) {
    const double x_before = w.state(0).position_W_m.x();  // the pose Bullet finds contacts at
    w.step();
    if (!w.contacts().empty()) x_at_contact = x_before;
  }
  ASSERT_GT(x_at_contact, 0.0);
  // the sphere's surface meets the face x = 2: centre at 2 − R (less at most one step at ~5 m/s,
  // plus Bullet's contact threshold ahead of the surface)
  EXPECT_NEAR(x_at_contact, 2.0 - R, 0.02);
}

TEST(SolidWorld, StoppedMotorsFallAndComeToRestOnTheGround) {
  World w(params(true));
  w.add_ground(0.0);
  w.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(0.0, 0.0, 1.0), 0.0,
                WindParams{});
  fly_to(w, 0, Eigen::Vector3d(1.0, 0.0, 1.0));  // moving sideways when the motors stop
  w.step(kStepsPerSecond / 2);
  EXPECT_TRUE(w.contacts().empty());
  EXPECT_FALSE(w.motors_stopped(0));
  w.stop_motors(0);
  EXPECT_TRUE(w.motors_stopped(0));
  bool touched_ground = false;
  for (int k = 0; k < 4 * kStepsPerSecond; ++k) {
    w.step();
    for (const auto& c : w.contacts())
      touched_ground |= c.vehicle == 0 && c.other_kind == ContactBody::ground && c.other == -1;
  }
  const VehicleState s = w.state(0);
  const double r = bounding_radius_m(QuadrotorParams{});
  EXPECT_TRUE(touched_ground);
  EXPECT_NEAR(s.position_W_m.z(), r, 2e-3);  // lying on the ground, not in it
  EXPECT_LT(s.velocity_W_mps.norm(), 1e-2);  // at rest (rolling friction: no ball rolling away)
  for (double rotor : s.rotor_speed_radps) EXPECT_LT(rotor, 1e-6);
  // setpoints no longer matter
  fly_to(w, 0, Eigen::Vector3d(0.0, 0.0, 5.0));
  w.step(kStepsPerSecond);
  EXPECT_NEAR(w.state(0).position_W_m.z(), r, 2e-3);
}

TEST(SolidWorld, VehiclesThatMeetTouchInsteadOfPassingThrough) {
  World w(params(true));
  w.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(0.0, 0.0, 1.0), 0.0);
  w.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(2.0, 0.0, 1.0), 0.0);
  fly_to(w, 0, Eigen::Vector3d(2.0, 0.0, 1.0));  // swap places: head on
  fly_to(w, 1, Eigen::Vector3d(0.0, 0.0, 1.0));
  const double r = bounding_radius_m(QuadrotorParams{});
  bool touched = false;
  double closest = 1e9;
  for (int k = 0; k < 3 * kStepsPerSecond; ++k) {
    w.step();
    closest = std::min(closest, (w.state(0).position_W_m - w.state(1).position_W_m).norm());
    for (const auto& c : w.contacts())
      if (c.other_kind == ContactBody::vehicle) {
        EXPECT_EQ(c.vehicle, 0);
        EXPECT_EQ(c.other, 1);
        touched = true;
      }
  }
  EXPECT_TRUE(touched);
  EXPECT_GT(closest, 2 * r - 0.03);  // they bounced off each other, not through
}

TEST(SolidWorld, AnObstacleInAWorldThatIsNotSolidIsInert) {
  World w(params(false));
  w.add_obstacle(box({0.5, -1.0, 0.0}, {1.0, 1.0, 3.0}));
  w.add_ground(0.0);
  w.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(0.0, 0.0, 1.0), 0.0);
  w.stop_motors(0);
  w.step(std::int64_t{2} * kStepsPerSecond);
  EXPECT_TRUE(w.contacts().empty());
  EXPECT_LT(w.state(0).position_W_m.z(), -1.0);  // fell through the ground
}

TEST(SolidWorld, RejectsBadInputs) {
  World w(params(true));
  const std::vector<Eigen::Vector3d> three = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_THROW(w.add_obstacle(three), std::invalid_argument);
  std::vector<Eigen::Vector3d> nan_box = box({0, 0, 0}, {1, 1, 1});
  nan_box[3].y() = std::nan("");
  EXPECT_THROW(w.add_obstacle(nan_box), std::invalid_argument);
  EXPECT_EQ(w.obstacle_count(), 0);
  EXPECT_THROW(w.add_ground(std::numeric_limits<double>::infinity()), std::invalid_argument);
  w.add_ground(0.0);
  EXPECT_THROW(w.add_ground(0.0), std::logic_error);
  EXPECT_THROW(
      w.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(0, 0, 1), 0.0, {}, -0.1),
      std::invalid_argument);
  EXPECT_THROW(w.stop_motors(0), std::out_of_range);
  EXPECT_THROW(w.motors_stopped(3), std::out_of_range);
  EXPECT_EQ(to_string(ContactBody::ground), std::string("ground"));
}

}  // namespace
}  // namespace skein::sim
