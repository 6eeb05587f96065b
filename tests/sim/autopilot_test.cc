#include "sim/autopilot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

namespace skein::sim {
namespace {

constexpr double kG = 9.81;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

VehicleState hover_state(const QuadrotorParams& q, const Eigen::Vector3d& p) {
  VehicleState s;
  s.position_W_m = p;
  s.rotor_speed_radps.fill(hover_rotor_speed_radps(q, kG));
  return s;
}

// Independent reference for the mixer: thrust and body torques from rotor speeds, written from the
// rotor layout (not from the autopilot's matrix).
void wrench_from_speeds(const QuadrotorParams& q, const std::array<double, 4>& w, double* thrust,
                        Eigen::Vector3d* torque) {
  *thrust = 0.0;
  torque->setZero();
  for (int i = 0; i < 4; ++i) {
    const double f = q.thrust_coeff_N_per_radps2 * w[i] * w[i];
    const Eigen::Vector3d r = rotor_position_B_m(q, i);
    *thrust += f;
    *torque += r.cross(Eigen::Vector3d(0, 0, f));
    torque->z() -= rotor_spin_direction(i) * q.drag_torque_coeff_Nm_per_radps2 * w[i] * w[i];
  }
}

void expect_finite(const AutopilotOutput& out, const QuadrotorParams& q) {
  for (double w : out.rotor_speed_cmd_radps) {
    ASSERT_TRUE(std::isfinite(w));
    EXPECT_GE(w, q.rotor_speed_min_radps);
    EXPECT_LE(w, q.rotor_speed_max_radps);
  }
  EXPECT_TRUE(out.accel_des_W_mps2.allFinite());
  EXPECT_TRUE(out.torque_des_B_Nm.allFinite());
  EXPECT_TRUE(out.torque_cmd_B_Nm.allFinite());
  EXPECT_TRUE(std::isfinite(out.thrust_des_N));
  EXPECT_TRUE(std::isfinite(out.thrust_cmd_N));
}

TEST(Autopilot, HoverAtSetpointCommandsWeightAndNoTorque) {
  const QuadrotorParams q;
  const Autopilot ap(q, AutopilotParams{});
  Setpoint sp;
  sp.position_W_m = Eigen::Vector3d(1, 2, 3);
  const AutopilotOutput out = ap.update(hover_state(q, sp.position_W_m), sp);
  EXPECT_EQ(out.status, AutopilotStatus::ok);
  EXPECT_FALSE(out.saturation.any());
  EXPECT_NEAR(out.thrust_cmd_N, q.mass_kg * kG, 1e-12);
  EXPECT_NEAR(out.torque_cmd_B_Nm.norm(), 0.0, 1e-15);
  for (double w : out.rotor_speed_cmd_radps) {
    EXPECT_NEAR(w, hover_rotor_speed_radps(q, kG), 1e-9);
  }
}

// The outer loop is exactly the controller's model: a_des = k_p (p_sp - p) + k_d (v_sp - v) + a_ff.
TEST(Autopilot, PositionLoopIsExactlyTheModelWhenUnsaturated) {
  const QuadrotorParams q;
  AutopilotParams params;
  params.k_p_per_s2 = Eigen::Vector3d(4.0, 3.0, 5.0);
  params.k_d_per_s = Eigen::Vector3d(3.0, 2.5, 3.5);
  const Autopilot ap(q, params);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.3, 0.3);  // |a_des| stays below max_accel
  for (int trial = 0; trial < 200; ++trial) {
    VehicleState s = hover_state(q, Eigen::Vector3d(u(rng), u(rng), u(rng)));
    s.velocity_W_mps = Eigen::Vector3d(u(rng), u(rng), u(rng));
    Setpoint sp;
    sp.position_W_m = Eigen::Vector3d(u(rng), u(rng), u(rng));
    sp.velocity_W_mps = Eigen::Vector3d(u(rng), u(rng), u(rng));
    sp.accel_W_mps2 = Eigen::Vector3d(u(rng), u(rng), u(rng));
    const Eigen::Vector3d expected =
        params.k_p_per_s2.cwiseProduct(sp.position_W_m - s.position_W_m) +
        params.k_d_per_s.cwiseProduct(sp.velocity_W_mps - s.velocity_W_mps) + sp.accel_W_mps2;
    const AutopilotOutput out = ap.update(s, sp);
    ASSERT_FALSE(out.saturation.accel);
    EXPECT_TRUE(out.accel_des_W_mps2.isApprox(expected, 1e-14)) << trial;
  }
}

TEST(Autopilot, AccelerationAndTiltLimits) {
  const QuadrotorParams q;
  AutopilotParams params;
  params.max_accel_mps2 = 5.0;
  params.max_tilt_rad = 0.3;
  const Autopilot ap(q, params);
  Setpoint sp;
  sp.position_W_m = Eigen::Vector3d(100, 0, 0);
  const AutopilotOutput out = ap.update(hover_state(q, Eigen::Vector3d::Zero()), sp);
  EXPECT_TRUE(out.saturation.accel);
  EXPECT_DOUBLE_EQ(out.accel_des_W_mps2.x(), 5.0);
  // 5 m/s^2 horizontally needs atan(5 / g) = 0.47 rad > 0.3: the tilt limit acts
  EXPECT_TRUE(out.saturation.tilt);
}

TEST(Autopilot, MixerDeliversTheDemandWhenUnsaturated) {
  const QuadrotorParams q;
  const Autopilot ap(q, AutopilotParams{});
  VehicleState s = hover_state(q, Eigen::Vector3d::Zero());
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d(1, 2, 3).normalized()));
  s.angular_velocity_B_radps = Eigen::Vector3d(0.1, -0.2, 0.05);
  Setpoint sp;
  sp.position_W_m = Eigen::Vector3d(0.1, -0.05, 0.02);
  sp.yaw_rad = 0.02;
  const AutopilotOutput out = ap.update(s, sp);
  ASSERT_FALSE(out.saturation.any());
  double thrust;
  Eigen::Vector3d torque;
  wrench_from_speeds(q, out.rotor_speed_cmd_radps, &thrust, &torque);
  EXPECT_NEAR(thrust, out.thrust_des_N, 1e-12);
  EXPECT_NEAR((torque - out.torque_des_B_Nm).norm(), 0.0, 1e-15);
  EXPECT_NEAR(thrust, out.thrust_cmd_N, 1e-12);
}

// Huge roll and yaw demands: roll is delivered (thrust shifted), yaw gets what is left.
TEST(Autopilot, MixerSaturationPrioritisesRollPitchOverYaw) {
  const QuadrotorParams q;
  const Autopilot ap(q, AutopilotParams{});
  VehicleState s = hover_state(q, Eigen::Vector3d::Zero());
  // a 0.6 rad roll error and a 1.2 rad yaw error
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitX()));
  const AutopilotOutput out = ap.update(s, Setpoint{});
  expect_finite(out, q);
  EXPECT_TRUE(out.saturation.yaw);
  EXPECT_FALSE(out.saturation.roll_pitch);
  double thrust;
  Eigen::Vector3d torque;
  wrench_from_speeds(q, out.rotor_speed_cmd_radps, &thrust, &torque);
  EXPECT_NEAR(torque.x(), out.torque_des_B_Nm.x(), 1e-12 * 1e3);
  EXPECT_NEAR(torque.y(), out.torque_des_B_Nm.y(), 1e-9);
  EXPECT_LT(std::abs(torque.z()), std::abs(out.torque_des_B_Nm.z()));
  EXPECT_GE(torque.z() * out.torque_des_B_Nm.z(), 0.0);  // never the wrong way
}

TEST(Autopilot, RefusesNonFiniteSetpointAndHoldsPosition) {
  const QuadrotorParams q;
  const Autopilot ap(q, AutopilotParams{});
  const VehicleState s = hover_state(q, Eigen::Vector3d(1, 1, 1));
  for (double bad : {kNaN, kInf, -kInf}) {
    for (int field = 0; field < 4; ++field) {
      Setpoint sp;
      sp.position_W_m = Eigen::Vector3d(5, 5, 5);
      if (field == 0) sp.position_W_m.y() = bad;
      if (field == 1) sp.velocity_W_mps.x() = bad;
      if (field == 2) sp.accel_W_mps2.z() = bad;
      if (field == 3) sp.yaw_rad = bad;
      const AutopilotOutput out = ap.update(s, sp);
      EXPECT_EQ(out.status, AutopilotStatus::refused_nan);
      expect_finite(out, q);
      // holding the current position from rest: hover
      EXPECT_NEAR(out.accel_des_W_mps2.norm(), 0.0, 1e-15);
      EXPECT_NEAR(out.thrust_cmd_N, q.mass_kg * kG, 1e-12);
    }
  }
}

TEST(Autopilot, RefusesNonFiniteStateWithHoverCommand) {
  const QuadrotorParams q;
  const Autopilot ap(q, AutopilotParams{});
  for (int field = 0; field < 4; ++field) {
    VehicleState s = hover_state(q, Eigen::Vector3d::Zero());
    if (field == 0) s.position_W_m.x() = kNaN;
    if (field == 1) s.velocity_W_mps.y() = kInf;
    if (field == 2) s.angular_velocity_B_radps.z() = kNaN;
    if (field == 3) s.q_WB.coeffs()(1) = kNaN;
    const AutopilotOutput out = ap.update(s, Setpoint{});
    EXPECT_EQ(out.status, AutopilotStatus::refused_nan);
    expect_finite(out, q);
    for (double w : out.rotor_speed_cmd_radps) {
      EXPECT_DOUBLE_EQ(w, hover_rotor_speed_radps(q, kG));
    }
  }
}

// Fuzz: wild but finite states and setpoints never produce a NaN or an out-of-range command.
TEST(Autopilot, NeverCommandsNaN) {
  for (const auto& name : quadrotor_preset_names()) {
    const QuadrotorParams q = quadrotor_preset(name);
    const Autopilot ap(q, AutopilotParams{});
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::uniform_real_distribution<double> expo(-6.0, 6.0);
    for (int trial = 0; trial < 20000; ++trial) {
      auto wild = [&]() { return u(rng) * std::pow(10.0, expo(rng)); };
      VehicleState s;
      s.position_W_m = Eigen::Vector3d(wild(), wild(), wild());
      s.velocity_W_mps = Eigen::Vector3d(wild(), wild(), wild());
      s.angular_velocity_B_radps = Eigen::Vector3d(wild(), wild(), wild()) * 1e-3;
      s.q_WB = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng));
      if (s.q_WB.norm() < 1e-3) s.q_WB = Eigen::Quaterniond::Identity();
      Setpoint sp;
      sp.position_W_m = Eigen::Vector3d(wild(), wild(), wild());
      sp.velocity_W_mps = Eigen::Vector3d(wild(), wild(), wild());
      sp.accel_W_mps2 = Eigen::Vector3d(wild(), wild(), wild());
      sp.yaw_rad = wild();
      const AutopilotOutput out = ap.update(s, sp);
      expect_finite(out, q);
      if (::testing::Test::HasFailure()) {
        FAIL() << name << " trial " << trial;
      }
    }
  }
}

TEST(AutopilotParams, InvalidFieldsAreRejectedByName) {
  auto expect_rejected = [](const AutopilotParams& p, const std::string& needle) {
    try {
      validate(p);
      FAIL() << "accepted, expected " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  AutopilotParams p;
  EXPECT_NO_THROW(validate(p));
  p.k_p_per_s2.y() = 0.0;
  expect_rejected(p, "k_p_per_s2(1)");
  p = {};
  p.k_d_per_s.z() = kNaN;
  expect_rejected(p, "k_d_per_s(2)");
  p = {};
  p.k_R_per_s2.x() = -1.0;
  expect_rejected(p, "k_R_per_s2(0)");
  p = {};
  p.max_tilt_rad = 2.0;
  expect_rejected(p, "max_tilt_rad = 2");
  p = {};
  p.max_accel_mps2 = 0.0;
  expect_rejected(p, "max_accel_mps2 = 0");
  // the constructor validates both sets
  QuadrotorParams q;
  q.mass_kg = -1.0;
  EXPECT_THROW(Autopilot(q, AutopilotParams{}), std::invalid_argument);
}

TEST(Autopilot, YawOfQuaternion) {
  for (double yaw : {-3.0, -1.0, 0.0, 0.5, 2.0, 3.1}) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()));
    EXPECT_NEAR(yaw_rad(q), yaw, 1e-12);
  }
}

}  // namespace
}  // namespace skein::sim
