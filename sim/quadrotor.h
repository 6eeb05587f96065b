// Quadrotor rigid-body parameters: mass, inertia, rotor geometry, rotor and motor models.
//
// Body frame B is FLU: x forward, y left, z up (thrust along +z_B). The world frame W is ENU
// (x east, y north, z up; gravity along -z_W). See docs/sim.md.
//
// Rotors sit in an X configuration, numbered counter-clockwise seen from above:
//   rotor 0 front-right (+x,-y), rotor 1 front-left (+x,+y), rotor 2 rear-left (-x,+y),
//   rotor 3 rear-right (-x,-y), each at arm_length_m from the centre of mass, 45 deg off the axes.
// Spin directions alternate: rotors 0 and 2 spin counter-clockwise seen from above (angular
// velocity +z_B), rotors 1 and 3 clockwise. Per rotor, thrust f = k_f w^2 along +z_B and the
// reaction (drag) torque on the body is -spin * k_m w^2 about z_B.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace skein::sim {

inline constexpr int kRotorCount = 4;

struct QuadrotorParams {
  // Defaults: Bitcraze Crazyflie 2.x ("crazyflie2" preset). Mass, inertia, arm, rotor radius,
  // k_f, k_m and the linear drag come from gym-pybullet-drones' cf2x.urdf (Panerati et al.,
  // "Learning to Fly", IROS 2021), which takes them from Foerster, "System Identification of the
  // Crazyflie 2.0 Nano Quadrocopter", ETH Zurich BSc thesis, 2015, and Luis & Le Ny,
  // arXiv:1608.05786, 2016. cf2x.urdf gives k_f, k_m per rpm^2; here they are converted to
  // (rad/s)^2 (factor (60/2pi)^2). See quadrotor.cc and docs/sim.md for the derivations and the
  // values that are our assumptions.
  std::string name = "crazyflie2";
  double mass_kg = 0.027;
  // Inertia about the centre of mass in B, kg m^2. Must be symmetric positive definite and,
  // because Bullet integrates in principal axes, diagonal (B is the principal frame).
  Eigen::Matrix3d inertia_B_kgm2 = Eigen::Vector3d(1.4e-5, 1.4e-5, 2.17e-5).asDiagonal();
  double arm_length_m = 0.0397;                                    // centre of mass to rotor hub
  double rotor_radius_m = 0.0231348;                               // propeller radius
  double thrust_coeff_N_per_radps2 = 2.8815744627880866e-08;       // k_f: f = k_f w^2 per rotor
  double drag_torque_coeff_Nm_per_radps2 = 7.240411783081459e-10;  // k_m: |tau_z| = k_m w^2
  double motor_time_constant_s = 0.015;  // first-order lag from commanded to actual rotor speed
  double rotor_speed_min_radps = 0.0;
  double rotor_speed_max_radps = 2273.8547844853015;  // thrust-to-weight 2.25 (cf2x.urdf), g = 9.81
  // Linear aerodynamic drag F_B = -diag(c) v_B (v_B: velocity in body axes), N/(m/s).
  Eigen::Vector3d linear_drag_B_Nspmps{0.005565486970506224, 0.005565486970506224,
                                       0.006252191115420785};
};

// Throws std::invalid_argument naming the field and the bad value: non-positive or non-finite mass,
// inertia not symmetric positive definite (or not diagonal, or violating the triangle inequality),
// non-positive arm/rotor radius/coefficients/time constant, rotor limits inverted or negative,
// negative drag, any NaN/inf.
void validate(const QuadrotorParams& params);

// Known names: "crazyflie2" (the default above), "hummingbird" (AscTec Hummingbird as published
// in ETH ASL's RotorS simulator). Throws std::invalid_argument listing the known names otherwise.
QuadrotorParams quadrotor_preset(const std::string& name);
std::vector<std::string> quadrotor_preset_names();

// Arm length plus rotor radius: a sphere about the centre of mass that contains the rotor disks.
double bounding_radius_m(const QuadrotorParams& params);

// Rotor hub position in B (see the numbering above), metres.
Eigen::Vector3d rotor_position_B_m(const QuadrotorParams& params, int rotor);
// +1: counter-clockwise seen from above (rotors 0, 2); -1: clockwise (rotors 1, 3).
int rotor_spin_direction(int rotor);

// Rotor speed giving thrust m g / 4 per rotor, rad/s.
double hover_rotor_speed_radps(const QuadrotorParams& params, double gravity_mps2);
// Total thrust at rotor_speed_max over weight.
double thrust_to_weight(const QuadrotorParams& params, double gravity_mps2);

}  // namespace skein::sim
