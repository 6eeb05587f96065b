// Piecewise 7th-order polynomial trajectories, the kind a Crazyflie's high-level commander flies
// (docs/export.md): fitting one to a sampled path, evaluating it, and its largest speed and
// acceleration.
//
// The format is Crazyswarm2's (crazyflie_py/uav_trajectory.py, `Polynomial4D`): each piece holds
// its duration and, for x, y, z and yaw, the eight coefficients of a polynomial in the time since
// the piece began, lowest power first (c0 + c1 t + … + c7 t^7). The firmware's planner switches
// from one piece to the next at the piece's end, so the fit keeps position, velocity,
// acceleration and jerk continuous across every joint (the fitted trajectory is a C³ septic
// spline).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace skein::exporter {

// One piece: coefficients of x, y, z (m, m/s, …: column 0..2) and yaw (rad, column 3) in powers
// of the time since the piece's start (s), row k the coefficient of t^k.
struct PolynomialPiece {
  double duration_s = 0.0;
  Eigen::Matrix<double, 8, 4> coeffs = Eigen::Matrix<double, 8, 4>::Zero();
};

// Pieces flown one after the other from t = 0.
struct PiecewisePolynomial {
  std::vector<PolynomialPiece> pieces;
  double duration_s() const;
};

// d^order/dt^order of the position (x, y, z) of one piece at t (s since the piece's start).
Eigen::Vector3d evaluate_piece(const PolynomialPiece& piece, double t_s, int order = 0);
// The same on the whole trajectory at t in [0, duration] (the piece that holds t; a joint belongs
// to the piece it ends, as uav_trajectory.py's Trajectory.eval picks it).
Eigen::Vector3d evaluate(const PiecewisePolynomial& traj, double t_s, int order = 0);

// A sampled path: strictly increasing times (s) and the positions in W (m) at them; optionally
// the velocities (m/s) at the same times (a flown path has them: trajectory.csv), else empty.
struct SampledPath {
  std::vector<double> t_s;
  std::vector<Eigen::Vector3d> p_W_m;
  std::vector<Eigen::Vector3d> v_W_mps;  // empty, or one per sample
};

struct FitSettings {
  double tolerance_m = 0.02;  // largest distance allowed between the polynomial and any sample
  double max_piece_s = 2.0;   // the path is first cut into equal pieces no longer than this
  // No piece is split below this (0: twice the median sample spacing of the path): a piece this
  // short that still misses the tolerance makes the fit fail rather than chase single samples.
  double min_piece_s = 0.0;
  // The least squares is regularised by (smoothing_s^8 / Δ) ∫ ‖p''''‖² dt, Δ the mean sample
  // spacing: a minimum-snap term that decides the fit where samples are sparse (a planned path)
  // and shifts it by about smoothing_s⁴ × the snap where they are dense (1e-8 m per m/s⁴ at the
  // default). 0: none (the samples alone must determine every piece).
  double smoothing_s = 0.01;
  // Velocity samples, when the path has them, enter the least squares as residuals
  // velocity_weight_s × (p'(t_i) − v_i) (m): without them the curve may swing within the
  // tolerance between samples, and its acceleration is the swing's (measured on case 2: 14-34
  // m/s² where the flown path's is 6.5). 0: positions only. The tolerance is on positions.
  double velocity_weight_s = 0.1;
  // And the acceleration the velocities imply (central differences), as residuals
  // acceleration_weight_s2 × (p''(t_i) − a_i) (m): a least-squares polynomial's second derivative
  // is least determined at the path's ends, where it swung to 10-18 m/s² on case 2 with the
  // velocity rows alone (flown: 6.5). Measured on case 2 and crazyflies_lab: 0.01 leaves 2.4 m/s²
  // at a start the flown path leaves at rest, 0.1 fights the position kicks (20-28 m/s², and more
  // pieces), 0.03 stays within 1 m/s² below the differenced flown maxima. 0: none.
  double acceleration_weight_s2 = 0.03;
  // With velocities, a piece is also halved while its acceleration misses the differenced one by
  // more than this at a sample: the position tolerance alone left 7.5 m/s² at the end of a 2 s
  // run whose flown acceleration there is 3.6 (one piece; 5.4 with this, two pieces). Measured on
  // case 2: 1 m/s² doubles the pieces (66-75 for 27-38), 3 adds a few (35-43). Best effort: a
  // piece too short to split keeps its miss (reported as max_accel_deviation_mps2); only
  // positions can fail the fit. 0: off.
  double accel_tolerance_mps2 = 3.0;
  int max_pieces = 4096;  // a runaway split is refused long before memory is a question
};

struct FitResult {
  PiecewisePolynomial trajectory;   // t = 0 at the path's first sample
  double max_deviation_m = 0.0;     // over every sample
  double max_deviation_at_s = 0.0;  // the sample's time (path time, not shifted)
  bool within_tolerance = false;
  std::string why;  // when not: which piece and why it could not be split further
  // with velocities: the largest |p''(t_i) − a_i| (a_i the differenced velocities), else 0
  double max_accel_deviation_mps2 = 0.0;
};

// Least-squares fit of a C³ piecewise 7th-order polynomial to the path, split adaptively: every
// piece whose largest sample deviation exceeds the tolerance is halved and the whole spline is
// fitted again, until every sample is within the tolerance (or a piece would fall below
// min_piece_s). The unknowns are the position and its first three derivatives at the joints
// (septic Hermite pieces), so continuity holds by construction, not up to a solver tolerance.
// With velocities, the residuals are of positions, velocities and their differenced
// accelerations (weights above); the tolerance and the reported deviation are of positions.
// Throws std::invalid_argument for fewer than 2 samples, non-increasing times or bad settings.
FitResult fit_path(const SampledPath& path, const FitSettings& settings);

// The largest value of a quantity over a trajectory, where it is reached.
struct Extreme {
  double value = 0.0;
  int piece = 0;      // index into pieces
  double at_s = 0.0;  // time since the trajectory's start
  int axis = -1;      // 0..2 for a per-axis extreme, -1 for a norm
};

// Largest speed and acceleration of the polynomials, per axis (|v_x|, …: the MPC's limits (5)-(6)
// are per axis) and as norms. Exact up to root finding, not sampled: on each piece the extreme
// of |f| is at an end or at a real root of f' (|v|: v·a, |a|: a·j), found as the eigenvalues of
// the companion matrix of f' in the piece's normalised time.
struct RateExtremes {
  Extreme axis_speed_mps, speed_mps, axis_accel_mps2, accel_mps2;
};
RateExtremes rate_extremes(const PiecewisePolynomial& traj);

}  // namespace skein::exporter
