// A rotor fault in the world (World::set_rotor_thrust_factor, docs/sim.md "Rotor faults"): a rotor
// at 0 makes the vehicle lose its attitude and fall, a rotor at a fraction degrades it, a factor of
// 1 is bit for bit the healthy vehicle, bad indices and factors are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "sim/world.h"
#include "tests/sim/sim_test_support.h"

namespace skein::sim {
namespace {

using testing::bytes_of;

World hovering(double z) {
  World w;  // not solid: nothing to land on, the fall is free
  w.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(0, 0, z), 0.0);
  return w;
}

double tilt_rad(const VehicleState& s) {
  const Eigen::Vector3d z_B = s.q_WB.toRotationMatrix().col(2);
  return std::acos(std::clamp(z_B.z(), -1.0, 1.0));
}

TEST(RotorFault, ARotorAtZeroLosesTheAttitudeAndTheVehicleFalls) {
  for (int rotor = 0; rotor < kRotorCount; ++rotor) {
    World w = hovering(20.0);
    w.step(400);  // 1 s of hover
    w.set_rotor_thrust_factor(0, rotor, 0.0);
    EXPECT_EQ(w.rotor_thrust_factor(0, rotor), 0.0);
    double max_tilt = 0.0, max_yaw_rate = 0.0;
    for (int k = 0; k < 800; ++k) {  // 2 s
      w.step();
      max_tilt = std::max(max_tilt, tilt_rad(w.state(0)));
      max_yaw_rate = std::max(max_yaw_rate, std::abs(w.state(0).angular_velocity_B_radps.z()));
    }
    const VehicleState s = w.state(0);
    std::printf(
        "rotor %d at 0: after 2 s z = %.2f m (from 20), max tilt %.0f deg, max yaw rate "
        "%.0f rad/s\n",
        rotor, s.position_W_m.z(), max_tilt * 180.0 / M_PI, max_yaw_rate);
    // three rotors cannot hold the attitude: the tilt goes past the autopilot's own limit (45
    // deg), the body spins about z, and it falls many metres (hover would hold z = 20)
    EXPECT_GT(max_tilt, AutopilotParams{}.max_tilt_rad + 0.1) << rotor;
    EXPECT_GT(max_yaw_rate, 10.0) << rotor;
    EXPECT_LT(s.position_W_m.z(), 15.0) << rotor;
  }
}

TEST(RotorFault, ARotorAtAFractionDegradesTheVehicleWithoutDowningIt) {
  World healthy = hovering(5.0), weak = hovering(5.0);
  Setpoint sp;
  sp.position_W_m = Eigen::Vector3d(2.0, 0.0, 5.0);
  healthy.set_setpoint(0, sp);
  weak.set_setpoint(0, sp);
  weak.set_rotor_thrust_factor(0, 1, 0.8);
  double err_h = 0.0, err_w = 0.0, max_tilt = 0.0;
  for (int k = 0; k < 1600; ++k) {  // 4 s
    healthy.step();
    weak.step();
    err_h = std::max(err_h, std::abs(healthy.state(0).position_W_m.z() - 5.0));
    err_w = std::max(err_w, std::abs(weak.state(0).position_W_m.z() - 5.0));
    max_tilt = std::max(max_tilt, tilt_rad(weak.state(0)));
  }
  std::printf(
      "rotor 1 at 0.8: max |z - 5| %.3f m (healthy %.3f m), max tilt %.1f deg, end "
      "(%.3f, %.3f, %.3f)\n",
      err_w, err_h, max_tilt * 180 / M_PI, weak.state(0).position_W_m.x(),
      weak.state(0).position_W_m.y(), weak.state(0).position_W_m.z());
  EXPECT_GT(err_w, err_h);                                // it degrades
  EXPECT_LT(max_tilt, M_PI / 4);                          // but keeps its attitude
  EXPECT_NEAR(weak.state(0).position_W_m.z(), 5.0, 0.5);  // and flies on
}

TEST(RotorFault, AFactorOfOneIsTheHealthyVehicleBitForBit) {
  World a = hovering(3.0), b = hovering(3.0);
  Setpoint sp;
  sp.position_W_m = Eigen::Vector3d(1.0, -1.0, 3.5);
  a.set_setpoint(0, sp);
  b.set_setpoint(0, sp);
  b.set_rotor_thrust_factor(0, 2, 1.0);
  for (int k = 0; k < 400; ++k) {
    a.step();
    b.step();
    ASSERT_EQ(bytes_of(a.state(0)), bytes_of(b.state(0))) << k;
  }
}

TEST(RotorFault, BadRotorsAndFactorsAreRefused) {
  World w = hovering(3.0);
  EXPECT_THROW(w.set_rotor_thrust_factor(0, 4, 0.5), std::out_of_range);
  EXPECT_THROW(w.set_rotor_thrust_factor(0, -1, 0.5), std::out_of_range);
  EXPECT_THROW(w.set_rotor_thrust_factor(1, 0, 0.5), std::out_of_range);
  EXPECT_THROW(w.set_rotor_thrust_factor(0, 0, 1.5), std::invalid_argument);
  EXPECT_THROW(w.set_rotor_thrust_factor(0, 0, -0.1), std::invalid_argument);
  EXPECT_THROW(w.set_rotor_thrust_factor(0, 0, std::numeric_limits<double>::quiet_NaN()),
               std::invalid_argument);
  EXPECT_THROW(w.rotor_thrust_factor(0, 4), std::out_of_range);
  EXPECT_EQ(w.rotor_thrust_factor(0, 0), 1.0);
}

}  // namespace
}  // namespace skein::sim
