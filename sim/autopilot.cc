#include "sim/autopilot.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sim/errors.h"

namespace skein::sim {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& why, double value) {
  throw_invalid_value("AutopilotParams." + field, value, why);
}

void require_positive3(const std::string& field, const Eigen::Vector3d& v) {
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(v(a)) || !(v(a) > 0.0)) {
      fail(field + "(" + std::to_string(a) + ")", "must be finite and positive", v(a));
    }
  }
}

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

bool finite_state(const VehicleState& s) {
  return finite(s.position_W_m) && finite(s.velocity_W_mps) && finite(s.angular_velocity_B_radps) &&
         s.q_WB.coeffs().allFinite() && s.q_WB.coeffs().norm() > 0.5;
}

bool finite_setpoint(const Setpoint& sp) {
  return finite(sp.position_W_m) && finite(sp.velocity_W_mps) && finite(sp.accel_W_mps2) &&
         std::isfinite(sp.yaw_rad);
}

Eigen::Vector3d vee(const Eigen::Matrix3d& S) { return Eigen::Vector3d(S(2, 1), S(0, 2), S(1, 0)); }

// 4. mixing with saturation: roll/pitch first, collective thrust shifted to make room, then yaw
//    with whatever margin is left (losing yaw is the least harmful). Fills the rotor speed
//    commands, the commanded wrench and the saturation flags of `out`.
void mix_with_saturation(const QuadrotorParams& vehicle, const Eigen::Matrix4d& mix,
                         const Eigen::Matrix4d& unmix, double thrust, const Eigen::Vector3d& tau,
                         AutopilotOutput& out) {
  const double kf = vehicle.thrust_coeff_N_per_radps2;
  const double f_lo = kf * vehicle.rotor_speed_min_radps * vehicle.rotor_speed_min_radps;
  const double f_hi = kf * vehicle.rotor_speed_max_radps * vehicle.rotor_speed_max_radps;
  Eigen::Vector4d f_rp = unmix * Eigen::Vector4d(0.0, tau.x(), tau.y(), 0.0);
  const Eigen::Vector4d f_yaw = unmix * Eigen::Vector4d(0.0, 0.0, 0.0, tau.z());
  const double spread = f_rp.maxCoeff() - f_rp.minCoeff();
  if (spread > f_hi - f_lo) {
    f_rp *= (f_hi - f_lo) / spread;
    out.saturation.roll_pitch = true;
  }
  double collective = thrust / kRotorCount;
  const double c_lo = f_lo - f_rp.minCoeff();
  const double c_hi = f_hi - f_rp.maxCoeff();
  const double c_fit = std::clamp(collective, c_lo, std::max(c_lo, c_hi));
  if (c_fit != collective) out.saturation.thrust = true;
  collective = c_fit;
  Eigen::Vector4d f = f_rp.array() + collective;
  double yaw_scale = 1.0;
  for (int i = 0; i < kRotorCount; ++i) {
    if (f_yaw(i) > 0.0) {
      yaw_scale = std::min(yaw_scale, std::max(0.0, f_hi - f(i)) / f_yaw(i));
    } else if (f_yaw(i) < 0.0) {
      yaw_scale = std::min(yaw_scale, std::min(0.0, f_lo - f(i)) / f_yaw(i));
    }
  }
  if (yaw_scale < 1.0) out.saturation.yaw = true;
  f += yaw_scale * f_yaw;

  for (int i = 0; i < kRotorCount; ++i) {
    const double speed = std::sqrt(std::max(0.0, f(i)) / kf);
    out.rotor_speed_cmd_radps[i] =
        std::clamp(speed, vehicle.rotor_speed_min_radps, vehicle.rotor_speed_max_radps);
    f(i) = kf * out.rotor_speed_cmd_radps[i] * out.rotor_speed_cmd_radps[i];
  }
  const Eigen::Vector4d wrench = mix * f;
  out.thrust_cmd_N = wrench(0);
  out.torque_cmd_B_Nm = wrench.tail<3>();
}

}  // namespace

double yaw_rad(const Eigen::Quaterniond& q_WB) {
  const Eigen::Matrix3d R = q_WB.normalized().toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

Eigen::Vector3d thrust_acceleration_W(const VehicleState& state, const QuadrotorParams& params,
                                      double gravity_mps2) {
  double thrust_N = 0.0;
  for (double w : state.rotor_speed_radps) thrust_N += params.thrust_coeff_N_per_radps2 * w * w;
  const Eigen::Vector3d z_B = state.q_WB.normalized().toRotationMatrix().col(2);
  return (thrust_N / params.mass_kg) * z_B - Eigen::Vector3d(0.0, 0.0, gravity_mps2);
}

void validate(const AutopilotParams& p) {
  require_positive3("k_p_per_s2", p.k_p_per_s2);
  require_positive3("k_d_per_s", p.k_d_per_s);
  require_positive3("k_R_per_s2", p.k_R_per_s2);
  require_positive3("k_omega_per_s", p.k_omega_per_s);
  if (!std::isfinite(p.max_accel_mps2) || !(p.max_accel_mps2 > 0.0)) {
    fail("max_accel_mps2", "must be finite and positive", p.max_accel_mps2);
  }
  if (!std::isfinite(p.max_tilt_rad) || !(p.max_tilt_rad > 0.0) ||
      !(p.max_tilt_rad < 1.5707963267948966)) {
    fail("max_tilt_rad", "must lie in (0, pi/2)", p.max_tilt_rad);
  }
}

Autopilot::Autopilot(const QuadrotorParams& vehicle, const AutopilotParams& params,
                     double gravity_mps2)
    : vehicle_(vehicle), params_(params), gravity_mps2_(gravity_mps2) {
  validate(vehicle_);
  validate(params_);
  if (!std::isfinite(gravity_mps2) || gravity_mps2 < 0.0) {
    std::ostringstream s;
    s << "Autopilot gravity_mps2 = " << gravity_mps2 << ": must be finite and >= 0";
    throw std::invalid_argument(s.str());
  }
  hover_speed_radps_ = sim::hover_rotor_speed_radps(vehicle_, gravity_mps2_);
  // Mixer: per-rotor thrusts f_i -> [collective thrust, tau_x, tau_y, tau_z] in B. A thrust f at
  // r = (x, y, 0) along +z_B gives torque r x f e_z = (y f, -x f, 0); rotor drag torque is
  // -spin k_m w^2 = -spin (k_m / k_f) f about z_B.
  const double yaw_arm =
      vehicle_.drag_torque_coeff_Nm_per_radps2 / vehicle_.thrust_coeff_N_per_radps2;
  for (int i = 0; i < kRotorCount; ++i) {
    const Eigen::Vector3d r = rotor_position_B_m(vehicle_, i);
    mix_(0, i) = 1.0;
    mix_(1, i) = r.y();
    mix_(2, i) = -r.x();
    mix_(3, i) = -rotor_spin_direction(i) * yaw_arm;
  }
  unmix_ = mix_.inverse();
}

AutopilotOutput Autopilot::update(const VehicleState& state, const Setpoint& setpoint_in) const {
  AutopilotOutput out;
  const double m = vehicle_.mass_kg;
  const double kf = vehicle_.thrust_coeff_N_per_radps2;

  // A non-finite state leaves nothing to control against: spin all rotors at hover speed.
  auto hover_output = [&]() {
    AutopilotOutput h;
    h.rotor_speed_cmd_radps.fill(std::clamp(hover_speed_radps_, vehicle_.rotor_speed_min_radps,
                                            vehicle_.rotor_speed_max_radps));
    h.thrust_des_N = m * gravity_mps2_;
    h.thrust_cmd_N = kRotorCount * kf * h.rotor_speed_cmd_radps[0] * h.rotor_speed_cmd_radps[0];
    h.status = AutopilotStatus::refused_nan;
    return h;
  };
  if (!finite_state(state)) return hover_output();

  // A non-finite setpoint is refused: hold the current position and yaw instead.
  Setpoint sp = setpoint_in;
  if (!finite_setpoint(sp)) {
    sp = Setpoint{state.position_W_m, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                  yaw_rad(state.q_WB)};
    out.status = AutopilotStatus::refused_nan;
  }

  const Eigen::Matrix3d R = state.q_WB.normalized().toRotationMatrix();
  const Eigen::Vector3d e_z(0.0, 0.0, 1.0);

  // 1. translational PD, exactly the controller's model v' = k_p (u - p) - k_d v (+ feedforward),
  //    then the per-axis acceleration limit a_max (controller.md Sec. 2, constraint (6)).
  Eigen::Vector3d a_des = params_.k_p_per_s2.cwiseProduct(sp.position_W_m - state.position_W_m) +
                          params_.k_d_per_s.cwiseProduct(sp.velocity_W_mps - state.velocity_W_mps) +
                          sp.accel_W_mps2;
  for (int a = 0; a < 3; ++a) {
    const double clipped = std::clamp(a_des(a), -params_.max_accel_mps2, params_.max_accel_mps2);
    if (clipped != a_des(a)) out.saturation.accel = true;
    a_des(a) = clipped;
  }
  out.accel_des_W_mps2 = a_des;

  // 2. thrust vector: m (a_des + g e_z), plus the known linear drag so that the net acceleration
  //    is a_des; then the tilt limit, keeping the vertical part (altitude first).
  Eigen::Vector3d F = m * (a_des + gravity_mps2_ * e_z);
  if (params_.compensate_drag) {
    const Eigen::Vector3d v_B = R.transpose() * state.velocity_W_mps;
    F += R * vehicle_.linear_drag_B_Nspmps.cwiseProduct(v_B);
  }
  const double min_vertical = 0.1 * m * gravity_mps2_ + 1e-9;
  if (F.z() < min_vertical) {
    F.z() = min_vertical;
    out.saturation.tilt = true;
  }
  const double horizontal = std::hypot(F.x(), F.y());
  const double max_horizontal = F.z() * std::tan(params_.max_tilt_rad);
  if (horizontal > max_horizontal) {
    const double s = max_horizontal / horizontal;
    F.x() *= s;
    F.y() *= s;
    out.saturation.tilt = true;
  }

  // desired attitude: z_B,d along F, x_B,d as close as possible to the yaw heading (Lee et al.)
  const Eigen::Vector3d b3d = F.normalized();
  const Eigen::Vector3d b1c(std::cos(sp.yaw_rad), std::sin(sp.yaw_rad), 0.0);
  const Eigen::Vector3d b2d = b3d.cross(b1c).normalized();
  const Eigen::Vector3d b1d = b2d.cross(b3d);
  Eigen::Matrix3d Rd;
  Rd.col(0) = b1d;
  Rd.col(1) = b2d;
  Rd.col(2) = b3d;

  // collective thrust: whatever gives the demanded vertical force with the current tilt, so that
  // altitude does not dip while the attitude catches up (the horizontal part then follows the
  // actual tilt). Beyond 60 deg of actual tilt that would blow up: fall back to F projected on z_B.
  const Eigen::Vector3d b3 = R * e_z;
  const double thrust =
      b3.z() > 0.5 ? std::min(F.z() / b3.z(), 2.0 * F.norm()) : std::max(0.0, F.dot(b3));
  out.thrust_des_N = thrust;

  // 3. attitude PD on SO(3), Lee, Leok & McClamroch (CDC 2010) eq. (10)-(11) with w_d = 0:
  //    e_R = 1/2 vee(R_d^T R - R^T R_d), e_w = w. (A rate feedforward from the outer model's jerk
  //    was tried and made 1 m steps worse: the step in a_des, not its later slope, dominates.)
  const Eigen::Vector3d e_R = 0.5 * vee(Rd.transpose() * R - R.transpose() * Rd);
  const Eigen::Vector3d& w = state.angular_velocity_B_radps;
  const Eigen::Vector3d& e_w = w;
  const Eigen::Matrix3d& J = vehicle_.inertia_B_kgm2;
  const Eigen::Vector3d tau =
      J * (-params_.k_R_per_s2.cwiseProduct(e_R) - params_.k_omega_per_s.cwiseProduct(e_w)) +
      w.cross(J * w);
  out.torque_des_B_Nm = tau;

  // 4. mixing with saturation (mix_with_saturation above)
  mix_with_saturation(vehicle_, mix_, unmix_, thrust, tau, out);

  // Belt and braces: nothing above should produce a NaN from finite inputs, but never emit one.
  for (double s : out.rotor_speed_cmd_radps) {
    if (!std::isfinite(s)) return hover_output();
  }
  if (!out.accel_des_W_mps2.allFinite() || !out.torque_des_B_Nm.allFinite() ||
      !std::isfinite(out.thrust_des_N)) {
    return hover_output();
  }
  return out;
}

}  // namespace skein::sim
