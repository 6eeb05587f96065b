#include "controller/invariant_set.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "controller/errors.h"

namespace skein::controller {
namespace {

// Gilbert-Tan with optional step-dependent margins. Block t of rows is
//   H Phi^t x <= h - m_t,   m_t = sum_{s < N+t} h_W(D' (Phi^s)' H_r')   (m_t = 0 when W is empty).
InvariantSetResult gilbert_tan(const Eigen::MatrixXd& Phi, const Polyhedron& X,
                               const BoxDisturbance* W, int horizon,
                               const InvariantSetSettings& st) {
  const int n = static_cast<int>(Phi.rows());
  if (Phi.cols() != n) throw_invalid("A_cl.cols()", Phi.cols(), "A_cl must be square");
  if (X.A.cols() != n)
    throw_invalid("constraints.A.cols()", X.A.cols(), "must equal the state size");
  if (X.A.rows() != X.b.size())
    throw_invalid("constraints.b.size()", X.b.size(), "must equal constraints.A.rows()");
  if (st.max_iterations < 1) throw_invalid("max_iterations", st.max_iterations, "must be >= 1");
  if (!(st.tolerance >= 0.0)) throw_invalid("tolerance", st.tolerance, "must be >= 0");
  const bool robust = W != nullptr && W->D.cols() > 0;
  if (robust) {
    if (W->D.rows() != n) throw_invalid("W.D.rows()", W->D.rows(), "must equal the state size");
    if (W->w_bar.size() != W->D.cols())
      throw_invalid("W.w_bar.size()", W->w_bar.size(), "must equal W.D.cols()");
    for (int l = 0; l < W->w_bar.size(); ++l)
      if (!(W->w_bar(l) >= 0.0) || !std::isfinite(W->w_bar(l)))
        throw_invalid("w_bar[" + std::to_string(l) + "]", W->w_bar(l),
                      "disturbance bound must be finite and >= 0");
    if (horizon < 0) throw_invalid("horizon N", horizon, "must be >= 0");
  }
  const Polyhedron base = normalize_rows(X);
  const Eigen::MatrixXd& H = base.A;
  const int rows = static_cast<int>(H.rows());

  // margins: m accumulates h_W over s < N + t; HPhi_s = H Phi^s
  Eigen::VectorXd m = Eigen::VectorXd::Zero(rows);
  Eigen::MatrixXd HPhi = H;       // H Phi^s for the margin sum
  auto add_margin_term = [&]() {  // adds s = current, then advances HPhi
    if (robust) m += (HPhi * W->D).cwiseAbs() * W->w_bar;
    HPhi = HPhi * Phi;
  };
  if (robust)
    for (int s = 0; s < horizon; ++s) add_margin_term();

  InvariantSetResult res;
  std::vector<Eigen::RowVectorXd> set_rows;
  std::vector<double> set_b;
  for (int r = 0; r < rows; ++r) {
    set_rows.push_back(H.row(r));
    set_b.push_back(base.b(r) - m(r));
  }
  Polyhedron O;
  O.A = H;
  O.b = base.b - m;
  PolyhedronLp lp(O);
  {
    const SupportResult s = lp.maximize(Eigen::VectorXd::Zero(n));
    ++res.lp_solves;
    if (s.status == LpStatus::infeasible) {
      res.status = InvariantSetStatus::empty;
      res.set = O;
      return res;
    }
  }
  Eigen::MatrixXd Ht = H;  // H Phi^t
  for (int t = 1; t <= st.max_iterations; ++t) {
    Ht = Ht * Phi;
    if (robust) add_margin_term();  // m now sums s < N + t
    const Eigen::VectorXd ht = base.b - m;
    std::vector<int> added;
    for (int r = 0; r < rows; ++r) {
      const double nr = Ht.row(r).norm();
      if (nr == 0.0) {
        if (ht(r) < -st.tolerance) {  // 0 <= negative: no point satisfies it
          res.status = InvariantSetStatus::empty;
          return res;
        }
        continue;
      }
      const SupportResult s = lp.maximize(Ht.row(r).transpose());
      ++res.lp_solves;
      if (s.status == LpStatus::infeasible) {
        res.status = InvariantSetStatus::empty;
        return res;
      }
      if (s.status == LpStatus::error) {
        res.status = InvariantSetStatus::lp_failure;
        return res;
      }
      if (s.status == LpStatus::optimal && s.value <= ht(r) + st.tolerance * std::max(1.0, nr))
        continue;
      added.push_back(r);
    }
    if (added.empty()) {
      res.converged = true;
      res.status = InvariantSetStatus::converged;
      res.determinedness_index = t - 1;
      break;
    }
    Eigen::MatrixXd Anew(static_cast<int>(added.size()), n);
    Eigen::VectorXd bnew(static_cast<int>(added.size()));
    for (size_t i = 0; i < added.size(); ++i) {
      // rows scaled to unit norm keep the LP well conditioned as Phi^t shrinks them
      const double nr = Ht.row(added[i]).norm();
      Anew.row(i) = Ht.row(added[i]) / nr;
      bnew(i) = ht(added[i]) / nr;
      set_rows.push_back(Anew.row(i));
      set_b.push_back(bnew(i));
    }
    lp.add_rows(Anew, bnew);
  }
  res.set.A.resize(static_cast<int>(set_rows.size()), n);
  res.set.b.resize(static_cast<int>(set_rows.size()));
  for (size_t i = 0; i < set_rows.size(); ++i) {
    res.set.A.row(i) = set_rows[i];
    res.set.b(i) = set_b[i];
  }
  if (!res.converged) res.status = InvariantSetStatus::iteration_limit;
  if (st.remove_redundant && res.converged) res.set = remove_redundant_rows(res.set, st.tolerance);
  return res;
}

}  // namespace

InvariantSetResult maximal_invariant_set(const Eigen::MatrixXd& A_cl, const Polyhedron& constraints,
                                         const InvariantSetSettings& settings) {
  return gilbert_tan(A_cl, constraints, nullptr, 0, settings);
}

InvariantSetResult maximal_invariant_set(const Eigen::MatrixXd& A_cl, const Polyhedron& constraints,
                                         int max_iterations) {
  InvariantSetSettings s;
  s.max_iterations = max_iterations;
  return gilbert_tan(A_cl, constraints, nullptr, 0, s);
}

InvariantSetResult maximal_robust_invariant_set(const Eigen::MatrixXd& A_cl,
                                                const Polyhedron& constraints,
                                                const BoxDisturbance& W, int horizon,
                                                const InvariantSetSettings& settings) {
  return gilbert_tan(A_cl, constraints, &W, horizon, settings);
}

InvariantSetResult terminal_set(const LinearModel& model, const Eigen::MatrixXd& K,
                                const StageConstraints& c, const Eigen::VectorXd& x_e,
                                const Eigen::VectorXd& u_e, const BoxDisturbance& W, int horizon,
                                const InvariantSetSettings& settings) {
  const int n = static_cast<int>(model.A.rows());
  const int m = static_cast<int>(model.B.cols());
  if (K.rows() != m || K.cols() != n) throw_invalid("K.rows()", K.rows(), "K must be m x n");
  if (x_e.size() != n) throw_invalid("x_e.size()", x_e.size(), "must equal the state size");
  if (u_e.size() != m) throw_invalid("u_e.size()", u_e.size(), "must equal the input size");
  if (c.Gx.cols() != n || c.Gu.cols() != m)
    throw_invalid("constraints.Gx.cols()", c.Gx.cols(), "size mismatch");
  if (horizon < 1) throw_invalid("horizon N", horizon, "must be >= 1");
  // terminal law u = K (x - x_e) + u_e, in dx = x - x_e
  Polyhedron X;
  X.A = c.Gx + c.Gu * K;
  X.b = c.h - c.Gx * x_e - c.Gu * u_e;
  const Eigen::MatrixXd Phi = model.A + model.B * K;
  InvariantSetResult r = W.D.cols() > 0 ? gilbert_tan(Phi, X, &W, horizon, settings)
                                        : gilbert_tan(Phi, X, nullptr, 0, settings);
  if (r.set.A.rows() > 0) r.set = translate(r.set, x_e);
  return r;
}

}  // namespace skein::controller
