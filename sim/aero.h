// Aerodynamic interaction (issue 13 part 2): rotor downwash on a vehicle below another, ground
// effect, and Dryden turbulence. Pure functions of plain values, plus one explicit-state generator
// (DrydenTurbulence); World applies them every physics step when they are switched on
// (docs/sim.md "Aerodynamic interaction" has the equations, sources and limitations).
//
// Every effect is off by default, and off means absent: World then applies exactly the forces it
// applied before this module (bit-identical trajectories).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>

namespace skein::sim {

// --- downwash -------------------------------------------------------------------------------
// The empirical model of gym-pybullet-drones' Physics.PYB_DW (BaseAviary._downwash, "based on
// experiments conducted at the Dynamic Systems Lab by SiQi Zhou"; Panerati et al., IROS 2021),
// coefficients from its cf2x.urdf (dw_coeff_1..3). For a vehicle a height dz > 0 above and a
// horizontal distance r away, the force on the vehicle below is, along -z_W,
//   F = C1 (R / (4 dz))^2 exp(-r^2 / (2 beta^2)),   beta = C2 dz + C3,
// with R the rotor radius of the vehicle above (the wake's source; gym-pybullet-drones has one
// radius for all). beta^2 is what enters: where beta = 0 (dz = -C3/C2, 0.6875 m for the cf2x
// coefficients) the Gaussian is its pointwise limit (1 at r = 0, else 0). dz is floored at
// min_vertical_m: the fit's 1/dz^2 diverges as the two come level, where there is no wake.
struct DownwashParams {
  bool enabled = false;
  double coeff_1_N = 2267.18;      // C1, N (cf2x.urdf dw_coeff_1)
  double coeff_2 = 0.16;           // C2, dimensionless (dw_coeff_2)
  double coeff_3_m = -0.11;        // C3, m (dw_coeff_3)
  double min_vertical_m = 0.1;     // dz is taken as at least this (ours, see above)
  double max_horizontal_m = 10.0;  // r beyond this: no force (gym-pybullet-drones' 10 m cut-off)
};

// Throws std::invalid_argument naming the field and the value: coefficients not finite,
// coeff_1_N < 0, min_vertical_m or max_horizontal_m not finite and positive.
void validate(const DownwashParams& params);

// The downwash force (N, along z_W: <= 0) on a vehicle at p_below_W_m from one at p_above_W_m
// whose rotors have radius rotor_radius_above_m. 0 when the other is not higher, or farther than
// max_horizontal_m horizontally. Does not look at `enabled`.
double downwash_force_z_N(const DownwashParams& params, double rotor_radius_above_m,
                          const Eigen::Vector3d& p_below_W_m, const Eigen::Vector3d& p_above_W_m);

// --- ground effect --------------------------------------------------------------------------
// Cheeseman & Bennett, "The effect of the ground on a helicopter rotor in forward flight",
// ARC R&M 3021 (1955), the hover limit of their image-vortex model:
//   T_IGE / T_OGE = 1 / (1 - (R / (4 z))^2)
// for a rotor of radius R at height z above the ground, at the same rotor speed. Applied per
// rotor (its hub's height), as a factor on k_f w^2. The formula diverges at z = R/4 and the
// source's data reach down to z/R ~ 0.5; below min_height_over_radius * R the factor is held at
// its value there (gym-pybullet-drones clips its ground effect the same way, GND_EFF_H_CLIP).
struct GroundEffectParams {
  bool enabled = false;
  double min_height_over_radius = 0.5;  // z / R floor (> 0.25, where the formula is finite)
  double ground_z_m = 0.0;              // the ground plane's height (the scenarios': z = 0)
};

// Throws std::invalid_argument naming the field and the value: min_height_over_radius not
// finite or <= 0.25, ground_z_m not finite.
void validate(const GroundEffectParams& params);

// T_IGE / T_OGE for a rotor of radius rotor_radius_m whose hub is height_m above the ground
// (height floored at min_height_over_radius * R; a hub below the ground gets the floor's value).
double ground_effect_factor(const GroundEffectParams& params, double rotor_radius_m,
                            double height_m);

// --- Dryden turbulence ----------------------------------------------------------------------
// MIL-F-8785C (1980) §3.7.2 / MIL-HDBK-1797 (1997) Dryden form, frozen turbulence (Taylor) carried
// past the vehicle by the mean wind V. Spectra in the spatial frequency Omega (rad/m), one-sided:
//   Phi_u(Omega) = sigma_u^2 (2 L_u / pi) / (1 + (L_u Omega)^2)
//   Phi_v(Omega) = sigma_v^2 (L_v / pi) (1 + 3 (L_v Omega)^2) / (1 + (L_v Omega)^2)^2   (w alike)
// i.e. autocorrelations, with T = L / V,
//   R_u(tau) = sigma_u^2 exp(-tau / T_u),   R_v(tau) = sigma_v^2 (1 - tau / (2 T_v)) exp(-tau /
//   T_v).
// u is along the mean wind (heading direction_rad in the horizontal plane of W), v horizontal
// and to its left, w up (z_W). The vehicle feels the drag of the air's velocity (mean wind +
// gust) through its own linear drag: F_W = R diag(c) R^T (V e_u + g_W), the same law as its
// drag against its own velocity (docs/sim.md "Motor and body model").
struct TurbulenceParams {
  bool enabled = false;
  double mean_wind_mps = 0.0;  // V > 0 when enabled: the mean wind's speed
  double direction_rad = 0.0;  // where the mean wind blows towards (0: +x_W, east)
  Eigen::Vector3d sigma_mps = Eigen::Vector3d::Zero();       // (sigma_u, sigma_v, sigma_w) >= 0
  Eigen::Vector3d scale_length_m = Eigen::Vector3d::Ones();  // (L_u, L_v, L_w) > 0
};

// Throws std::invalid_argument naming the field and the value (only when enabled): V not finite
// and positive, direction not finite, a sigma negative or not finite, a scale length not finite
// and positive.
void validate(const TurbulenceParams& params);

// MIL-F-8785C §3.7.2.3 low-altitude (h < 1000 ft) intensities and scale lengths, from the wind
// speed at 20 ft (6.096 m) W20 ("light" 15 kt, "moderate" 30 kt, "severe" 45 kt) and the height h:
//   L_w = h,  L_u = L_v = h / (0.177 + 0.000823 h)^1.2,      (h, L in ft)
//   sigma_w = 0.1 W20,  sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4.
// (MIL-HDBK-1797's Dryden form halves L_v and L_w; we keep 8785C's.) Returns the params with
// `enabled` false and V, direction 0: the caller sets those. Throws std::invalid_argument when
// W20 < 0 or h is not in (0, 304.8] m.
TurbulenceParams dryden_low_altitude(double wind_at_6m_mps, double altitude_m);

// The exact discretisation at step_s of the second-order Dryden shaping filter (v or w) with
// p = V / L: continuous state x' = A x + B n (A = [0 1; -p^2 -2p], B = [0; 1], unit white noise),
// output c x with c = sigma p^{3/2} [1, sqrt(3)/p], so that c P c^T = sigma^2 for the stationary
// covariance P = diag(1/(4p^3), 1/(4p)); Phi = exp(A h) = e^{-ph} (I + (A + pI) h) (the double
// pole), Q = the integral over [0, h] of e^{As} B B^T e^{A^T s} (Gauss-Legendre, not P - Phi P
// Phi^T, which cancels catastrophically for small p h). The discrete autocorrelation at lag k is
// c Phi^k P c^T = R_v(k h) exactly.
struct DrydenSecondOrderFilter {
  Eigen::Matrix2d Phi, Q, P;
  Eigen::RowVector2d c;
};
DrydenSecondOrderFilter dryden_second_order_filter(double sigma_mps, double scale_length_m,
                                                   double mean_wind_mps, double step_s);

// A seeded gust generator: the exact discretisation, at the physics step, of the Dryden shaping
// filters driven by white noise (u: first order, v and w: second order with the double pole
// -V/L), so the sampled sequence has the autocorrelations above exactly (at the sample times),
// from a stationary start. Gaussian variates by Box-Muller from the RNG's top 53 bits (no
// std::normal_distribution: its sequence depends on the standard library).
class DrydenTurbulence {
 public:
  // Throws std::invalid_argument on invalid params (enabled or not) or a step that is not
  // finite and positive.
  DrydenTurbulence(const TurbulenceParams& params, double step_s, std::uint64_t seed);

  // Advances one step; returns the gust (u, v, w) in m/s, in the turbulence axes.
  const Eigen::Vector3d& step();
  const Eigen::Vector3d& gust_uvw_mps() const { return gust_uvw_mps_; }
  // Mean wind + gust, m/s in W.
  Eigen::Vector3d wind_W_mps() const;
  const TurbulenceParams& params() const { return params_; }

 private:
  double normal();

  TurbulenceParams params_;
  Eigen::Vector3d e_u_W_, e_v_W_;
  double a_u_ = 0.0, b_u_ = 0.0;  // u_{k+1} = a u_k + b n
  struct Second {                 // x_{k+1} = Phi x_k + G n, output c . x
    Eigen::Matrix2d Phi, G;
    Eigen::RowVector2d c;
    Eigen::Vector2d x;
  };
  Second v_, w_;
  Eigen::Vector3d gust_uvw_mps_ = Eigen::Vector3d::Zero();
  std::mt19937_64 rng_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace skein::sim
