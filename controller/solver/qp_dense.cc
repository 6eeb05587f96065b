// Goldfarb–Idnani dual active-set node QP (see qp_dense.h).
//
// Notation of the paper: constraints n_i'z ≥ b_i. Our rows are a'z ≤ b, so n = −a, b_GI = −b
// (equalities too: their multiplier is free, so the sign is a convention). With H = LL' and the
// active normals N (columns), L⁻¹N = Q[R; 0]; J = L⁻ᵀQ = [J1 J2] (J1: q columns). For a row n+
// entering, d = J'n+ gives the primal step direction s = J2 d2 (in the null space of the active
// rows, H-conjugate) and the dual one r = R⁻¹d1 (how the active multipliers change per unit of
// the new multiplier); the step along them is the smaller of the full step (n+ becomes active)
// and the partial step (an active multiplier reaches 0: that row leaves).
#include "controller/solver/qp_dense.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "controller/solver/miqp.h"

namespace skein::solver {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// A row whose normal, seen through L⁻¹, has a relative component below this outside the span of
// the active rows counts as linearly dependent on them (sine of the angle between the two).
constexpr double kDependent = 1e-10;
// H counts as strictly convex when its Cholesky factor's diagonal spans less than this ratio
// (its square bounds the condition number from below: 1e12 leaves ~4 digits of 1e-16).
constexpr double kMinPivotRatio = 1e-6;

// √(a² + b²) for the Givens rotations. std::hypot guards against over/underflow at the cost of
// ~5% of a MIQP solve (measured with perf at N = 10); entries of J and R here are far from
// 1e±150, so the plain form is exact enough.
inline double norm2(double a, double b) { return std::sqrt(a * a + b * b); }

}  // namespace

DenseNodeQp::DenseNodeQp(const MiqpProblem& p, double primal_tolerance, int max_iterations)
    : tol_(primal_tolerance) {
  n_ = static_cast<int>(p.f.size());
  const int n = n_;
  n_eq_ = static_cast<int>(p.equalities.A.rows());
  const int n_in = static_cast<int>(p.inequalities.A.rows());
  int n_bound = 0;
  for (int j = 0; j < n; ++j)
    n_bound += (std::isfinite(p.lb(j)) ? 1 : 0) + (std::isfinite(p.ub(j)) ? 1 : 0);
  int n_alt = 0;
  for (const Disjunction& dj : p.disjunctions) {
    for (const LinearRows& alt : dj.alternatives) n_alt += static_cast<int>(alt.A.rows());
  }
  const int m = n_eq_ + n_in + n_bound + n_alt;
  A_.setZero(m, n);
  b_.setZero(m);
  on_.assign(m, 1);
  in_active_.assign(m, 0);
  int row = 0;
  for (int i = 0; i < n_eq_; ++i, ++row) {
    A_.row(row) = p.equalities.A.row(i);
    b_(row) = p.equalities.b(i);
  }
  for (int i = 0; i < n_in; ++i, ++row) {
    A_.row(row) = p.inequalities.A.row(i);
    b_(row) = p.inequalities.b(i);
  }
  for (int j = 0; j < n; ++j) {
    if (std::isfinite(p.lb(j))) {
      A_(row, j) = -1.0;
      b_(row++) = -p.lb(j);
    }
    if (std::isfinite(p.ub(j))) {
      A_(row, j) = 1.0;
      b_(row++) = p.ub(j);
    }
  }
  alt_first_.resize(p.disjunctions.size());
  alt_count_.resize(p.disjunctions.size());
  for (size_t d = 0; d < p.disjunctions.size(); ++d) {
    for (const LinearRows& alt : p.disjunctions[d].alternatives) {
      alt_first_[d].push_back(row);
      alt_count_[d].push_back(static_cast<int>(alt.A.rows()));
      for (Eigen::Index i = 0; i < alt.A.rows(); ++i, ++row) {
        A_.row(row) = alt.A.row(i);
        b_(row) = alt.b(i);
        on_[row] = 0;
      }
    }
  }
  // the rows switched on beyond the equalities, ascending: the inequalities and the bounds now,
  // alternatives as set_alternative turns them on
  on_rows_.clear();
  for (int i = n_eq_; i < m; ++i)
    if (on_[static_cast<std::size_t>(i)]) on_rows_.push_back(i);
  row_norm_.resize(m);
  for (int i = 0; i < m; ++i) row_norm_(i) = A_.row(i).norm();
  max_iterations_ = max_iterations > 0 ? max_iterations : 50 + 5 * (n + m);
  constant_ = p.constant;
  H_ = p.H;
  f_ = p.f;

  J_.setZero(n, n);
  R_.setZero(n, n);
  active_.assign(n, -1);
  u_.setZero(n);
  z_.setZero(n);
  d_.setZero(n);
  step_.setZero(n);
  r_.setZero(n);
  np_.setZero(n);
  y_.setZero(n);
  if (!H_.allFinite() || !f_.allFinite() || !A_.allFinite() || !b_.allFinite() ||
      !std::isfinite(constant_)) {
    why_ = "a non-finite entry in H, f, the rows or their right-hand sides";
    return;
  }
  if (n == 0) {
    why_ = "no variables";
    return;
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(H_);
  if (llt.info() != Eigen::Success) {
    why_ = "H is not positive definite (Cholesky failed)";
    return;
  }
  const Eigen::VectorXd piv = llt.matrixLLT().diagonal();
  if (!(piv.minCoeff() > kMinPivotRatio * piv.maxCoeff())) {
    why_ = "H is numerically singular (Cholesky pivot ratio below 1e-6)";
    return;
  }
  // J0 = L⁻ᵀ: upper triangular, solves L'X = I
  J0_ = llt.matrixU().solve(Eigen::MatrixXd::Identity(n, n));
  z0_ = -llt.solve(f_);
  if (!J0_.allFinite() || !z0_.allFinite()) {
    why_ = "the Cholesky factor of H produced non-finite values";
    return;
  }
  usable_ = true;
}

void DenseNodeQp::set_alternative(int d, int a, bool on) {
  const int r0 = alt_first_[d][a];
  for (int i = 0; i < alt_count_[d][a]; ++i) {
    // an active row switched off: the state is no longer the optimum of a sub-problem
    if (!on && in_active_[r0 + i]) state_valid_ = false;
    if (static_cast<bool>(on_[r0 + i]) == on) continue;
    on_[r0 + i] = on ? 1 : 0;
    const auto at = std::lower_bound(on_rows_.begin(), on_rows_.end(), r0 + i);
    if (on)
      on_rows_.insert(at, r0 + i);
    else
      on_rows_.erase(at);
  }
}

bool DenseNodeQp::add_to_qr(int id, bool d_is_current) {
  const int n = n_, q = q_;
  if (!d_is_current) {
    np_.noalias() = -A_.row(id).transpose();
    d_.noalias() = J_.transpose() * np_;
  }
  const double tail = d_.tail(n - q).norm();
  if (q >= n || !(tail > kDependent * d_.norm())) return false;
  // Givens rotations from the bottom zero d(q+1..n−1) into d(q); they mix only the columns
  // q..n−1 of J, so J1 and R stay as they are
  for (int j = n - 1; j > q; --j) {
    const double a = d_(j - 1), b = d_(j);
    if (b == 0.0) continue;
    const double h = norm2(a, b);
    const double c = a / h, s = b / h;
    d_(j - 1) = h;
    d_(j) = 0.0;
    for (int i = 0; i < n; ++i) {
      const double x = J_(i, j - 1), y = J_(i, j);
      J_(i, j - 1) = c * x + s * y;
      J_(i, j) = -s * x + c * y;
    }
  }
  R_.col(q).head(q + 1) = d_.head(q + 1);
  active_[q] = id;
  in_active_[id] = 1;
  q_ = q + 1;
  return true;
}

void DenseNodeQp::drop_from_qr(int k) {
  const int n = n_, q = q_;
  in_active_[active_[k]] = 0;
  for (int j = k; j < q - 1; ++j) {
    R_.col(j).head(j + 2) = R_.col(j + 1).head(j + 2);
    active_[j] = active_[j + 1];
    u_(j) = u_(j + 1);
  }
  // R is now upper Hessenberg from column k on: rotate rows (j, j+1) to clear R(j+1, j), and
  // the columns j, j+1 of J alike so that J'N = [R; 0] keeps holding
  for (int j = k; j < q - 1; ++j) {
    const double a = R_(j, j), b = R_(j + 1, j);
    if (b != 0.0) {
      const double h = norm2(a, b);
      const double c = a / h, s = b / h;
      for (int col = j; col < q - 1; ++col) {
        const double x = R_(j, col), y = R_(j + 1, col);
        R_(j, col) = c * x + s * y;
        R_(j + 1, col) = -s * x + c * y;
      }
      R_(j + 1, j) = 0.0;
      for (int i = 0; i < n; ++i) {
        const double x = J_(i, j), y = J_(i, j + 1);
        J_(i, j) = c * x + s * y;
        J_(i, j + 1) = -s * x + c * y;
      }
    }
  }
  active_[q - 1] = -1;
  u_(q - 1) = 0.0;
  q_ = q - 1;
}

bool DenseNodeQp::rebuild(const std::vector<int>* start) {
  J_ = J0_;
  q_ = 0;
  for (int id : active_) {
    if (id >= 0) in_active_[id] = 0;
  }
  std::fill(active_.begin(), active_.end(), -1);
  for (int i = 0; i < n_eq_; ++i) add_to_qr(i);  // a dependent equality is checked below
  if (start) {
    for (int id : *start) {
      if (id >= n_eq_ && id < rows() && on_[id] && !in_active_[id]) add_to_qr(id);
    }
  }
  // the optimum over the active rows as equalities: R'y = b_GI − N'z0, z = z0 + J1 y, u = R⁻¹y
  const int q = q_;
  for (int k = 0; k < q; ++k) y_(k) = A_.row(active_[k]).dot(z0_) - b_(active_[k]);
  R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().transpose().solveInPlace(y_.head(q));
  z_ = z0_;
  z_.noalias() += J_.leftCols(q) * y_.head(q);
  u_.head(q) = y_.head(q);
  R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(u_.head(q));
  if (!z_.allFinite() || !u_.head(q).allFinite()) return false;
  // an inherited set must still be dual feasible; tiny negatives are rounding of zeros
  const double u_scale = 1.0 + (q > 0 ? u_.head(q).cwiseAbs().maxCoeff() : 0.0);
  for (int k = 0; k < q; ++k) {
    if (active_[k] < n_eq_) continue;
    if (u_(k) < -1e-9 * u_scale) return false;
    u_(k) = std::max(u_(k), 0.0);
  }
  return true;
}

QpStatus DenseNodeQp::iterate() {
  const int n = n_;
  while (true) {
    // the most violated switched-on row (violation relative to the row's norm)
    int p = -1;
    double worst = 0.0;
    for (int i : on_rows_) {  // the rows switched on, in order (most rows are alternatives off)
      if (in_active_[i]) continue;
      const double v = A_.row(i).dot(z_) - b_(i);
      if (!(v <= tol_ * (1.0 + std::abs(b_(i))))) {
        if (std::isnan(v)) return QpStatus::failed;
        const double score = v / row_norm_(i);
        if (score > worst) {
          worst = score;
          p = i;
        }
      }
    }
    if (p < 0) return QpStatus::optimal;
    double u_plus = 0.0;
    while (true) {
      if (++iterations_ > max_iterations_) return QpStatus::failed;
      const int q = q_;
      np_.noalias() = -A_.row(p).transpose();
      d_.noalias() = J_.transpose() * np_;
      step_.noalias() = J_.rightCols(n - q) * d_.tail(n - q);
      r_.head(q) = d_.head(q);
      R_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(r_.head(q));
      // partial step: the first active inequality whose multiplier reaches zero
      double t1 = kInf;
      int k_drop = -1;
      const double r_floor = 1e-14 * (1.0 + (q > 0 ? r_.head(q).cwiseAbs().maxCoeff() : 0.0));
      for (int k = 0; k < q; ++k) {
        if (active_[k] < n_eq_ || !(r_(k) > r_floor)) continue;
        const double t = u_(k) / r_(k);
        if (t < t1) {
          t1 = t;
          k_drop = k;
        }
      }
      // full step: the new row becomes active (zero when it depends on the active rows)
      const double dd = d_.tail(n - q).squaredNorm();
      const double slack = np_.dot(z_) + b_(p);  // n'z − b_GI = −(a'z − b) < 0
      double t2 = kInf;
      if (dd > kDependent * kDependent * d_.squaredNorm()) t2 = -slack / dd;
      if (!std::isfinite(t2) && !std::isfinite(t1)) return QpStatus::infeasible;
      if (!std::isfinite(t2)) {
        // step in the dual only: trade active multipliers for the new one until one leaves
        for (int k = 0; k < q; ++k) u_(k) -= t1 * r_(k);
        u_plus += t1;
        drop_from_qr(k_drop);
        continue;
      }
      const double t = std::min(t1, t2);
      z_.noalias() += t * step_;
      for (int k = 0; k < q; ++k) {
        u_(k) -= t * r_(k);
        if (active_[k] >= n_eq_) u_(k) = std::max(u_(k), 0.0);
      }
      u_plus += t;
      if (t2 <= t1) {
        // d = J'n+ from this step is still current: J changes only in add/drop
        if (!add_to_qr(p, true)) return QpStatus::failed;  // only if rounding breaks down
        u_(q_ - 1) = u_plus;
        break;
      }
      drop_from_qr(k_drop);
    }
    if (!z_.allFinite()) return QpStatus::failed;
  }
}

QpStatus DenseNodeQp::solve(Eigen::VectorXd& z, double& objective,
                            const std::vector<int>* start_active) {
  iterations_ = 0;
  last_warm_ = false;
  if (!usable_) return QpStatus::failed;
  // warm: the state of the last solve, else a rebuild from the given active set
  if (state_valid_ || (start_active && !start_active->empty() && rebuild(start_active))) {
    last_warm_ = true;
  } else if (!rebuild(nullptr)) {
    state_valid_ = false;
    return QpStatus::failed;
  }
  state_valid_ = false;
  // equalities that were skipped as dependent must hold at the point: else contradictory
  for (int i = 0; i < n_eq_; ++i) {
    if (!in_active_[i] &&
        !(std::abs(A_.row(i).dot(z_) - b_(i)) <= tol_ * (1.0 + std::abs(b_(i))))) {
      return QpStatus::infeasible;
    }
  }
  const QpStatus st = iterate();
  if (st != QpStatus::optimal) return st;
  if (!z_.allFinite()) return QpStatus::failed;
  state_valid_ = true;
  z = z_;
  step_.noalias() = H_ * z_;
  objective = 0.5 * z_.dot(step_) + f_.dot(z_) + constant_;
  return QpStatus::optimal;
}

void DenseNodeQp::active_set(std::vector<int>& out) const {
  out.assign(active_.begin(), active_.begin() + q_);
}

Eigen::VectorXd DenseNodeQp::multipliers() const {
  Eigen::VectorXd lambda = Eigen::VectorXd::Zero(rows());
  for (int k = 0; k < q_; ++k) lambda(active_[k]) = u_(k);
  return lambda;
}

}  // namespace skein::solver
