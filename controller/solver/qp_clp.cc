// Clp-backed node QP (see qp_clp.h).
#include "controller/solver/qp_clp.h"

#include <cmath>
#include <coin/ClpSimplex.hpp>
#include <coin/CoinMessageHandler.hpp>
#include <vector>

#include "controller/solver/miqp.h"

namespace skein::solver {

namespace {

// Clp prints some messages even at log level 0; a node QP must never write to the terminal.
class SilentHandler : public CoinMessageHandler {
 public:
  int print() override { return 0; }
  CoinMessageHandler* clone() const override { return new SilentHandler(*this); }
};

}  // namespace

struct ClpNodeQp::Impl {
  const MiqpProblem* problem = nullptr;
  double primal_tolerance = 1e-9;
  ClpSimplex base;  // H, f, lb, ub, inequalities and equalities: the rows every node has
  SilentHandler handler;
  std::vector<std::vector<int>> alt_first_row;  // [d][a] → first alternative row
  std::vector<std::vector<int>> alt_rows;       // [d][a] → number of rows
  // all alternative rows, row-major sparse, and whether each is switched on
  std::vector<CoinBigIndex> row_start;
  std::vector<int> row_col;
  std::vector<double> row_val, row_b;
  std::vector<char> row_on;
  // scratch for the rows of one node
  std::vector<CoinBigIndex> node_start;
  std::vector<int> node_col;
  std::vector<double> node_val, node_lo, node_up;
  int iterations = 0;
  int last_status = 0;
  int last_secondary = 0;
};

ClpNodeQp::ClpNodeQp(const MiqpProblem& p, double primal_tolerance)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.problem = &p;
  m.primal_tolerance = primal_tolerance;
  const int n = static_cast<int>(p.f.size());
  const int n_in = static_cast<int>(p.inequalities.A.rows());
  const int n_eq = static_cast<int>(p.equalities.A.rows());
  const int rows = n_in + n_eq;

  // the fixed rows, column-major for loadProblem
  std::vector<CoinBigIndex> start(n + 1, 0);
  std::vector<int> index;
  std::vector<double> value;
  for (int j = 0; j < n; ++j) {
    start[j] = static_cast<CoinBigIndex>(index.size());
    for (int i = 0; i < n_in; ++i) {
      if (p.inequalities.A(i, j) != 0.0) {
        index.push_back(i);
        value.push_back(p.inequalities.A(i, j));
      }
    }
    for (int i = 0; i < n_eq; ++i) {
      if (p.equalities.A(i, j) != 0.0) {
        index.push_back(n_in + i);
        value.push_back(p.equalities.A(i, j));
      }
    }
  }
  start[n] = static_cast<CoinBigIndex>(index.size());
  std::vector<double> row_lo(rows, -COIN_DBL_MAX), row_up(rows, COIN_DBL_MAX);
  for (int i = 0; i < n_in; ++i) row_up[i] = p.inequalities.b(i);
  for (int i = 0; i < n_eq; ++i) row_lo[n_in + i] = row_up[n_in + i] = p.equalities.b(i);
  std::vector<double> col_lo(n), col_up(n), obj(n);
  for (int j = 0; j < n; ++j) {
    col_lo[j] = std::isfinite(p.lb(j)) ? p.lb(j) : -COIN_DBL_MAX;
    col_up[j] = std::isfinite(p.ub(j)) ? p.ub(j) : COIN_DBL_MAX;
    obj[j] = p.f(j);
  }
  m.base.passInMessageHandler(&m.handler);
  m.base.setLogLevel(0);
  m.base.loadProblem(n, rows, start.data(), index.data(), value.data(), col_lo.data(),
                     col_up.data(), obj.data(), row_lo.data(), row_up.data());
  // Clp's objective is c'x + ½x'Qx with Q given as ONE triangle (the lower one, column-wise):
  // listing both triangles counts every off-diagonal twice (measured: wrong optima).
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
  if (!q_index.empty())
    m.base.loadQuadraticObjective(n, q_start.data(), q_index.data(), q_value.data());
  // no scaling: tolerances then mean what they say in the problem's own units
  m.base.scaling(0);
  m.base.setPrimalTolerance(primal_tolerance);
  m.base.setDualTolerance(1e-9);
  m.base.setMaximumIterations(100000);

  // the alternative rows
  m.alt_first_row.resize(p.disjunctions.size());
  m.alt_rows.resize(p.disjunctions.size());
  m.row_start.push_back(0);
  for (size_t d = 0; d < p.disjunctions.size(); ++d) {
    for (const LinearRows& alt : p.disjunctions[d].alternatives) {
      m.alt_first_row[d].push_back(static_cast<int>(m.row_b.size()));
      m.alt_rows[d].push_back(static_cast<int>(alt.A.rows()));
      for (Eigen::Index i = 0; i < alt.A.rows(); ++i) {
        for (int j = 0; j < n; ++j) {
          if (alt.A(i, j) != 0.0) {
            m.row_col.push_back(j);
            m.row_val.push_back(alt.A(i, j));
          }
        }
        m.row_start.push_back(static_cast<CoinBigIndex>(m.row_col.size()));
        m.row_b.push_back(alt.b(i));
      }
    }
  }
  m.row_on.assign(m.row_b.size(), 0);
}

ClpNodeQp::~ClpNodeQp() = default;

int ClpNodeQp::alternative_row(int d, int a) const { return impl_->alt_first_row[d][a]; }

void ClpNodeQp::set_alternative(int d, int a, bool on) {
  Impl& m = *impl_;
  const int r0 = m.alt_first_row[d][a];
  for (int i = 0; i < m.alt_rows[d][a]; ++i) m.row_on[r0 + i] = on ? 1 : 0;
}

QpStatus ClpNodeQp::solve(Eigen::VectorXd& z, double& objective) {
  Impl& m = *impl_;
  // A node's model is the base model plus exactly its switched-on rows. Keeping every
  // alternative row in one model and freeing the unused ones (row bounds ±inf) was tried first:
  // Clp's quadratic primal then stopped with its "looping" status 10 on ~35% of the MPC
  // instances; with only the active rows it did not once in the test campaign (docs/miqp.md).
  // Its warm basis did not pay either (slower than the slack basis at this size).
  m.node_start.assign(1, 0);
  m.node_col.clear();
  m.node_val.clear();
  m.node_lo.clear();
  m.node_up.clear();
  for (size_t r = 0; r < m.row_on.size(); ++r) {
    if (!m.row_on[r]) continue;
    for (CoinBigIndex k = m.row_start[r]; k < m.row_start[r + 1]; ++k) {
      m.node_col.push_back(m.row_col[k]);
      m.node_val.push_back(m.row_val[k]);
    }
    m.node_start.push_back(static_cast<CoinBigIndex>(m.node_col.size()));
    m.node_lo.push_back(-COIN_DBL_MAX);
    m.node_up.push_back(m.row_b[r]);
  }
  ClpSimplex model(m.base);
  model.passInMessageHandler(&m.handler);
  if (!m.node_lo.empty()) {
    model.addRows(static_cast<int>(m.node_lo.size()), m.node_lo.data(), m.node_up.data(),
                  m.node_start.data(), m.node_col.data(), m.node_val.data());
  }
  model.primal();
  m.iterations = model.numberIterations();
  int status = model.status();
  // status 10 is Clp's "looping, try another algorithm": continue from where it stopped
  for (int retry = 0; retry < 3 && status == 10; ++retry) {
    model.primal(1);
    m.iterations += model.numberIterations();
    status = model.status();
  }
  m.last_status = status;
  m.last_secondary = model.secondaryStatus();
  if (status == 1) return QpStatus::infeasible;
  if (status == 2) return QpStatus::unbounded;
  if (status != 0) return QpStatus::failed;
  const int n = static_cast<int>(m.problem->f.size());
  z = Eigen::Map<const Eigen::VectorXd>(model.primalColumnSolution(), n);
  if (!z.allFinite()) return QpStatus::failed;
  objective = objective_value(*m.problem, z);
  return QpStatus::optimal;
}

int ClpNodeQp::last_iterations() const { return impl_->iterations; }
int ClpNodeQp::last_clp_status() const { return impl_->last_status; }
int ClpNodeQp::last_clp_secondary_status() const { return impl_->last_secondary; }

}  // namespace skein::solver
