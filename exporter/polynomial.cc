#include "exporter/polynomial.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstdio>
#include <stdexcept>

namespace skein::exporter {

namespace {

using Vec8 = Eigen::Matrix<double, 8, 1>;
using Mat8 = Eigen::Matrix<double, 8, 8>;

// k! / (k - m)!: the factor d^m/dτ^m brings down from τ^k
double falling(int k, int m) {
  double f = 1.0;
  for (int i = 0; i < m; ++i) f *= k - i;
  return f;
}

// The septic Hermite basis on τ ∈ [0, 1]: H maps [q(0), q'(0), q''(0), q'''(0), q(1), …, q'''(1)]
// to the coefficients of the one degree-7 polynomial with those end values. It is the inverse of
// the matrix of the eight end conditions on the monomials.
Mat8 hermite_basis() {
  Mat8 M = Mat8::Zero();
  for (int m = 0; m < 4; ++m) {
    M(m, m) = falling(m, m);
    for (int k = m; k < 8; ++k) M(4 + m, k) = falling(k, m);
  }
  return M.fullPivLu().inverse();
}

// R with RᵀR = ∫₀¹ q''''(τ)² dτ as a quadratic form in q's coefficients (rows k = 4..7 only).
Eigen::Matrix<double, 4, 8> snap_root() {
  Eigen::Matrix4d Q;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const int k = 4 + i, l = 4 + j;
      Q(i, j) = falling(k, 4) * falling(l, 4) / (k + l - 7);
    }
  const Eigen::Matrix4d L = Q.llt().matrixL();
  Eigen::Matrix<double, 4, 8> R = Eigen::Matrix<double, 4, 8>::Zero();
  R.rightCols<4>() = L.transpose();
  return R;
}

Vec8 powers(double tau) {
  Vec8 p;
  p(0) = 1.0;
  for (int k = 1; k < 8; ++k) p(k) = p(k - 1) * tau;
  return p;
}

// d/dτ of powers(τ)
Vec8 powers_derivative(double tau) {
  const Vec8 p = powers(tau);
  Vec8 d = Vec8::Zero();
  for (int k = 1; k < 8; ++k) d(k) = k * p(k - 1);
  return d;
}

// d²/dτ² of powers(τ)
Vec8 powers_second_derivative(double tau) {
  const Vec8 p = powers(tau);
  Vec8 d = Vec8::Zero();
  for (int k = 2; k < 8; ++k) d(k) = k * (k - 1) * p(k - 2);
  return d;
}

// Horner on coefficients lowest power first
double horner(const Eigen::VectorXd& c, double x) {
  double v = 0.0;
  for (Eigen::Index k = c.size() - 1; k >= 0; --k) v = v * x + c(k);
  return v;
}

Eigen::VectorXd derivative(const Eigen::VectorXd& c) {
  if (c.size() <= 1) return Eigen::VectorXd::Zero(1);
  Eigen::VectorXd d(c.size() - 1);
  for (Eigen::Index k = 1; k < c.size(); ++k) d(k - 1) = static_cast<double>(k) * c(k);
  return d;
}

Eigen::VectorXd multiply(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  Eigen::VectorXd c = Eigen::VectorXd::Zero(a.size() + b.size() - 1);
  for (Eigen::Index i = 0; i < a.size(); ++i)
    for (Eigen::Index j = 0; j < b.size(); ++j) c(i + j) += a(i) * b(j);
  return c;
}

// Where on [0, 1] the polynomial's value may be extreme: both ends, the real roots of its
// derivative `dc` inside (eigenvalues of the companion matrix), and a coarse grid as a safety net
// for a double root whose computed eigenvalues came out with a small imaginary part.
std::vector<double> candidates(const Eigen::VectorXd& dc) {
  std::vector<double> out{0.0, 1.0};
  for (int i = 1; i < 32; ++i) out.push_back(i / 32.0);
  const double scale = dc.cwiseAbs().maxCoeff();
  if (!(scale > 0)) return out;
  Eigen::Index n = dc.size() - 1;
  while (n > 0 && std::abs(dc(n)) <= 1e-12 * scale) --n;
  if (n < 1) return out;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 1; i < n; ++i) C(i, i - 1) = 1.0;
  for (Eigen::Index i = 0; i < n; ++i) C(i, n - 1) = -dc(i) / dc(n);
  const Eigen::EigenSolver<Eigen::MatrixXd> es(C, false);
  if (es.info() != Eigen::Success) return out;
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::complex<double> r = es.eigenvalues()(i);
    if (std::abs(r.imag()) > 1e-6 || r.real() < 0.0 || r.real() > 1.0) continue;
    out.push_back(r.real());
  }
  return out;
}

// Coefficients in τ = t / d of one axis's k-th derivative, scaled to t units (÷ d^k).
Eigen::VectorXd tau_poly(const PolynomialPiece& piece, int axis, int order) {
  Eigen::VectorXd c(8);
  double s = 1.0;
  for (int k = 0; k < 8; ++k) {
    c(k) = piece.coeffs(k, axis) * s;
    s *= piece.duration_s;
  }
  for (int i = 0; i < order; ++i) c = derivative(c) / piece.duration_s;
  return c;
}

void consider(Extreme& e, double value, int piece, double at_s, int axis) {
  if (value > e.value) e = Extreme{value, piece, at_s, axis};
}

}  // namespace

double PiecewisePolynomial::duration_s() const {
  double d = 0.0;
  for (const auto& p : pieces) d += p.duration_s;
  return d;
}

Eigen::Vector3d evaluate_piece(const PolynomialPiece& piece, double t_s, int order) {
  if (order < 0 || order > 7) throw std::invalid_argument("evaluate_piece: order must be 0..7");
  Eigen::Vector3d out;
  for (int a = 0; a < 3; ++a) {
    Eigen::VectorXd c = piece.coeffs.col(a);
    for (int i = 0; i < order; ++i) c = derivative(c);
    out(a) = horner(c, t_s);
  }
  return out;
}

Eigen::Vector3d evaluate(const PiecewisePolynomial& traj, double t_s, int order) {
  if (traj.pieces.empty()) throw std::invalid_argument("evaluate: no pieces");
  double start = 0.0;
  for (std::size_t i = 0; i < traj.pieces.size(); ++i) {
    const auto& p = traj.pieces[i];
    if (t_s <= start + p.duration_s || i + 1 == traj.pieces.size())
      return evaluate_piece(p, t_s - start, order);
    start += p.duration_s;
  }
  return evaluate_piece(traj.pieces.back(), t_s - start, order);  // not reached
}

namespace {

// a_i by central differences of the velocities (one-sided at the ends)
Eigen::Vector3d differenced_accel(const std::vector<double>& t, const SampledPath& path,
                                  std::size_t r) {
  const std::size_t n = t.size();
  const std::size_t lo = r > 0 ? r - 1 : r, hi = r + 1 < n ? r + 1 : r;
  return (path.v_W_mps[hi] - path.v_W_mps[lo]) / (t[hi] - t[lo]);
}

// One least-squares fit of the C³ septic spline with the given joints (knots, times since the
// first sample, knots.front() = 0, knots.back() = the path's span).
PiecewisePolynomial fit_on_knots(const std::vector<double>& t, const SampledPath& path,
                                 const std::vector<double>& knots, double smoothing_s,
                                 double velocity_weight_s, double acceleration_weight_s2) {
  const Mat8 H = hermite_basis();
  const Eigen::Matrix<double, 4, 8> R = snap_root();
  const std::size_t P = knots.size() - 1;
  const std::size_t n_samples = t.size();
  // unknowns: E_j[m] = h_j^m D_j[m], D_j[m] the m-th derivative at joint j, h_j the shorter of
  // the joint's pieces (so that the columns are of one scale whatever the pieces' lengths)
  std::vector<double> h(P + 1);
  for (std::size_t j = 0; j <= P; ++j) {
    const double left = j > 0 ? knots[j] - knots[j - 1] : knots[1] - knots[0];
    const double right = j < P ? knots[j + 1] - knots[j] : left;
    h[j] = std::min(left, right);
  }
  std::vector<Mat8> G(P);  // piece i: τ-coefficients = G_i [E_i; E_{i+1}]
  for (std::size_t i = 0; i < P; ++i) {
    const double d = knots[i + 1] - knots[i];
    Vec8 s;
    for (int m = 0; m < 4; ++m) {
      s(m) = std::pow(d / h[i], m);
      s(4 + m) = std::pow(d / h[i + 1], m);
    }
    G[i] = H * s.asDiagonal();
  }
  const bool smooth = smoothing_s > 0;
  const bool with_v = velocity_weight_s > 0 && path.v_W_mps.size() == n_samples;
  const bool with_a = with_v && acceleration_weight_s2 > 0;
  const std::size_t v_row0 = n_samples + (smooth ? 4 * P : 0);
  const std::size_t a_row0 = v_row0 + (with_v ? n_samples : 0);
  const auto rows = static_cast<Eigen::Index>(a_row0 + (with_a ? n_samples : 0));
  const auto cols = static_cast<Eigen::Index>(4 * (P + 1));
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows, cols);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(rows, 3);
  std::size_t piece = 0;
  for (std::size_t r = 0; r < n_samples; ++r) {
    while (piece + 1 < P && t[r] > knots[piece + 1]) ++piece;
    const double d = knots[piece + 1] - knots[piece];
    const double tau = std::clamp((t[r] - knots[piece]) / d, 0.0, 1.0);
    A.block(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(4 * piece), 1, 8) =
        powers(tau).transpose() * G[piece];
    B.row(static_cast<Eigen::Index>(r)) = path.p_W_m[r].transpose();
    if (with_v) {
      // p'(t) = q'(τ) / d
      const auto vr = static_cast<Eigen::Index>(v_row0 + r);
      A.block(vr, static_cast<Eigen::Index>(4 * piece), 1, 8) =
          (velocity_weight_s / d) * powers_derivative(tau).transpose() * G[piece];
      B.row(vr) = velocity_weight_s * path.v_W_mps[r].transpose();
    }
    if (with_a) {
      // p''(t) = q''(τ) / d²
      const Eigen::Vector3d a = differenced_accel(t, path, r);
      const auto ar = static_cast<Eigen::Index>(a_row0 + r);
      A.block(ar, static_cast<Eigen::Index>(4 * piece), 1, 8) =
          (acceleration_weight_s2 / (d * d)) * powers_second_derivative(tau).transpose() * G[piece];
      B.row(ar) = acceleration_weight_s2 * a.transpose();
    }
  }
  if (smooth) {
    // (smoothing_s^8 / Δ) ∫ ‖p''''‖² dt, ∫₀^d p''''(t)² dt = d⁻⁷ ∫₀¹ q''''(τ)² dτ
    const double mean_spacing = t.back() / static_cast<double>(n_samples - 1);
    const double weight = std::pow(smoothing_s, 8) / mean_spacing;
    for (std::size_t i = 0; i < P; ++i) {
      const double d = knots[i + 1] - knots[i];
      A.block(static_cast<Eigen::Index>(n_samples + 4 * i), static_cast<Eigen::Index>(4 * i), 4,
              8) = std::sqrt(weight * std::pow(d, -7)) * R * G[i];
    }
  }
  const Eigen::MatrixXd E = A.colPivHouseholderQr().solve(B);
  PiecewisePolynomial out;
  out.pieces.resize(P);
  for (std::size_t i = 0; i < P; ++i) {
    const double d = knots[i + 1] - knots[i];
    const Eigen::Matrix<double, 8, 3> a = G[i] * E.block(static_cast<Eigen::Index>(4 * i), 0, 8, 3);
    auto& pc = out.pieces[i];
    pc.duration_s = d;
    double s = 1.0;
    for (int k = 0; k < 8; ++k) {
      pc.coeffs.block<1, 3>(k, 0) = a.row(k) / s;  // c_k = a_k / d^k
      s *= d;
    }
  }
  return out;
}

}  // namespace

FitResult fit_path(const SampledPath& path, const FitSettings& settings) {
  const std::size_t n = path.t_s.size();
  if (n < 2 || path.p_W_m.size() != n)
    throw std::invalid_argument("fit_path: needs at least 2 samples, as many times as positions");
  for (std::size_t i = 1; i < n; ++i)
    if (!(path.t_s[i] > path.t_s[i - 1]))
      throw std::invalid_argument("fit_path: times must be strictly increasing");
  if (!(settings.tolerance_m > 0) || !(settings.max_piece_s > 0) || !(settings.min_piece_s >= 0) ||
      !(settings.smoothing_s >= 0) || settings.max_pieces < 1)
    throw std::invalid_argument("fit_path: bad settings");
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = path.t_s[i] - path.t_s[0];
  const double span = t.back();
  std::vector<double> gaps(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) gaps[i] = t[i + 1] - t[i];
  std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2),
                   gaps.end());
  const double min_piece_s =
      settings.min_piece_s > 0 ? settings.min_piece_s : 2.0 * gaps[gaps.size() / 2];

  const auto initial =
      static_cast<std::size_t>(std::max(1.0, std::ceil(span / settings.max_piece_s)));
  std::vector<double> knots(initial + 1);
  for (std::size_t i = 0; i <= initial; ++i)
    knots[i] = span * static_cast<double>(i) / static_cast<double>(initial);
  knots.back() = span;

  FitResult res;
  for (;;) {
    res.trajectory = fit_on_knots(t, path, knots, settings.smoothing_s, settings.velocity_weight_s,
                                  settings.acceleration_weight_s2);
    const std::size_t P = knots.size() - 1;
    std::vector<double> worst(P, 0.0), worst_accel(P, 0.0);
    const bool check_accel = settings.accel_tolerance_mps2 > 0 && path.v_W_mps.size() == n;
    res.max_deviation_m = 0.0;
    res.max_accel_deviation_mps2 = 0.0;
    std::size_t piece = 0;
    for (std::size_t r = 0; r < n; ++r) {
      while (piece + 1 < P && t[r] > knots[piece + 1]) ++piece;
      const auto& pc = res.trajectory.pieces[piece];
      const double dev = (evaluate_piece(pc, t[r] - knots[piece]) - path.p_W_m[r]).norm();
      worst[piece] = std::max(worst[piece], dev);
      if (!(dev <= res.max_deviation_m)) {  // NaN propagates as the worst
        res.max_deviation_m = dev;
        res.max_deviation_at_s = path.t_s[r];
      }
      if (path.v_W_mps.size() == n) {
        const double da =
            (evaluate_piece(pc, t[r] - knots[piece], 2) - differenced_accel(t, path, r)).norm();
        worst_accel[piece] = std::max(worst_accel[piece], da);
        res.max_accel_deviation_mps2 = std::max(res.max_accel_deviation_mps2, da);
      }
    }
    std::vector<double> split;
    std::size_t stuck = P;
    for (std::size_t i = 0; i < P; ++i) {
      const bool misses = worst[i] > settings.tolerance_m;
      const bool misses_accel = check_accel && worst_accel[i] > settings.accel_tolerance_mps2;
      if (!misses && !misses_accel) continue;
      const double d = knots[i + 1] - knots[i];
      if (d / 2 >= min_piece_s)
        split.push_back(knots[i] + d / 2);
      else if (misses && (stuck == P || worst[i] > worst[stuck]))
        stuck = i;
    }
    if (split.empty()) {
      res.within_tolerance = stuck == P;
      if (!res.within_tolerance) {
        char b[320];
        std::snprintf(b, sizeof b,
                      "piece %zu (t = %.3f .. %.3f s) misses the path by %.4g m and is too short "
                      "to split (%.3g s, the shortest piece %.3g s)",
                      stuck, path.t_s[0] + knots[stuck], path.t_s[0] + knots[stuck + 1],
                      worst[stuck], knots[stuck + 1] - knots[stuck], min_piece_s);
        res.why = b;
      }
      return res;
    }
    if (P + split.size() > static_cast<std::size_t>(settings.max_pieces)) {
      res.within_tolerance = false;
      res.why = "more than " + std::to_string(settings.max_pieces) + " pieces would be needed";
      return res;
    }
    knots.insert(knots.end(), split.begin(), split.end());
    std::sort(knots.begin(), knots.end());
  }
}

RateExtremes rate_extremes(const PiecewisePolynomial& traj) {
  RateExtremes out;
  double start = 0.0;
  for (std::size_t i = 0; i < traj.pieces.size(); ++i) {
    const auto& pc = traj.pieces[i];
    const int pi = static_cast<int>(i);
    const double d = pc.duration_s;
    for (int order = 1; order <= 2; ++order) {
      Extreme& axis_e = order == 1 ? out.axis_speed_mps : out.axis_accel_mps2;
      Extreme& norm_e = order == 1 ? out.speed_mps : out.accel_mps2;
      std::array<Eigen::VectorXd, 3> f;
      Eigen::VectorXd norm_sq_d = Eigen::VectorXd::Zero(1);
      for (int a = 0; a < 3; ++a) {
        f[static_cast<std::size_t>(a)] = tau_poly(pc, a, order);
        const Eigen::VectorXd& fa = f[static_cast<std::size_t>(a)];
        // extremes of f_a: roots of f_a' (in τ; the factor 1/d does not move them)
        for (double tau : candidates(derivative(fa)))
          consider(axis_e, std::abs(horner(fa, tau)), pi, start + tau * d, a);
        const Eigen::VectorXd prod = multiply(fa, derivative(fa));  // one size for every axis
        norm_sq_d = a == 0 ? prod : Eigen::VectorXd(norm_sq_d + prod);
      }
      // extremes of ‖f‖: roots of (‖f‖²)' / 2 = Σ f_a f_a'
      for (double tau : candidates(norm_sq_d)) {
        double s = 0.0;
        for (const auto& fa : f) s += horner(fa, tau) * horner(fa, tau);
        consider(norm_e, std::sqrt(s), pi, start + tau * d, -1);
      }
    }
    start += d;
  }
  return out;
}

}  // namespace skein::exporter
