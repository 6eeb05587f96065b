#include "controller/periodic_lq.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <sstream>
#include <stdexcept>
#include <string>

#include "controller/errors.h"

namespace skein::controller {
namespace {

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

double scale_of(const Eigen::MatrixXd& M) {
  return std::max(1.0, M.size() ? M.cwiseAbs().maxCoeff() : 0.0);
}

void require_psd(const Eigen::MatrixXd& Q, const std::string& name) {
  if (Q.rows() != Q.cols()) throw_invalid(name + ".rows()", num(Q.rows()), "must be square");
  const double s = scale_of(Q);
  if ((Q - Q.transpose()).cwiseAbs().maxCoeff() > 1e-9 * s)
    throw_invalid(name, "non-symmetric", "must be symmetric");
  if (!Q.allFinite()) throw_invalid(name, "non-finite", "must be finite");
  const double lmin = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Q).eigenvalues().minCoeff();
  if (lmin < -1e-10 * s) throw_invalid(name + " min eigenvalue", num(lmin), "must be >= 0 (PSD)");
}

void require_pd(const Eigen::MatrixXd& R, const std::string& name) {
  if (R.rows() != R.cols() || R.rows() == 0)
    throw_invalid(name + ".rows()", num(R.rows()), "must be square and non-empty");
  const double s = scale_of(R);
  if (!R.allFinite()) throw_invalid(name, "non-finite", "must be finite");
  if ((R - R.transpose()).cwiseAbs().maxCoeff() > 1e-9 * s)
    throw_invalid(name, "non-symmetric", "must be symmetric");
  const double lmin = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(R).eigenvalues().minCoeff();
  if (!(lmin > 1e-12 * s)) throw_invalid(name + " min eigenvalue", num(lmin), "must be > 0 (PD)");
}

double spectral_radius_of(const Eigen::MatrixXd& M) {
  if (M.size() == 0) return 0.0;
  return Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues().cwiseAbs().maxCoeff();
}

}  // namespace

void require_stabilisable(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const char* what) {
  const int n = static_cast<int>(A.rows());
  Eigen::ComplexEigenSolver<Eigen::MatrixXcd> es(A.cast<std::complex<double>>(), false);
  const double s = std::max(scale_of(A), scale_of(B));
  for (int i = 0; i < n; ++i) {
    const std::complex<double> lambda = es.eigenvalues()(i);
    if (std::abs(lambda) < 1.0 - 1e-9) continue;
    // PBH: an unstable mode must be reachable
    Eigen::MatrixXcd M(n, n + B.cols());
    M.leftCols(n) = A.cast<std::complex<double>>() - lambda * Eigen::MatrixXcd::Identity(n, n);
    M.rightCols(B.cols()) = B.cast<std::complex<double>>();
    Eigen::JacobiSVD<Eigen::MatrixXcd> svd(M);
    const double smin = svd.singularValues()(n - 1);
    if (smin <= 1e-9 * s) {
      std::ostringstream os;
      os << what << ": (A, B) not stabilisable, mode lambda = " << lambda
         << " (|lambda| = " << std::abs(lambda) << ") is unreachable (PBH sigma_min = " << smin
         << ")";
      throw std::invalid_argument(os.str());
    }
  }
}

namespace {

// Every size and bound solve_periodic_lq needs, checked before any arithmetic.
void check_inputs(const std::vector<LinearModel>& period, const std::vector<Eigen::MatrixXd>& Qs,
                  const std::vector<Eigen::MatrixXd>& Rs, const PeriodicLqTarget& target,
                  const PeriodicLqSettings& settings) {
  const int L = static_cast<int>(period.size());
  if (L < 1) throw_invalid("period.size()", "0", "need at least one phase");
  if (static_cast<int>(Qs.size()) != L)
    throw_invalid("Q_per_phase.size()", num(Qs.size()), "must equal L");
  if (static_cast<int>(Rs.size()) != L)
    throw_invalid("R_per_phase.size()", num(Rs.size()), "must equal L");
  if (settings.max_sweeps < 1)
    throw_invalid("settings.max_sweeps", num(settings.max_sweeps), "must be >= 1");
  if (!(settings.tolerance > 0.0))
    throw_invalid("settings.tolerance", num(settings.tolerance), "must be > 0");
  const int n = static_cast<int>(period[0].A.rows());
  for (int k = 0; k < L; ++k) {
    const LinearModel& s = period[k];
    const std::string ph = "period[" + std::to_string(k) + "]";
    if (!(s.step_s > 0.0) || !std::isfinite(s.step_s))
      throw_invalid(ph + ".step_s", num(s.step_s), "must be finite and > 0");
    if (s.A.rows() != n || s.A.cols() != n)
      throw_invalid(ph + ".A.rows()", num(s.A.rows()), "must be n x n");
    if (s.B.rows() != n)
      throw_invalid(ph + ".B.rows()", num(s.B.rows()), "must equal n = " + num(n));
    if (Qs[k].rows() != n)
      throw_invalid("Q[" + std::to_string(k) + "].rows()", num(Qs[k].rows()),
                    "must equal n = " + num(n));
    if (Rs[k].rows() != s.B.cols())
      throw_invalid("R[" + std::to_string(k) + "].rows()", num(Rs[k].rows()),
                    "must equal the phase's input size " + num(s.B.cols()));
    require_psd(Qs[k], "Q");
    require_pd(Rs[k], "R");
  }
  if (!target.x_desired.empty() && static_cast<int>(target.x_desired.size()) != L)
    throw_invalid("target.x_desired.size()", num(target.x_desired.size()),
                  "must be 0 or L = " + num(L));
  if (!target.u_desired.empty() && static_cast<int>(target.u_desired.size()) != L)
    throw_invalid("target.u_desired.size()", num(target.u_desired.size()),
                  "must be 0 or L = " + num(L));
  for (int k = 0; k < static_cast<int>(target.x_desired.size()); ++k)
    if (target.x_desired[k].size() != n)
      throw_invalid("target.x_desired[" + std::to_string(k) + "].size()",
                    num(target.x_desired[k].size()), "must equal n");
  for (int k = 0; k < static_cast<int>(target.u_desired.size()); ++k)
    if (target.u_desired[k].size() != period[k].B.cols())
      throw_invalid("target.u_desired[" + std::to_string(k) + "].size()",
                    num(target.u_desired[k].size()), "must equal the phase's input size");
}

// Stabilisability of the periodic pair = of the lifted (monodromy) pair.
void require_periodic_stabilisable(const std::vector<LinearModel>& period, int n) {
  const int L = static_cast<int>(period.size());
  Eigen::MatrixXd Al = Eigen::MatrixXd::Identity(n, n);
  int mtot = 0;
  for (const auto& s : period) mtot += static_cast<int>(s.B.cols());
  Eigen::MatrixXd Bl(n, mtot);
  int col = 0;
  for (int k = 0; k < L; ++k) {
    const int m = static_cast<int>(period[k].B.cols());
    if (col > 0) Bl.leftCols(col) = period[k].A * Bl.leftCols(col);
    Bl.middleCols(col, m) = period[k].B;
    col += m;
    Al = period[k].A * Al;
  }
  require_stabilisable(Al, Bl, "period");
}

// The periodic problem (models, weights, target) and its backward Riccati step.
struct PeriodicProblem {
  const std::vector<LinearModel>& period;
  const std::vector<Eigen::MatrixXd>& Qs;
  const std::vector<Eigen::MatrixXd>& Rs;
  const PeriodicLqTarget& target;
  int n;

  Eigen::VectorXd xd(int k) const {
    return target.x_desired.empty() ? Eigen::VectorXd::Zero(n) : target.x_desired[k];
  }
  Eigen::VectorXd ud(int k) const {
    return target.u_desired.empty() ? Eigen::VectorXd::Zero(period[k].B.cols())
                                    : target.u_desired[k];
  }

  // one backward step (B.3)-(B.5) from (P1, q1, r1) at phase k+1 to phase k
  void step(int k, const Eigen::MatrixXd& P1, const Eigen::VectorXd& q1, double r1,
            Eigen::MatrixXd& P, Eigen::VectorXd& q, double& r, Eigen::MatrixXd& K,
            Eigen::VectorXd& g) const {
    const Eigen::MatrixXd& A = period[k].A;
    const Eigen::MatrixXd& B = period[k].B;
    const Eigen::MatrixXd& Q = Qs[k];
    const Eigen::MatrixXd& R = Rs[k];
    const Eigen::MatrixXd BtP = B.transpose() * P1;
    const Eigen::MatrixXd S = R + BtP * B;
    const Eigen::LLT<Eigen::MatrixXd> llt(S);
    K = -llt.solve(BtP * A);
    const Eigen::VectorXd xdk = xd(k), udk = ud(k);
    const Eigen::VectorXd lin = B.transpose() * q1 - R * udk;
    g = -llt.solve(lin);
    P = Q + A.transpose() * P1 * A + (A.transpose() * BtP.transpose()) * K;
    P = 0.5 * (P + P.transpose());
    q = (A + B * K).transpose() * q1 - Q * xdk - K.transpose() * R * udk;
    r = r1 + xdk.dot(Q * xdk) + udk.dot(R * udk) + lin.dot(g);
  }
};

// Backward sweeps over the period until P and q settle (res.P, q, r, K, g, iterations, converged).
void sweep_to_convergence(const PeriodicProblem& pb, const PeriodicLqSettings& settings,
                          PeriodicLqResult& res) {
  const int L = static_cast<int>(pb.period.size());
  const int n = pb.n;
  // start from a zero terminal cost, so the sweeps are the finite-horizon costs-to-go and r_k is
  // the true infinite-horizon constant when that is finite (zero average stage cost)
  Eigen::MatrixXd P_next = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd q_next = Eigen::VectorXd::Zero(n);
  double r_next = 0.0;
  std::vector<Eigen::MatrixXd> P_prev(L, Eigen::MatrixXd::Constant(n, n, INFINITY));
  std::vector<Eigen::VectorXd> q_prev(L, Eigen::VectorXd::Constant(n, INFINITY));
  for (int sweep = 1; sweep <= settings.max_sweeps; ++sweep) {
    for (int k = L - 1; k >= 0; --k) {
      pb.step(k, P_next, q_next, r_next, res.P[k], res.q[k], res.r[k], res.K[k], res.g[k]);
      P_next = res.P[k];
      q_next = res.q[k];
      r_next = res.r[k];
    }
    double change = 0.0;
    for (int k = 0; k < L; ++k) {
      const double sP = scale_of(res.P[k]);
      change = std::max(change, (res.P[k] - P_prev[k]).cwiseAbs().maxCoeff() / sP);
      const double sq = std::max(1.0, res.q[k].size() ? res.q[k].cwiseAbs().maxCoeff() : 0.0);
      if (n > 0) change = std::max(change, (res.q[k] - q_prev[k]).cwiseAbs().maxCoeff() / sq);
      P_prev[k] = res.P[k];
      q_prev[k] = res.q[k];
    }
    res.iterations = sweep;
    if (!std::isfinite(change)) {
      if (sweep > 1) break;  // diverged (not detectable): report, don't throw
      continue;
    }
    if (change <= settings.tolerance) {
      res.converged = true;
      break;
    }
  }
}

// Residual of the periodic Riccati equation at the returned solution (res.residual).
void riccati_residual(const PeriodicProblem& pb, PeriodicLqResult& res) {
  const int L = static_cast<int>(pb.period.size());
  res.residual = 0.0;
  for (int k = 0; k < L; ++k) {
    Eigen::MatrixXd P;
    Eigen::VectorXd q, g;
    Eigen::MatrixXd K;
    double r;
    pb.step(k, res.P[(k + 1) % L], res.q[(k + 1) % L], 0.0, P, q, r, K, g);
    res.residual =
        std::max(res.residual, (P - res.P[k]).cwiseAbs().maxCoeff() / scale_of(res.P[k]));
  }
}

// Gains consistent with the stored periodic P (K_k uses P_{k+1 mod L}), and the closed loop's
// monodromy matrix and spectral radius.
void periodic_gains(const PeriodicProblem& pb, PeriodicLqResult& res) {
  const int L = static_cast<int>(pb.period.size());
  const int n = pb.n;
  const std::vector<LinearModel>& period = pb.period;
  for (int k = 0; k < L; ++k) {
    Eigen::MatrixXd P;
    Eigen::VectorXd q;
    double r;
    pb.step(k, res.P[(k + 1) % L], res.q[(k + 1) % L], res.r[(k + 1) % L], P, q, r, res.K[k],
            res.g[k]);
  }
  res.monodromy = Eigen::MatrixXd::Identity(n, n);
  for (int k = 0; k < L; ++k)
    res.monodromy = (period[k].A + period[k].B * res.K[k]) * res.monodromy;
  res.spectral_radius = spectral_radius_of(res.monodromy);
}

}  // namespace

PeriodicLqResult solve_periodic_lq(const std::vector<LinearModel>& period,
                                   const std::vector<Eigen::MatrixXd>& Qs,
                                   const std::vector<Eigen::MatrixXd>& Rs,
                                   const PeriodicLqTarget& target,
                                   const PeriodicLqSettings& settings) {
  check_inputs(period, Qs, Rs, target, settings);
  const int L = static_cast<int>(period.size());
  const int n = static_cast<int>(period[0].A.rows());
  require_periodic_stabilisable(period, n);
  const PeriodicProblem pb{period, Qs, Rs, target, n};

  PeriodicLqResult res;
  res.P.assign(L, Eigen::MatrixXd::Zero(n, n));
  res.K.resize(L);
  res.g.resize(L);
  res.q.assign(L, Eigen::VectorXd::Zero(n));
  res.r.assign(L, 0.0);

  sweep_to_convergence(pb, settings, res);
  riccati_residual(pb, res);
  periodic_gains(pb, res);
  return res;
}

PeriodicLqResult solve_periodic_lq(const std::vector<LinearModel>& period, const Eigen::MatrixXd& Q,
                                   const Eigen::MatrixXd& R, const PeriodicLqTarget& target,
                                   const PeriodicLqSettings& settings) {
  const size_t L = period.size();
  return solve_periodic_lq(period, std::vector<Eigen::MatrixXd>(L, Q),
                           std::vector<Eigen::MatrixXd>(L, R), target, settings);
}

TerminalCost terminal_cost(const std::vector<LinearModel>& period, const Eigen::MatrixXd& Q,
                           const Eigen::MatrixXd& R, const Eigen::VectorXd& target_m,
                           const PeriodicLqSettings& settings) {
  if (period.empty()) throw_invalid("period.size()", "0", "need at least one phase");
  const int n = static_cast<int>(period[0].A.rows());
  const int d = static_cast<int>(period[0].B.cols());
  if (n != 2 * d && n != 3 * d)
    throw_invalid("period[0].A.rows()", num(n),
                  "must be 2 d ([p; v]) or 3 d ([p; v; a]) for the autopilot model");
  if (target_m.size() != d)
    throw_invalid("target_m.size()", num(target_m.size()), "must equal d = " + num(d));
  if (!target_m.allFinite()) throw_invalid("target_m", "non-finite", "must be finite");
  TerminalCost F;
  F.x_e = Eigen::VectorXd::Zero(n);
  F.x_e.head(d) = target_m;
  F.u_e = target_m;
  // the model is translation invariant with u: (x_e, u_e) is an equilibrium, so the cost about
  // it is the regulator cost of dx = x - x_e, du = u - u_e (q = -P x_e, r = x_e' P x_e)
  F.lq = solve_periodic_lq(period, Q, R, {}, settings);
  F.P = F.lq.P;
  F.K = F.lq.K;
  return F;
}

double evaluate_terminal_cost(const TerminalCost& F, const Eigen::VectorXd& x, int phase) {
  const int L = static_cast<int>(F.P.size());
  if (L == 0) throw_invalid("TerminalCost.P.size()", "0", "empty terminal cost");
  const int k = ((phase % L) + L) % L;
  const Eigen::VectorXd dx = x - F.x_e;
  return dx.dot(F.P[k] * dx);
}

}  // namespace skein::controller
