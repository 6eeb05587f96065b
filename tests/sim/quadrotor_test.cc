#include "sim/quadrotor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace skein::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Expects validate() to throw std::invalid_argument whose message contains every needle.
void expect_rejected(const QuadrotorParams& p, const std::string& field, const std::string& value) {
  try {
    validate(p);
    FAIL() << "accepted invalid params, expected an error naming " << field;
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(field), std::string::npos) << msg;
    EXPECT_NE(msg.find(value), std::string::npos) << msg;
  }
}

TEST(QuadrotorParams, DefaultsAreTheCrazyfliePresetAndValid) {
  const QuadrotorParams d;
  const QuadrotorParams p = quadrotor_preset("crazyflie2");
  EXPECT_EQ(d.name, "crazyflie2");
  EXPECT_EQ(d.mass_kg, p.mass_kg);
  EXPECT_EQ(d.thrust_coeff_N_per_radps2, p.thrust_coeff_N_per_radps2);
  EXPECT_EQ(d.rotor_speed_max_radps, p.rotor_speed_max_radps);
  EXPECT_NO_THROW(validate(d));
  for (const auto& name : quadrotor_preset_names()) {
    EXPECT_NO_THROW(validate(quadrotor_preset(name))) << name;
    EXPECT_EQ(quadrotor_preset(name).name, name);
  }
}

// The numbers written into the struct are the cf2x.urdf values converted as the comment says.
TEST(QuadrotorParams, CrazyflieNumbersFollowFromTheSource) {
  const QuadrotorParams p;
  const double rpm_per_radps = 60.0 / (2.0 * kPi);
  EXPECT_NEAR(p.thrust_coeff_N_per_radps2, 3.16e-10 * rpm_per_radps * rpm_per_radps, 1e-22);
  EXPECT_NEAR(p.drag_torque_coeff_Nm_per_radps2, 7.94e-12 * rpm_per_radps * rpm_per_radps, 1e-24);
  EXPECT_NEAR(thrust_to_weight(p, 9.81), 2.25, 1e-12);
  const double hover = hover_rotor_speed_radps(p, 9.81);
  EXPECT_NEAR(4.0 * p.thrust_coeff_N_per_radps2 * hover * hover, p.mass_kg * 9.81, 1e-15);
  EXPECT_NEAR(p.linear_drag_B_Nspmps.x(), 9.1785e-7 * 4.0 * hover, 1e-15);
  EXPECT_NEAR(p.linear_drag_B_Nspmps.z(), 10.311e-7 * 4.0 * hover, 1e-15);
  // capability claimed in docs/sim.md: >= 1 g horizontally at 45 deg tilt with T/W >= 2
  EXPECT_GE(thrust_to_weight(p, 9.81), 2.0);
  // 5 m/s against the linear drag needs far less than 1 g
  EXPECT_LT(p.linear_drag_B_Nspmps.x() * 5.0, 0.2 * p.mass_kg * 9.81);
}

TEST(QuadrotorParams, HummingbirdPresetMatchesRotorS) {
  const QuadrotorParams p = quadrotor_preset("hummingbird");
  EXPECT_DOUBLE_EQ(p.mass_kg, 0.716);
  EXPECT_DOUBLE_EQ(p.thrust_coeff_N_per_radps2, 8.54858e-6);
  EXPECT_DOUBLE_EQ(p.rotor_speed_max_radps, 838.0);
  EXPECT_GT(thrust_to_weight(p, 9.81), 3.0);
}

TEST(QuadrotorParams, UnknownPresetListsKnownNames) {
  try {
    quadrotor_preset("f450");
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("f450"), std::string::npos) << msg;
    EXPECT_NE(msg.find("crazyflie2"), std::string::npos) << msg;
    EXPECT_NE(msg.find("hummingbird"), std::string::npos) << msg;
  }
}

TEST(QuadrotorParams, InvalidFieldsAreRejectedByName) {
  QuadrotorParams p;
  p.mass_kg = 0.0;
  expect_rejected(p, "mass_kg", "0");
  p = {};
  p.mass_kg = -1.5;
  expect_rejected(p, "mass_kg", "-1.5");
  p = {};
  p.mass_kg = kNaN;
  expect_rejected(p, "mass_kg", "nan");
  p = {};
  p.inertia_B_kgm2(0, 1) = 1e-6;  // not symmetric
  expect_rejected(p, "inertia_B_kgm2(0,1)", "symmetric");
  p = {};
  p.inertia_B_kgm2(1, 1) = -1e-5;  // not positive definite
  expect_rejected(p, "inertia_B_kgm2", "positive definite");
  p = {};
  p.inertia_B_kgm2(2, 2) = 1e-3;  // J_zz > J_xx + J_yy: no physical body
  expect_rejected(p, "inertia_B_kgm2(2,2)", "triangle");
  p = {};
  p.inertia_B_kgm2(0, 1) = p.inertia_B_kgm2(1, 0) = 1e-6;  // symmetric PD but not principal
  expect_rejected(p, "inertia_B_kgm2(0,1)", "diagonal");
  p = {};
  p.inertia_B_kgm2(2, 0) = kNaN;
  expect_rejected(p, "inertia_B_kgm2(2,0)", "finite");
  p = {};
  p.rotor_speed_min_radps = 3000.0;  // above the max
  expect_rejected(p, "rotor_speed_max_radps", "inverted");
  p = {};
  p.rotor_speed_min_radps = -1.0;
  expect_rejected(p, "rotor_speed_min_radps", "-1");
  p = {};
  p.motor_time_constant_s = 0.0;
  expect_rejected(p, "motor_time_constant_s", "0");
  p = {};
  p.thrust_coeff_N_per_radps2 = std::numeric_limits<double>::infinity();
  expect_rejected(p, "thrust_coeff_N_per_radps2", "inf");
  p = {};
  p.arm_length_m = -0.1;
  expect_rejected(p, "arm_length_m", "-0.1");
  p = {};
  p.linear_drag_B_Nspmps.y() = -0.5;
  expect_rejected(p, "linear_drag_B_Nspmps(1)", "-0.5");
}

TEST(QuadrotorParams, RotorLayoutIsXWithAlternatingSpin) {
  const QuadrotorParams p;
  const double a = p.arm_length_m / std::sqrt(2.0);
  EXPECT_TRUE(rotor_position_B_m(p, 0).isApprox(Eigen::Vector3d(a, -a, 0)));
  EXPECT_TRUE(rotor_position_B_m(p, 1).isApprox(Eigen::Vector3d(a, a, 0)));
  EXPECT_TRUE(rotor_position_B_m(p, 2).isApprox(Eigen::Vector3d(-a, a, 0)));
  EXPECT_TRUE(rotor_position_B_m(p, 3).isApprox(Eigen::Vector3d(-a, -a, 0)));
  int spin_sum = 0;
  for (int i = 0; i < kRotorCount; ++i) {
    EXPECT_NEAR(rotor_position_B_m(p, i).norm(), p.arm_length_m, 1e-15);
    EXPECT_EQ(rotor_spin_direction(i), -rotor_spin_direction((i + 1) % kRotorCount));
    spin_sum += rotor_spin_direction(i);
  }
  EXPECT_EQ(spin_sum, 0);
  EXPECT_DOUBLE_EQ(bounding_radius_m(p), p.arm_length_m + p.rotor_radius_m);
}

}  // namespace
}  // namespace skein::sim
