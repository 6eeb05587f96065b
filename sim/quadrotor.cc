#include "sim/quadrotor.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>

#include "sim/errors.h"

namespace skein::sim {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& why, double value) {
  throw_invalid_value("QuadrotorParams." + field, value, why);
}

void require_positive(const std::string& field, double value) {
  if (!std::isfinite(value)) fail(field, "must be finite", value);
  if (!(value > 0.0)) fail(field, "must be positive", value);
}

QuadrotorParams crazyflie2() {
  // Bitcraze Crazyflie 2.x, as in gym-pybullet-drones assets/cf2x.urdf (Panerati et al., IROS
  // 2021), who take it from Foerster (ETH 2015) and Luis & Le Ny (arXiv:1608.05786):
  //   mass 0.027 kg, ixx = iyy = 1.4e-5, izz = 2.17e-5 kg m^2, arm 0.0397 m, prop radius 0.0231348
  //   m, kf = 3.16e-10 N/rpm^2, km = 7.94e-12 N m/rpm^2, thrust2weight 2.25, max speed 30 km/h,
  //   drag_coeff_xy = 9.1785e-7, drag_coeff_z = 10.311e-7 kg/rad (their drag is
  //   -drag_coeff * sum_i(w_i) * v_B, w in rad/s).
  // Ours: k_f, k_m converted to (rad/s)^2; rotor_speed_max from thrust2weight; the rotor drag
  // linearised at hover, c = drag_coeff * 4 w_hover. The motor time constant is not in cf2x.urdf:
  // 0.015 s is our assumption, between the 0.005 s of RotorPy's Crazyflie model and the 0.025 s
  // (40 rad/s pole) of the cf-model Simulink model; docs/sim.md says so.
  // The struct's defaults are this preset, written out as numbers (computed as above; the
  // derivation is checked in tests/sim/quadrotor_test.cc).
  return QuadrotorParams{};
}

QuadrotorParams hummingbird() {
  // AscTec Hummingbird as published in ETH ASL's RotorS (rotors_description/urdf/hummingbird.xacro,
  // Furrer et al., "RotorS - A Modular Gazebo MAV Simulator Framework", Springer 2016):
  //   body mass 0.68 kg + 4 rotors of 0.009 kg, ixx = iyy = 0.007, izz = 0.012 kg m^2, arm 0.17 m,
  //   rotor radius 0.1 m, motor_constant 8.54858e-6 N/(rad/s)^2, moment_constant 0.016 m,
  //   time_constant_up 0.0125 s (down 0.025 s), max_rot_velocity 838 rad/s,
  //   rotor_drag_coefficient 8.06428e-5 N/((m/s)(rad/s)) per rotor.
  // Ours: one motor time constant (the "up" one); X layout (RotorS flies it as "+": same arm, the
  // mixer differs); horizontal drag linearised at hover (4 w_hover * rotor drag), no vertical drag.
  QuadrotorParams p;
  p.name = "hummingbird";
  p.mass_kg = 0.68 + 4 * 0.009;
  p.inertia_B_kgm2 = Eigen::Vector3d(0.007, 0.007, 0.012).asDiagonal();
  p.arm_length_m = 0.17;
  p.rotor_radius_m = 0.1;
  p.thrust_coeff_N_per_radps2 = 8.54858e-6;
  p.drag_torque_coeff_Nm_per_radps2 = 0.016 * 8.54858e-6;
  p.motor_time_constant_s = 0.0125;
  p.rotor_speed_min_radps = 0.0;
  p.rotor_speed_max_radps = 838.0;
  const double hover = std::sqrt(p.mass_kg * 9.81 / (4.0 * p.thrust_coeff_N_per_radps2));
  const double c = 4.0 * hover * 8.06428e-5;
  p.linear_drag_B_Nspmps = Eigen::Vector3d(c, c, 0.0);
  return p;
}

}  // namespace

void validate(const QuadrotorParams& p) {
  require_positive("mass_kg", p.mass_kg);
  const Eigen::Matrix3d& J = p.inertia_B_kgm2;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(J(r, c))) {
        fail("inertia_B_kgm2(" + std::to_string(r) + "," + std::to_string(c) + ")",
             "must be finite", J(r, c));
      }
    }
  }
  const double scale = J.cwiseAbs().maxCoeff();
  for (int r = 0; r < 3; ++r) {
    for (int c = r + 1; c < 3; ++c) {
      if (std::abs(J(r, c) - J(c, r)) > 1e-12 * scale) {
        fail("inertia_B_kgm2(" + std::to_string(r) + "," + std::to_string(c) + ")",
             "inertia must be symmetric", J(r, c));
      }
    }
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(J);
  if (!(eig.eigenvalues().minCoeff() > 0.0)) {
    fail("inertia_B_kgm2", "must be positive definite; smallest eigenvalue is",
         eig.eigenvalues().minCoeff());
  }
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      if (r != c && std::abs(J(r, c)) > 1e-9 * scale) {
        fail(
            "inertia_B_kgm2(" + std::to_string(r) + "," + std::to_string(c) + ")",
            "must be diagonal (B must be the principal frame; Bullet integrates in principal axes)",
            J(r, c));
      }
    }
  }
  const Eigen::Vector3d d = J.diagonal();
  for (int a = 0; a < 3; ++a) {
    const double other = d((a + 1) % 3) + d((a + 2) % 3);
    if (d(a) > other * (1.0 + 1e-12)) {
      fail("inertia_B_kgm2(" + std::to_string(a) + "," + std::to_string(a) + ")",
           "violates the triangle inequality of a physical inertia (J_aa <= sum of the other two)",
           d(a));
    }
  }
  require_positive("arm_length_m", p.arm_length_m);
  require_positive("rotor_radius_m", p.rotor_radius_m);
  require_positive("thrust_coeff_N_per_radps2", p.thrust_coeff_N_per_radps2);
  require_positive("drag_torque_coeff_Nm_per_radps2", p.drag_torque_coeff_Nm_per_radps2);
  require_positive("motor_time_constant_s", p.motor_time_constant_s);
  if (!std::isfinite(p.rotor_speed_min_radps) || p.rotor_speed_min_radps < 0.0) {
    fail("rotor_speed_min_radps", "must be finite and >= 0", p.rotor_speed_min_radps);
  }
  require_positive("rotor_speed_max_radps", p.rotor_speed_max_radps);
  if (!(p.rotor_speed_max_radps > p.rotor_speed_min_radps)) {
    fail("rotor_speed_max_radps",
         "rotor limits inverted: must exceed rotor_speed_min_radps = " +
             std::to_string(p.rotor_speed_min_radps),
         p.rotor_speed_max_radps);
  }
  for (int a = 0; a < 3; ++a) {
    const double c = p.linear_drag_B_Nspmps(a);
    if (!std::isfinite(c) || c < 0.0) {
      fail("linear_drag_B_Nspmps(" + std::to_string(a) + ")", "must be finite and >= 0", c);
    }
  }
}

std::vector<std::string> quadrotor_preset_names() { return {"crazyflie2", "hummingbird"}; }

QuadrotorParams quadrotor_preset(const std::string& name) {
  if (name == "crazyflie2") return crazyflie2();
  if (name == "hummingbird") return hummingbird();
  std::string known;
  for (const auto& n : quadrotor_preset_names()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown quadrotor preset \"" + name + "\"; known presets: " + known);
}

double bounding_radius_m(const QuadrotorParams& p) { return p.arm_length_m + p.rotor_radius_m; }

Eigen::Vector3d rotor_position_B_m(const QuadrotorParams& p, int rotor) {
  // X layout, counter-clockwise from front-right: signs of (x, y) per rotor.
  static constexpr double kSx[kRotorCount] = {1.0, 1.0, -1.0, -1.0};
  static constexpr double kSy[kRotorCount] = {-1.0, 1.0, 1.0, -1.0};
  const double a = p.arm_length_m * std::sqrt(0.5);
  const int i = ((rotor % kRotorCount) + kRotorCount) % kRotorCount;
  return Eigen::Vector3d(kSx[i] * a, kSy[i] * a, 0.0);
}

int rotor_spin_direction(int rotor) { return (rotor % 2 == 0) ? 1 : -1; }

double hover_rotor_speed_radps(const QuadrotorParams& p, double gravity_mps2) {
  return std::sqrt(p.mass_kg * gravity_mps2 / (kRotorCount * p.thrust_coeff_N_per_radps2));
}

double thrust_to_weight(const QuadrotorParams& p, double gravity_mps2) {
  return kRotorCount * p.thrust_coeff_N_per_radps2 * p.rotor_speed_max_radps *
         p.rotor_speed_max_radps / (p.mass_kg * gravity_mps2);
}

}  // namespace skein::sim
