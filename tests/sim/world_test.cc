#include "sim/world.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/sim/sim_test_support.h"

namespace skein::sim {
namespace {

constexpr double kG = 9.81;
constexpr int kStepsPerSecond = 400;

double total_thrust_N(const QuadrotorParams& q, const VehicleState& s) {
  double t = 0.0;
  for (double w : s.rotor_speed_radps) t += q.thrust_coeff_N_per_radps2 * w * w;
  return t;
}

using testing::bytes_of;

TEST(World, CountsTimeInIntegerStepsAndBulletTakesExactlyOneStepEach) {
  World world;
  world.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d::Zero(), 0.0);
  EXPECT_EQ(world.step_count(), 0);
  world.step(1000);
  EXPECT_EQ(world.step_count(), 1000);
  EXPECT_EQ(world.bullet_internal_steps(), 1000);
  EXPECT_DOUBLE_EQ(world.time_s(), 2.5);
  // also with a step that is not a nice binary fraction
  World odd(WorldParams{1.0 / 333.0, kG, 0});
  odd.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d::Zero(), 0.0);
  odd.step(999);
  EXPECT_EQ(odd.bullet_internal_steps(), 999);
}

// Gravity is -z: asked to descend fast, the vehicle accelerates downwards at the clipped
// a_des = -max_accel (6 m/s^2), i.e. rotor thrust m (g - 6) plus gravity -m g.
TEST(World, GravityPointsDownAndTheLoopDeliversTheClippedAcceleration) {
  World world;
  world.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d::Zero(), 0.0);
  Setpoint sp;
  sp.position_W_m = Eigen::Vector3d(0, 0, -1000);
  world.set_setpoint(0, sp);
  world.step(kStepsPerSecond / 2);
  const VehicleState s = world.state(0);
  EXPECT_TRUE(world.last_output(0).saturation.accel);
  EXPECT_DOUBLE_EQ(world.last_output(0).accel_des_W_mps2.z(), -6.0);
  // -6 m/s^2 for 0.5 s, less the ~15 ms motor lag, less a little drag
  EXPECT_LT(s.velocity_W_mps.z(), -2.8);
  EXPECT_GT(s.velocity_W_mps.z(), -3.0);
  EXPECT_NEAR(s.position_W_m.head<2>().norm(), 0.0, 1e-9);
}

TEST(World, HoverThrustEqualsWeight) {
  for (const auto& name : quadrotor_preset_names()) {
    const QuadrotorParams q = quadrotor_preset(name);
    World world;
    world.add_vehicle(q, AutopilotParams{}, Eigen::Vector3d(0, 0, 2), 0.3);
    world.step(4 * kStepsPerSecond);
    const VehicleState s = world.state(0);
    EXPECT_NEAR(total_thrust_N(q, s), q.mass_kg * kG, 0.005 * q.mass_kg * kG) << name;
    EXPECT_NEAR((s.position_W_m - Eigen::Vector3d(0, 0, 2)).norm(), 0.0, 1e-6) << name;
    EXPECT_NEAR(yaw_rad(s.q_WB), 0.3, 1e-9) << name;
  }
}

struct StepResult {
  double max_model_error_m = 0.0;  // max |p(t) - p_model(t)| over the run
  double settle_time_s = 0.0;      // last time outside the 2% / 0.02 m band
  double overshoot_m = 0.0;
  double max_cross_axis_m = 0.0;  // largest excursion of the other two axes
  bool saturated = false;
};

StepResult run_step(const QuadrotorParams& q, int axis, double seconds = 6.0) {
  World world;
  const Eigen::Vector3d start(0, 0, 1);
  world.add_vehicle(q, AutopilotParams{}, start, 0.0);
  Setpoint sp;
  sp.position_W_m = start;
  sp.position_W_m(axis) += 1.0;
  world.set_setpoint(0, sp);
  StepResult r;
  const AutopilotParams ap;
  for (int k = 1; k <= static_cast<int>(seconds * kStepsPerSecond); ++k) {
    world.step();
    const double t = world.time_s();
    const double y = world.state(0).position_W_m(axis) - start(axis);
    const double ref = testing::model_step_response(ap.k_p_per_s2(axis), ap.k_d_per_s(axis), t);
    r.max_model_error_m = std::max(r.max_model_error_m, std::abs(y - ref));
    if (std::abs(y - 1.0) > 0.02) r.settle_time_s = t;
    r.overshoot_m = std::max(r.overshoot_m, y - 1.0);
    r.saturated |= world.last_output(0).saturation.any();
    for (int other = 0; other < 3; ++other) {
      if (other != axis) {
        r.max_cross_axis_m = std::max(r.max_cross_axis_m,
                                      std::abs(world.state(0).position_W_m(other) - start(other)));
      }
    }
  }
  return r;
}

// The reference: p' = v, v' = k_p (u - p) - k_d v with k_p = 4, k_d = 3 settles (2%) in 2.87 s with
// 2.84% overshoot. Measured on the crazyflie2 preset (default autopilot): 2.69 s horizontally,
// 2.81 s vertically, overshoot 2.7%/2.8%, max deviation from the model 2.3 cm in x, y (the attitude
// loop's lag) and 0.6 cm in z (the motor lag), altitude dip 3 mm during a horizontal step.
// docs/sim.md quotes these bounds.
TEST(World, OneMetreStepSettlesAndTracksTheControllerModel) {
  const QuadrotorParams q;
  for (int axis = 0; axis < 3; ++axis) {
    const StepResult r = run_step(q, axis);
    SCOPED_TRACE("axis " + std::to_string(axis));
    EXPECT_LE(r.settle_time_s, 3.0);
    EXPECT_LE(r.overshoot_m, 0.035);
    EXPECT_LE(r.max_model_error_m, axis == 2 ? 0.01 : 0.03);
    EXPECT_LE(r.max_cross_axis_m, 0.005);
    EXPECT_FALSE(r.saturated);  // the linear regime
    std::printf(
        "crazyflie2 axis %d: settle %.3f s overshoot %.4f m model error %.4f m cross %.4f m\n",
        axis, r.settle_time_s, r.overshoot_m, r.max_model_error_m, r.max_cross_axis_m);
  }
}

// The hummingbird (RotorS) with the same inertia-normalised gains saturates its mixer briefly at
// the start of a horizontal step (its torque authority is smaller relative to J): it still settles
// like the model, but with a larger altitude dip.
TEST(World, HummingbirdStepSettlesToo) {
  const QuadrotorParams q = quadrotor_preset("hummingbird");
  for (int axis = 0; axis < 3; ++axis) {
    const StepResult r = run_step(q, axis);
    SCOPED_TRACE("axis " + std::to_string(axis));
    EXPECT_LE(r.settle_time_s, 3.0);
    EXPECT_LE(r.overshoot_m, 0.035);
    EXPECT_LE(r.max_model_error_m, 0.035);
    EXPECT_LE(r.max_cross_axis_m, 0.03);
    std::printf(
        "hummingbird axis %d: settle %.3f s overshoot %.4f m model error %.4f m cross %.4f m\n",
        axis, r.settle_time_s, r.overshoot_m, r.max_model_error_m, r.max_cross_axis_m);
  }
}

TEST(World, YawStepSettlesWithoutMovingThePosition) {
  World world;
  const Eigen::Vector3d start(1, 2, 3);
  world.add_vehicle(QuadrotorParams{}, AutopilotParams{}, start, 0.0);
  Setpoint sp;
  sp.position_W_m = start;
  sp.yaw_rad = 1.0;
  world.set_setpoint(0, sp);
  double settle = 0.0, overshoot = 0.0;
  for (int k = 1; k <= 3 * kStepsPerSecond; ++k) {
    world.step();
    const double yaw = yaw_rad(world.state(0).q_WB);
    if (std::abs(yaw - 1.0) > 0.02) settle = world.time_s();
    overshoot = std::max(overshoot, yaw - 1.0);
  }
  EXPECT_LE(settle, 1.0);  // yaw loop: 8 rad/s, critically damped (0.73 s to 2%)
  EXPECT_LE(overshoot, 0.02);
  EXPECT_NEAR(yaw_rad(world.state(0).q_WB), 1.0, 1e-3);
  EXPECT_LE((world.state(0).position_W_m - start).norm(), 1e-3);
}

// Velocity and acceleration feedforward: a 1 m radius circle at 1 rad/s (1 m/s, 1 m/s^2) with the
// full reference (p, v, a) is tracked to within 3 cm (1.3 cm measured) after the start transient;
// the feedforward-free loop lags by exactly the model's steady-state error.
TEST(World, FeedforwardTracksACircle) {
  auto run = [](bool feedforward) {
    World world;
    world.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(1, 0, 1), 0.0);
    double max_err = 0.0;
    for (int k = 0; k < 10 * kStepsPerSecond; ++k) {
      const double t = world.time_s();
      Setpoint sp;
      sp.position_W_m = Eigen::Vector3d(std::cos(t), std::sin(t), 1.0);
      if (feedforward) {
        sp.velocity_W_mps = Eigen::Vector3d(-std::sin(t), std::cos(t), 0.0);
        sp.accel_W_mps2 = Eigen::Vector3d(-std::cos(t), -std::sin(t), 0.0);
      }
      world.set_setpoint(0, sp);
      world.step();
      if (world.time_s() > 5.0) {
        max_err = std::max(max_err, (world.state(0).position_W_m - sp.position_W_m).norm());
      }
    }
    return max_err;
  };
  const double with_ff = run(true), without_ff = run(false);
  EXPECT_LT(with_ff, 0.03);
  // Without feedforward the model itself lags: H(jw) = k_p / (k_p - w^2 + j k_d w) = 4 / (3 + 3j)
  // at w = 1, so the steady error on the circle is |1 - H| = |1/3 + 2j/3| = 0.745 m. The simulated
  // vehicle reproduces the model's number.
  EXPECT_NEAR(without_ff, std::abs(1.0 - 4.0 / std::complex<double>(3.0, 3.0)), 0.02);
  std::printf("circle tracking error: %.4f m with feedforward, %.4f m without\n", with_ff,
              without_ff);
}

// Identical runs are bit-identical (with wind, kicks and several vehicles), also when two worlds
// are stepped interleaved in one process.
TEST(World, SameSeedRunsAreBitIdentical) {
  auto build = [](std::uint64_t seed) {
    World w(WorldParams{1.0 / 400.0, kG, seed});
    for (int i = 0; i < 3; ++i) {
      w.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(i, 0, 1), 0.1 * i,
                    WindParams{0.01, 0.5});
      Setpoint sp;
      sp.position_W_m = Eigen::Vector3d(i + 1.0, 0.5 * i, 1.5);
      sp.yaw_rad = -0.2 * i;
      w.set_setpoint(i, sp);
    }
    return w;
  };
  World a = build(17), b = build(17), c = build(18);
  for (int k = 0; k < 2 * kStepsPerSecond; ++k) {
    if (k == 300) {
      a.apply_position_kick(1, Eigen::Vector3d(0.3, -0.2, 0));
      b.apply_position_kick(1, Eigen::Vector3d(0.3, -0.2, 0));
    }
    a.step();
    b.step();
    c.step();
  }
  bool seed_matters = false;
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(bytes_of(a.state(i)), bytes_of(b.state(i))) << i;
    const Eigen::Vector3d wa = a.wind_force_W_N(i), wb = b.wind_force_W_N(i);
    EXPECT_EQ(std::memcmp(wa.data(), wb.data(), sizeof(double) * 3), 0);
    seed_matters |= bytes_of(a.state(i)) != bytes_of(c.state(i));
  }
  EXPECT_TRUE(seed_matters);
}

// No collision response, no coupling: a vehicle's trajectory is the same, bit for bit, whether it
// flies alone or with another one passing straight through it.
TEST(World, VehiclesDoNotInterfere) {
  World alone, pair;
  const Eigen::Vector3d start(0, 0, 1);
  alone.add_vehicle(QuadrotorParams{}, AutopilotParams{}, start, 0.0);
  pair.add_vehicle(QuadrotorParams{}, AutopilotParams{}, start, 0.0);
  pair.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(2, 0, 1), 0.0);
  Setpoint sp;
  sp.position_W_m = Eigen::Vector3d(2, 0, 1);
  alone.set_setpoint(0, sp);
  pair.set_setpoint(0, sp);
  Setpoint other;
  other.position_W_m = start;  // the two swap places: they overlap on the way
  pair.set_setpoint(1, other);
  double closest = 1e9;
  for (int k = 0; k < 4 * kStepsPerSecond; ++k) {
    alone.step();
    pair.step();
    closest = std::min(closest, (pair.state(0).position_W_m - pair.state(1).position_W_m).norm());
    ASSERT_EQ(bytes_of(alone.state(0)), bytes_of(pair.state(0))) << k;
  }
  EXPECT_LT(closest, 0.01);  // they really did pass through each other
}

// Bullet puts resting bodies to sleep after ~2 s; a vehicle that hovered 10 s must still respond.
TEST(World, NoSleepingAfterLongHover) {
  World world;
  const Eigen::Vector3d start(0, 0, 1);
  world.add_vehicle(QuadrotorParams{}, AutopilotParams{}, start, 0.0);
  world.step(10 * kStepsPerSecond);
  EXPECT_NEAR((world.state(0).position_W_m - start).norm(), 0.0, 1e-6);
  Setpoint sp;
  sp.position_W_m = start + Eigen::Vector3d(1, 0, 0);
  world.set_setpoint(0, sp);
  world.step(kStepsPerSecond);
  // the model gives 0.70 m after 1 s
  EXPECT_NEAR(world.state(0).position_W_m.x(), testing::model_step_response(4, 3, 1.0), 0.03);
}

TEST(World, KickMovesPositionByExactlyTheVectorAndKeepsVelocity) {
  World world;
  world.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(0, 0, 1), 0.0);
  Setpoint sp;
  sp.position_W_m = Eigen::Vector3d(3, 0, 1);
  world.set_setpoint(0, sp);
  world.step(200);
  std::mt19937_64 rng(2011);
  const Eigen::Vector3d kick = draw_bounded_kick(rng, Eigen::Vector3d(1.0, 1.0, 0.0));
  const VehicleState before = world.state(0);
  EXPECT_TRUE(world.apply_position_kick(0, kick));
  const VehicleState after = world.state(0);
  EXPECT_EQ(after.position_W_m, before.position_W_m + kick);
  EXPECT_EQ(after.velocity_W_mps, before.velocity_W_mps);
  EXPECT_EQ(after.angular_velocity_B_radps, before.angular_velocity_B_radps);
  EXPECT_EQ(after.q_WB.coeffs(), before.q_WB.coeffs());
  EXPECT_EQ(after.rotor_speed_radps, before.rotor_speed_radps);
  // and the kicked vehicle is integrated from there (no interpolation back)
  world.step();
  EXPECT_NEAR((world.state(0).position_W_m - after.position_W_m).norm(),
              after.velocity_W_mps.norm() / 400.0, 1e-4);
}

TEST(World, NonFiniteKickIsRefusedAndMovesNothing) {
  World world;
  world.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(0, 0, 1), 0.0);
  world.step(10);
  const VehicleState before = world.state(0);
  EXPECT_FALSE(world.apply_position_kick(0, Eigen::Vector3d(std::nan(""), 0, 0)));
  EXPECT_FALSE(world.apply_position_kick(0, Eigen::Vector3d(0, INFINITY, 0)));
  EXPECT_EQ(world.state(0).position_W_m, before.position_W_m);
}

TEST(World, WindForceIsBoundedAndPushes) {
  World world(WorldParams{1.0 / 400.0, kG, 5});
  const WindParams wind{0.005, 0.5};
  world.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(0, 0, 1), 0.0, wind);
  double max_offset = 0.0;
  for (int k = 0; k < 20 * kStepsPerSecond; ++k) {
    world.step();
    EXPECT_LE(world.wind_force_W_N(0).cwiseAbs().maxCoeff(), wind.max_force_N);
    max_offset =
        std::max(max_offset, (world.state(0).position_W_m - Eigen::Vector3d(0, 0, 1)).norm());
  }
  // a PD loop has no integrator: a force F offsets it by at most F / (m k_p) per axis at rest
  const double bound = wind.max_force_N / (QuadrotorParams{}.mass_kg * 4.0);
  EXPECT_GT(max_offset, 0.05 * bound);
  EXPECT_LT(max_offset, std::sqrt(3.0) * bound * 1.2);
}

TEST(World, NonFiniteSetpointIsRefusedAndTheVehicleHolds) {
  World world;
  world.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(0, 0, 1), 0.0);
  Setpoint sp;
  sp.position_W_m = Eigen::Vector3d(std::numeric_limits<double>::quiet_NaN(), 0, 1);
  world.set_setpoint(0, sp);
  world.step(kStepsPerSecond);
  EXPECT_EQ(world.refused_steps(0), kStepsPerSecond);
  const VehicleState s = world.state(0);
  EXPECT_TRUE(s.position_W_m.allFinite());
  EXPECT_NEAR((s.position_W_m - Eigen::Vector3d(0, 0, 1)).norm(), 0.0, 1e-6);
  EXPECT_EQ(world.last_output(0).status, AutopilotStatus::refused_nan);
}

TEST(World, RejectsBadInputs) {
  EXPECT_THROW(World(WorldParams{0.0, kG, 0}), std::invalid_argument);
  EXPECT_THROW(World(WorldParams{1.0 / 400, -1.0, 0}), std::invalid_argument);
  World world;
  QuadrotorParams weak;
  weak.rotor_speed_max_radps = 1000.0;  // thrust-to-weight 0.43
  try {
    world.add_vehicle(weak, AutopilotParams{}, Eigen::Vector3d::Zero(), 0.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rotor_speed_max_radps"), std::string::npos) << e.what();
  }
  QuadrotorParams bad;
  bad.mass_kg = 0.0;
  EXPECT_THROW(world.add_vehicle(bad, AutopilotParams{}, Eigen::Vector3d::Zero(), 0.0),
               std::invalid_argument);
  EXPECT_EQ(world.vehicle_count(), 0);
  EXPECT_THROW(world.state(0), std::out_of_range);
  EXPECT_THROW(world.set_setpoint(-1, Setpoint{}), std::out_of_range);
}

TEST(World, IsMovable) {
  World a;
  a.add_vehicle(QuadrotorParams{}, AutopilotParams{}, Eigen::Vector3d(0, 0, 1), 0.0);
  a.step(10);
  World b = std::move(a);
  b.step(10);
  EXPECT_EQ(b.step_count(), 20);
  EXPECT_EQ(b.vehicle_count(), 1);
  std::vector<World> worlds;
  worlds.push_back(std::move(b));
  worlds.emplace_back();
  worlds[0].step();
  EXPECT_EQ(worlds[0].step_count(), 21);
}

}  // namespace
}  // namespace skein::sim
