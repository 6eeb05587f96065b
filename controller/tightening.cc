#include "controller/tightening.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "controller/errors.h"

namespace skein::controller {

const char* to_string(TighteningFeedback feedback) {
  switch (feedback) {
    case TighteningFeedback::hold:
      return "hold";
    case TighteningFeedback::lq:
      return "lq";
  }
  return "unknown";
}
namespace {

void validate_w(const BoxDisturbance& W, int n) {
  if (W.D.rows() != n)
    throw_invalid("W.D.rows()", W.D.rows(), "must equal the state size " + std::to_string(n));
  if (W.D.cols() != W.w_bar.size())
    throw_invalid("W.w_bar.size()", W.w_bar.size(),
                  "must equal W.D.cols() = " + std::to_string(W.D.cols()));
  for (int l = 0; l < W.w_bar.size(); ++l)
    if (!(W.w_bar(l) >= 0.0) || !std::isfinite(W.w_bar(l)))
      throw_invalid("w_bar[" + std::to_string(l) + "]", W.w_bar(l),
                    "disturbance bound must be finite and >= 0");
}

// h_W(E' a) = sum_l w_bar_l |(E' a)_l|: the support function of E W in direction a
double support_box(const Eigen::MatrixXd& E, const Eigen::VectorXd& w_bar,
                   const Eigen::VectorXd& a) {
  if (E.cols() == 0) return 0.0;
  return (E.transpose() * a).cwiseAbs().dot(w_bar);
}

}  // namespace

BoxDisturbance position_disturbance(int dims, double w_bar_m, int state_blocks) {
  if (dims < 1 || dims > 3) throw_invalid("dims", dims, "must be 1, 2 or 3");
  if (state_blocks != 2 && state_blocks != 3)
    throw_invalid("state_blocks", state_blocks, "must be 2 ([p; v]) or 3 ([p; v; a])");
  if (!(w_bar_m >= 0.0) || !std::isfinite(w_bar_m))
    throw_invalid("w_bar_m", w_bar_m, "disturbance bound must be finite and >= 0");
  BoxDisturbance W;
  W.D = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(state_blocks) * dims, dims);
  W.D.topRows(dims).setIdentity();
  W.w_bar = Eigen::VectorXd::Constant(dims, w_bar_m);
  return W;
}

BoxDisturbance kick_residual_disturbance(const AutopilotModel& model, double tick_s, double w_bar_m,
                                         int kick_lag_ticks, double residual_p_m,
                                         double residual_v_mps, double residual_a_mps2) {
  const int d = model.dims, nb = model.state_blocks();
  const Eigen::Index n = model.state_size(), d2 = static_cast<Eigen::Index>(2) * d;
  if (d < 1 || d > 3) throw_invalid("dims", d, "must be 1, 2 or 3");
  if (!(tick_s > 0.0) || !std::isfinite(tick_s)) throw_invalid("tick_s", tick_s, "must be > 0");
  if (kick_lag_ticks < 0 || kick_lag_ticks > 16)
    throw_invalid("kick_lag_ticks", kick_lag_ticks, "must be 0..16");
  for (auto [name, v] : {std::pair<const char*, double>{"w_bar_m", w_bar_m},
                         {"residual_p_m", residual_p_m},
                         {"residual_v_mps", residual_v_mps},
                         {"residual_a_mps2", residual_a_mps2}})
    if (!(v >= 0.0) || !std::isfinite(v)) throw_invalid(name, v, "must be finite and >= 0");
  if (residual_a_mps2 > 0.0 && !model.has_lag())
    throw_invalid(
        "residual_a_mps2", residual_a_mps2,
        "needs the lag state (model.lag_s > 0): without it the state has no acceleration");
  // per-axis response of a unit position kick after l ticks: [p; v(; a)] = e^{A_c l τ}[1; 0(; 0)]
  using Col = Eigen::Vector3d;  // per axis (p, v, a); a unused without the lag state
  std::vector<Col> v;
  for (int l = 0; l <= kick_lag_ticks; ++l) {
    const Eigen::MatrixXd A =
        l == 0 ? Eigen::MatrixXd::Identity(n, n) : discretize(model, l * tick_s).A;
    v.emplace_back(A(0, 0), A(d, 0), nb == 3 ? A(d2, 0) : 0.0);
  }
  std::vector<Col> cols;
  std::vector<double> bars;
  if (w_bar_m > 0.0) {
    if (v.size() == 2) {
      cols = {0.5 * (v[0] + v[1]), 0.5 * (v[0] - v[1])};
    } else if (v.size() > 2) {
      // The chain zonotope of the lags' responses: generators (v_0 + v_L)/2 and (v_l - v_{l-1})/2,
      // l = 1..L. Every v_k is in it (coefficients +1 up to k, -1 after: (v_0 + v_L)/2 +
      // (v_k - v_0)/2 - (v_L - v_k)/2 = v_k), hence the hull of ±v_k (one kick at any lag). Its
      // support on c is (|c'(v_0 + v_L)| + Σ_l |c'(v_l - v_{l-1})|)/2, which equals the hull's
      // max_k |c'v_k| whenever c'v_k is unimodal in k (the position and velocity of a decaying
      // kick are): robust_design.md §9.7. (Until 2026-12-24 the generators were the v_k
      // themselves, the zonotope Σ_k α_k v_k: L + 1 kicks per step in the position direction.)
      cols.push_back(0.5 * (v.front() + v.back()));
      for (size_t l = 1; l < v.size(); ++l) cols.push_back(0.5 * (v[l] - v[l - 1]));
    } else {
      cols = v;
    }
    bars.assign(cols.size(), w_bar_m);
  }
  if (residual_p_m > 0.0) {
    cols.emplace_back(1.0, 0.0, 0.0);
    bars.push_back(residual_p_m);
  }
  if (residual_v_mps > 0.0) {
    cols.emplace_back(0.0, 1.0, 0.0);
    bars.push_back(residual_v_mps);
  }
  if (residual_a_mps2 > 0.0) {
    cols.emplace_back(0.0, 0.0, 1.0);
    bars.push_back(residual_a_mps2);
  }
  const int q = static_cast<int>(cols.size());
  BoxDisturbance W;
  const Eigen::Index qd = static_cast<Eigen::Index>(q) * d;
  W.D = Eigen::MatrixXd::Zero(n, qd);
  W.w_bar.resize(qd);
  for (int a = 0; a < d; ++a)
    for (int k = 0; k < q; ++k) {
      for (int blk = 0; blk < nb; ++blk)
        W.D(blk * d + a, a * q + k) = cols[static_cast<size_t>(k)](blk);
      W.w_bar(a * q + k) = bars[static_cast<size_t>(k)];
    }
  return W;
}

void reserve_inner_tick_disturbance(StageConstraints& c, const BoxDisturbance& W) {
  if (c.inner_acceleration_rows == 0 || c.acceleration_rows == 0 || W.D.cols() == 0) return;
  if (W.D.rows() != c.Gx.cols())
    throw_invalid("W.D.rows()", W.D.rows(),
                  "must equal the state size " + std::to_string(c.Gx.cols()));
  const int inner0 = static_cast<int>(c.h.size()) - c.inner_acceleration_rows;
  for (int r = inner0; r < c.h.size(); ++r) {
    // the acceleration row at the inner tick's own state: the update instant's row
    const int acc = c.velocity_rows + (r - inner0) % c.acceleration_rows;
    c.h(r) -= support_box(W.D, W.w_bar, c.Gx.row(acc).transpose());
  }
}

TighteningResult tighten_periodic(const std::vector<LinearModel>& models,
                                  const std::vector<Eigen::MatrixXd>& gains,
                                  const BoxDisturbance& W, const StageConstraints& c, int horizon) {
  if (horizon < 1) throw_invalid("horizon N", horizon, "must be >= 1");
  if (models.empty()) throw_invalid("models.size()", 0, "need at least one model");
  if (gains.size() != models.size())
    throw_invalid("gains.size()", static_cast<double>(gains.size()),
                  "must equal models.size() = " + std::to_string(models.size()));
  const int n = static_cast<int>(models[0].A.rows());
  const int m = static_cast<int>(models[0].B.cols());
  for (size_t k = 0; k < models.size(); ++k) {
    if (!(models[k].step_s > 0.0) || !std::isfinite(models[k].step_s))
      throw_invalid("models[" + std::to_string(k) + "].step_s", models[k].step_s,
                    "must be finite and > 0");
    if (models[k].A.rows() != n || models[k].A.cols() != n || models[k].B.rows() != n ||
        models[k].B.cols() != m)
      throw_invalid("models[" + std::to_string(k) + "].A.rows()", models[k].A.rows(),
                    "inconsistent sizes");
    if (gains[k].rows() != m || gains[k].cols() != n)
      throw_invalid("gains[" + std::to_string(k) + "].rows()", gains[k].rows(),
                    "K must be " + std::to_string(m) + " x " + std::to_string(n));
  }
  validate_w(W, n);
  if (c.Gx.cols() != n || c.Gu.cols() != m || c.Gx.rows() != c.h.size() ||
      c.Gu.rows() != c.h.size())
    throw_invalid("constraints.Gx.cols()", c.Gx.cols(), "constraint sizes do not match the model");

  const int L = static_cast<int>(models.size());
  const int N = horizon;
  const int d = m;
  TighteningResult tr;
  tr.w_bar = W.w_bar;
  tr.dims = d;
  tr.state_size = n;
  tr.error_maps.resize(N + 1);
  // error_maps[t][s] = Phi_{t-1} ... Phi_{s+1} D, built forwards: E[t+1][s] = Phi_t E[t][s],
  // E[t+1][t] = D
  for (int t = 0; t < N; ++t) {
    const int k = t % L;
    const Eigen::MatrixXd Phi = models[k].A + models[k].B * gains[k];
    tr.error_maps[t + 1].reserve(t + 1);
    for (int s = 0; s < t; ++s) tr.error_maps[t + 1].push_back(Phi * tr.error_maps[t][s]);
    tr.error_maps[t + 1].push_back(W.D);
  }
  const int rows = static_cast<int>(c.h.size());
  tr.margins.assign(N + 1, Eigen::VectorXd::Zero(rows));
  tr.position_margin_inf_m.assign(N + 1, 0.0);
  for (int t = 1; t <= N; ++t) {
    // the input at step t is v_t + K_t e_t: an input row acts on the error through K_t
    const Eigen::MatrixXd& K = gains[t % L];
    for (int r = 0; r < rows; ++r) {
      const Eigen::VectorXd a = c.Gx.row(r).transpose() + K.transpose() * c.Gu.row(r).transpose();
      double mr = 0.0;
      for (int s = 0; s < t; ++s) mr += support_box(tr.error_maps[t][s], W.w_bar, a);
      tr.margins[t](r) = mr;
    }
    double pm = 0.0;
    for (int axis = 0; axis < d; ++axis) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
      e(axis) = 1.0;
      pm = std::max(pm, support_margin(tr, e, t));
    }
    tr.position_margin_inf_m[t] = pm;
  }
  return tr;
}

TighteningResult tighten(const LinearModel& model, const Eigen::MatrixXd& K,
                         const BoxDisturbance& W, const StageConstraints& constraints,
                         int horizon) {
  return tighten_periodic({model}, {K}, W, constraints, horizon);
}

double support_margin(const TighteningResult& tr, const Eigen::VectorXd& row_x, int step) {
  if (step < 0 || step >= static_cast<int>(tr.error_maps.size()))
    throw_invalid("step", step,
                  "must be in 0.." + std::to_string(static_cast<int>(tr.error_maps.size()) - 1));
  double m = 0.0;
  for (const auto& E : tr.error_maps[step]) {
    if (E.rows() != row_x.size())
      throw_invalid("row_x.size()", row_x.size(), "must equal the state size");
    m += support_box(E, tr.w_bar, row_x);
  }
  return m;
}

double position_row_margin(const TighteningResult& tr, const Eigen::VectorXd& a_p, int step) {
  if (a_p.size() != tr.dims)
    throw_invalid("a_p.size()", a_p.size(), "must equal dims = " + std::to_string(tr.dims));
  Eigen::VectorXd row = Eigen::VectorXd::Zero(tr.state_size);
  row.head(tr.dims) = a_p;
  return support_margin(tr, row, step);
}

BoxDisturbance fold_model_uncertainty(const BoxDisturbance& W, const Eigen::MatrixXd& A,
                                      double epsilon, const Eigen::VectorXd& x_bar) {
  const int n = static_cast<int>(A.rows());
  if (!(epsilon >= 0.0) || !std::isfinite(epsilon))
    throw_invalid("epsilon", epsilon, "model uncertainty must be finite and >= 0");
  validate_w(W, n);
  if (x_bar.size() != n) throw_invalid("x_bar.size()", x_bar.size(), "must equal the state size");
  for (int j = 0; j < n; ++j)
    if (!(x_bar(j) >= 0.0) || !std::isfinite(x_bar(j)))
      throw_invalid("x_bar[" + std::to_string(j) + "]", x_bar(j),
                    "state bound must be finite and >= 0");
  if (epsilon == 0.0) return W;
  BoxDisturbance out;
  out.D.resize(n, W.D.cols() + n);
  out.D << W.D, Eigen::MatrixXd::Identity(n, n);
  out.w_bar.resize(W.w_bar.size() + n);
  // |(dA x)_i| <= sum_j |dA_ij| |x_j| <= eps sum_j |A_ij| x_bar_j
  out.w_bar << W.w_bar, epsilon * (A.cwiseAbs() * x_bar);
  return out;
}

Eigen::VectorXd state_bound(const AutopilotModel& model, const VehicleLimits& limits) {
  const int d = model.dims;
  if (limits.workspace_lo_m.size() != d || limits.workspace_hi_m.size() != d)
    throw_invalid("VehicleLimits.workspace_lo_m.size()", limits.workspace_lo_m.size(),
                  "a workspace of size dims is needed to bound the state");
  Eigen::VectorXd xb(model.state_size());
  for (int a = 0; a < d; ++a)
    xb(a) = std::max(std::abs(limits.workspace_lo_m(a)), std::abs(limits.workspace_hi_m(a)));
  xb.segment(d, d).setConstant(limits.v_max_mps);
  // the lag state is a filter of the commanded acceleration, which the rows bound by a_max
  if (model.has_lag()) xb.tail(d).setConstant(limits.a_max_mps2);
  return xb;
}

UncertaintyCheck check_uncertain_closed_loop(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                             const Eigen::MatrixXd& K, double epsilon,
                                             int max_uncertain_entries) {
  const int n = static_cast<int>(A.rows());
  if (!(epsilon >= 0.0) || !std::isfinite(epsilon))
    throw_invalid("epsilon", epsilon, "model uncertainty must be finite and >= 0");
  if (A.cols() != n || B.rows() != n || K.rows() != B.cols() || K.cols() != n)
    throw_invalid("K.rows()", K.rows(), "A, B, K sizes do not match");
  auto rho = [](const Eigen::MatrixXd& M) {
    return Eigen::EigenSolver<Eigen::MatrixXd>(M, false).eigenvalues().cwiseAbs().maxCoeff();
  };
  UncertaintyCheck out;
  const Eigen::MatrixXd Acl = A + B * K;
  out.nominal_spectral_radius = rho(Acl);
  out.schur_nominal = out.nominal_spectral_radius < 1.0;
  std::vector<std::pair<int, int>> entries;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (A(i, j) != 0.0) entries.emplace_back(i, j);
  const int ne = epsilon > 0.0 ? static_cast<int>(entries.size()) : 0;
  if (ne > max_uncertain_entries)
    throw_invalid("nnz(A)", ne,
                  "too many uncertain entries for vertex enumeration (max_uncertain_entries = " +
                      std::to_string(max_uncertain_entries) + ")");
  out.worst_spectral_radius = out.nominal_spectral_radius;
  out.worst_delta_A = Eigen::MatrixXd::Zero(n, n);
  const long count = 1L << ne;
  Eigen::MatrixXd dA(n, n);
  for (long v = 0; v < count; ++v) {
    dA.setZero();
    for (int e = 0; e < ne; ++e) {
      const auto [i, j] = entries[e];
      dA(i, j) = ((v >> e) & 1 ? 1.0 : -1.0) * epsilon * std::abs(A(i, j));
    }
    const double r = rho(Acl + dA);
    if (r > out.worst_spectral_radius) {
      out.worst_spectral_radius = r;
      out.worst_delta_A = dA;
    }
  }
  out.vertices_checked = ne > 0 ? count : 0;
  out.schur_all_vertices = out.schur_nominal && out.worst_spectral_radius < 1.0;
  return out;
}

}  // namespace skein::controller
