// Clp-backed node QP (see qp_clp.h).
#include "controller/qp_clp.h"

#include "controller/miqp.h"

#include <coin/ClpSimplex.hpp>
#include <coin/CoinMessageHandler.hpp>

#include <cmath>
#include <vector>

namespace skein::controller {

namespace {

// Clp prints some errors even at log level 0; a node QP must never write to the terminal.
class SilentHandler : public CoinMessageHandler {
 public:
  int print() override { return 0; }
  CoinMessageHandler* clone() const override { return new SilentHandler(*this); }
};

}  // namespace

struct ClpNodeQp::Impl {
  const MiqpProblem* problem = nullptr;
  ClpSimplex model;
  SilentHandler handler;
  std::vector<std::vector<int>> alt_first_row;  // [d][a] → first model row
  std::vector<std::vector<int>> alt_rows;       // [d][a] → number of rows
  std::vector<double> alt_upper;                // model row → its b (for switching on)
  int iterations = 0;
};

ClpNodeQp::ClpNodeQp(const MiqpProblem& p, double primal_tolerance) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.problem = &p;
  const int n = static_cast<int>(p.f.size());
  const int n_in = static_cast<int>(p.inequalities.A.rows());
  const int n_eq = static_cast<int>(p.equalities.A.rows());
  int n_alt = 0;
  m.alt_first_row.resize(p.disjunctions.size());
  m.alt_rows.resize(p.disjunctions.size());
  for (size_t d = 0; d < p.disjunctions.size(); ++d) {
    for (const LinearRows& alt : p.disjunctions[d].alternatives) {
      m.alt_first_row[d].push_back(n_in + n_eq + n_alt);
      m.alt_rows[d].push_back(static_cast<int>(alt.A.rows()));
      n_alt += static_cast<int>(alt.A.rows());
    }
  }
  const int rows = n_in + n_eq + n_alt;

  // one dense row block, then column-major packing (Clp's loadProblem takes columns)
  Eigen::MatrixXd A(rows, n);
  std::vector<double> row_lo(rows, -COIN_DBL_MAX), row_up(rows, COIN_DBL_MAX);
  m.alt_upper.assign(rows, COIN_DBL_MAX);
  if (n_in > 0) A.topRows(n_in) = p.inequalities.A;
  for (int i = 0; i < n_in; ++i) row_up[i] = p.inequalities.b(i);
  if (n_eq > 0) A.middleRows(n_in, n_eq) = p.equalities.A;
  for (int i = 0; i < n_eq; ++i) row_lo[n_in + i] = row_up[n_in + i] = p.equalities.b(i);
  for (size_t d = 0; d < p.disjunctions.size(); ++d) {
    for (size_t a = 0; a < p.disjunctions[d].alternatives.size(); ++a) {
      const LinearRows& alt = p.disjunctions[d].alternatives[a];
      const int r0 = m.alt_first_row[d][a];
      A.middleRows(r0, alt.A.rows()) = alt.A;
      for (Eigen::Index i = 0; i < alt.A.rows(); ++i) m.alt_upper[r0 + i] = alt.b(i);
    }
  }
  std::vector<CoinBigIndex> start(n + 1, 0);
  std::vector<int> index;
  std::vector<double> value;
  for (int j = 0; j < n; ++j) {
    start[j] = static_cast<CoinBigIndex>(index.size());
    for (int i = 0; i < rows; ++i) {
      if (A(i, j) != 0.0) {
        index.push_back(i);
        value.push_back(A(i, j));
      }
    }
  }
  start[n] = static_cast<CoinBigIndex>(index.size());
  std::vector<double> col_lo(n), col_up(n), obj(n);
  for (int j = 0; j < n; ++j) {
    col_lo[j] = std::isfinite(p.lb(j)) ? p.lb(j) : -COIN_DBL_MAX;
    col_up[j] = std::isfinite(p.ub(j)) ? p.ub(j) : COIN_DBL_MAX;
    obj[j] = p.f(j);
  }
  m.model.passInMessageHandler(&m.handler);
  m.model.setLogLevel(0);
  m.model.loadProblem(n, rows, start.data(), index.data(), value.data(), col_lo.data(),
                      col_up.data(), obj.data(), row_lo.data(), row_up.data());
  // Clp's objective is c'x + ½x'Qx with Q given as ONE triangle: listing both triangles counts
  // every off-diagonal twice (measured: wrong optima), and its barrier wants the lower one.
  std::vector<CoinBigIndex> q_start(n + 1, 0);
  std::vector<int> q_index;
  std::vector<double> q_value;
  for (int j = 0; j < n; ++j) {
    q_start[j] = static_cast<CoinBigIndex>(q_index.size());
    for (int i = j; i < n; ++i) {
      if (p.H(i, j) != 0.0) {
        q_index.push_back(i);
        q_value.push_back(p.H(i, j));
      }
    }
  }
  q_start[n] = static_cast<CoinBigIndex>(q_index.size());
  if (!q_index.empty()) m.model.loadQuadraticObjective(n, q_start.data(), q_index.data(), q_value.data());
  // no scaling: tolerances then mean what they say in the problem's own units (and it is
  // slightly faster at this size)
  m.model.scaling(0);
  m.model.setPrimalTolerance(primal_tolerance);
  m.model.setDualTolerance(1e-9);
  m.model.setMaximumIterations(100000);
}

ClpNodeQp::~ClpNodeQp() = default;

int ClpNodeQp::alternative_row(int d, int a) const { return impl_->alt_first_row[d][a]; }

void ClpNodeQp::set_alternative(int d, int a, bool on) {
  Impl& m = *impl_;
  const int r0 = m.alt_first_row[d][a];
  for (int i = 0; i < m.alt_rows[d][a]; ++i) {
    m.model.setRowUpper(r0 + i, on ? m.alt_upper[r0 + i] : COIN_DBL_MAX);
  }
}

QpStatus ClpNodeQp::solve(Eigen::VectorXd& z, double& objective) {
  Impl& m = *impl_;
  // Clp's quadratic primal from a previous optimal basis was ~2.5x slower than from the slack
  // basis at this size (docs/miqp.md), so every node starts cold.
  m.model.allSlackBasis(true);
  m.model.primal();
  m.iterations = m.model.numberIterations();
  const int status = m.model.status();
  if (status == 1) return QpStatus::infeasible;
  if (status == 2) return QpStatus::unbounded;
  if (status != 0) return QpStatus::failed;
  const int n = static_cast<int>(m.problem->f.size());
  z = Eigen::Map<const Eigen::VectorXd>(m.model.primalColumnSolution(), n);
  if (!z.allFinite()) return QpStatus::failed;
  objective = objective_value(*m.problem, z);
  return QpStatus::optimal;
}

int ClpNodeQp::last_iterations() const { return impl_->iterations; }

}  // namespace skein::controller
