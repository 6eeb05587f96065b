// PD autopilot for one quadrotor, PX4 PositionControl style: const parameters, the vehicle state
// and the setpoint go in, rotor speed commands and a status come out; update() is const and keeps
// no state, so one Autopilot can serve any number of identical vehicles.
//
// Cascade (docs/sim.md):
//   1. position/velocity PD: a_des = k_p (p_sp - p) + k_d (v_sp - v) + a_ff, clipped per axis to
//      +-max_accel. Unsaturated and with v_sp = a_ff = 0 this is exactly the controller's
//      prediction model, per axis  p' = v,  v' = k_p (u - p) - k_d v  (controller.md Sec. 2,
//      paper eq. (1)); defaults k_p = 4 s^-2, k_d = 3 s^-1.
//   2. thrust vector F_des = m (a_des + g e_z) + drag compensation, tilt-limited (the vertical part
//   is
//      kept, the horizontal part shortened), desired attitude R_d from F_des and the yaw setpoint.
//   3. attitude PD on SO(3) (Lee, Leok, McClamroch, CDC 2010): e_R = 1/2 vee(R_d^T R - R^T R_d),
//      e_w = w; tau = J (-k_R e_R - k_w e_w) + w x J w; collective thrust = F_des,z / (R e_z)_z
//      (altitude first; F_des . R e_z beyond 60 deg of actual tilt).
//   4. motor mixing with saturation: roll/pitch first, then collective thrust (shifted to make
//   room),
//      then yaw with what is left; rotor speed commands w_i = sqrt(f_i / k_f) within the rotor
//      limits.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "sim/quadrotor.h"

namespace skein::sim {

// A vehicle's state as measured (here: the simulator's ground truth), SI units.
struct VehicleState {
  Eigen::Vector3d position_W_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  // rotates B vectors into W
  Eigen::Vector3d velocity_W_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity_B_radps = Eigen::Vector3d::Zero();  // body rates, in B
  std::array<double, kRotorCount> rotor_speed_radps{};  // actual rotor speeds (after motor lag)
};

// Yaw (rotation about z_W of the body x axis, ENU: 0 = facing east, +pi/2 = facing north), rad.
double yaw_rad(const Eigen::Quaterniond& q_WB);

// The acceleration the rotors give the body, in W: (sum_i k_f w_i^2 / m) R e_z - g e_z, from the
// actual rotor speeds and attitude (drag and contacts not included). What the attitude loop
// delivers of the commanded acceleration: the controller's lag state measures it
// (controller/vehicle_model.h, docs/robust_design.md §9.2).
Eigen::Vector3d thrust_acceleration_W(const VehicleState& state, const QuadrotorParams& params,
                                      double gravity_mps2);

// What the autopilot is asked to track. Velocity and acceleration are feedforward terms.
struct Setpoint {
  Eigen::Vector3d position_W_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_W_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_W_mps2 = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
};

struct AutopilotParams {
  // Translational PD, per world axis (x, y, z).
  Eigen::Vector3d k_p_per_s2 = Eigen::Vector3d::Constant(4.0);
  Eigen::Vector3d k_d_per_s = Eigen::Vector3d::Constant(3.0);
  // Per-axis limit on a_des (|a_des,a| <= max_accel), the a_max of controller.md Sec. 2.
  double max_accel_mps2 = 6.0;
  // Largest angle between z_B,des and z_W.
  double max_tilt_rad = 0.7853981633974483;  // 45 deg
  // Attitude PD gains, inertia-normalised (tau = J (-k_R e_R - k_w e_w) + w x J w), per body axis
  // (roll, pitch, yaw). Defaults: natural frequency 30 rad/s, damping 0.7 on roll/pitch, i.e. 15x
  // the 2 rad/s of the translational loop (tuned against the 15 ms motor lag, docs/sim.md);
  // 8 rad/s, damping 1 on yaw.
  Eigen::Vector3d k_R_per_s2{900.0, 900.0, 64.0};
  Eigen::Vector3d k_omega_per_s{42.0, 42.0, 16.0};
  // Add the vehicle's known linear drag (QuadrotorParams::linear_drag_B_Nspmps) to the thrust
  // demand so that the translational closed loop matches the model above.
  bool compensate_drag = true;
};

// Throws std::invalid_argument naming the field and the value: non-positive or non-finite gains,
// max_accel <= 0, max_tilt outside (0, pi/2).
void validate(const AutopilotParams& params);

enum class AutopilotStatus {
  ok,           // inputs finite, command computed
  refused_nan,  // a NaN/inf input was refused; see AutopilotOutput for the safe command used
};

// Which limits were active in this update (all false when the loop is linear).
struct AutopilotSaturation {
  bool accel = false;       // some |a_des,a| clipped to max_accel
  bool tilt = false;        // desired thrust vector tilted back to max_tilt
  bool thrust = false;      // collective thrust shifted to fit the rotor limits
  bool roll_pitch = false;  // roll/pitch torque scaled down to fit the rotor limits
  bool yaw = false;         // yaw torque scaled down to fit what roll/pitch/thrust left
  bool any() const { return accel || tilt || thrust || roll_pitch || yaw; }
};

struct AutopilotOutput {
  std::array<double, kRotorCount> rotor_speed_cmd_radps{};     // always finite, within rotor limits
  Eigen::Vector3d accel_des_W_mps2 = Eigen::Vector3d::Zero();  // after the per-axis limit
  double thrust_des_N = 0.0;                                   // collective thrust demanded
  Eigen::Vector3d torque_des_B_Nm = Eigen::Vector3d::Zero();   // body torque demanded
  double thrust_cmd_N = 0.0;                                   // what the mixer can deliver
  Eigen::Vector3d torque_cmd_B_Nm = Eigen::Vector3d::Zero();   // what the mixer can deliver
  AutopilotStatus status = AutopilotStatus::ok;
  AutopilotSaturation saturation;
};

class Autopilot {
 public:
  // Validates both parameter sets (throws std::invalid_argument).
  Autopilot(const QuadrotorParams& vehicle, const AutopilotParams& params,
            double gravity_mps2 = 9.81);

  // Never throws, never returns NaN. A non-finite setpoint is refused: the vehicle holds its
  // current position and yaw (status refused_nan). A non-finite state is refused: all rotors are
  // commanded to the hover speed (status refused_nan).
  AutopilotOutput update(const VehicleState& state, const Setpoint& setpoint) const;

  const QuadrotorParams& vehicle() const { return vehicle_; }
  const AutopilotParams& params() const { return params_; }
  double gravity_mps2() const { return gravity_mps2_; }
  double hover_rotor_speed_radps() const { return hover_speed_radps_; }

 private:
  QuadrotorParams vehicle_;
  AutopilotParams params_;
  double gravity_mps2_;
  double hover_speed_radps_;
  Eigen::Matrix4d mix_;    // [f_0..f_3] -> [thrust, tau_x, tau_y, tau_z]
  Eigen::Matrix4d unmix_;  // its inverse
};

}  // namespace skein::sim
