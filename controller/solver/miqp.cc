// Problem validation, objective and the independent feasibility check shared by every backend.
#include "controller/solver/miqp.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace skein::solver {

namespace {

[[noreturn]] void fail(const std::string& what) {
  throw std::invalid_argument("MiqpProblem: " + what);
}

std::string dims(Eigen::Index r, Eigen::Index c) {
  return std::to_string(r) + "x" + std::to_string(c);
}

// Every entry finite, else throw naming the field and the first bad entry.
void require_finite(const Eigen::MatrixXd& m, const std::string& field) {
  for (Eigen::Index j = 0; j < m.cols(); ++j) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      if (!std::isfinite(m(i, j))) {
        std::ostringstream os;
        os << field << "(" << i << "," << j << ") = " << m(i, j) << " is not finite";
        fail(os.str());
      }
    }
  }
}

void require_finite(const Eigen::VectorXd& v, const std::string& field) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v(i))) {
      std::ostringstream os;
      os << field << "[" << i << "] = " << v(i) << " is not finite";
      fail(os.str());
    }
  }
}

void validate_rows(const LinearRows& rows, Eigen::Index n, const std::string& field) {
  if (rows.A.cols() != n && !(rows.A.rows() == 0 && rows.A.cols() == 0)) {
    fail(field + ".A is " + dims(rows.A.rows(), rows.A.cols()) + ", expected " + std::to_string(n) +
         " columns (size of f)");
  }
  if (rows.b.size() != rows.A.rows()) {
    fail(field + ".b has size " + std::to_string(rows.b.size()) + ", expected " +
         std::to_string(rows.A.rows()) + " (rows of " + field + ".A)");
  }
  require_finite(rows.A, field + ".A");
  require_finite(rows.b, field + ".b");
}

// What validate_rows checks, without making a message: the common case of a valid block
bool rows_valid(const LinearRows& rows, Eigen::Index n) {
  if (rows.A.cols() != n && !(rows.A.rows() == 0 && rows.A.cols() == 0)) return false;
  if (rows.b.size() != rows.A.rows()) return false;
  return rows.A.allFinite() && rows.b.allFinite();
}

double row_violation(const LinearRows& rows, const Eigen::VectorXd& z, Eigen::Index* worst_row) {
  double worst = 0.0;
  if (worst_row) *worst_row = -1;
  if (rows.A.rows() == 0) return 0.0;
  const Eigen::VectorXd r = rows.A * z - rows.b;
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    if (r(i) > worst || std::isnan(r(i))) {
      worst = std::isnan(r(i)) ? std::numeric_limits<double>::infinity() : r(i);
      if (worst_row) *worst_row = i;
    }
  }
  return worst;
}

}  // namespace

const char* to_string(MiqpStatus status) {
  switch (status) {
    case MiqpStatus::optimal:
      return "optimal";
    case MiqpStatus::node_limit:
      return "node_limit";
    case MiqpStatus::node_limit_no_feasible:
      return "node_limit_no_feasible";
    case MiqpStatus::infeasible:
      return "infeasible";
    case MiqpStatus::error:
      return "error";
  }
  return "unknown";
}

bool has_solution(MiqpStatus status) {
  return status == MiqpStatus::optimal || status == MiqpStatus::node_limit;
}

void validate(const MiqpProblem& p) {
  const Eigen::Index n = p.f.size();
  if (n == 0) fail("f has size 0: the problem needs at least one variable");
  if (p.H.rows() != n || p.H.cols() != n) {
    fail("H is " + dims(p.H.rows(), p.H.cols()) + ", expected " + dims(n, n) + " (size of f)");
  }
  require_finite(p.H, "H");
  require_finite(p.f, "f");
  if (!std::isfinite(p.constant))
    fail("constant = " + std::to_string(p.constant) + " is not finite");
  // symmetric up to rounding, relative to the largest entry
  const double scale = std::max(1.0, p.H.cwiseAbs().maxCoeff());
  const double asym = (p.H - p.H.transpose()).cwiseAbs().maxCoeff();
  if (asym > 1e-10 * scale) {
    Eigen::Index i = 0, j = 0;
    (p.H - p.H.transpose()).cwiseAbs().maxCoeff(&i, &j);
    std::ostringstream os;
    os << "H is not symmetric: H(" << i << "," << j << ") = " << p.H(i, j) << " but H(" << j << ","
       << i << ") = " << p.H(j, i);
    fail(os.str());
  }
  // positive semidefinite: the node QPs are convex only then (n ≤ ~100 here, so this is µs)
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(p.H, Eigen::EigenvaluesOnly);
  const double min_eig = eig.eigenvalues().minCoeff();
  if (min_eig < -1e-9 * scale) {
    std::ostringstream os;
    os << "H is not positive semidefinite: smallest eigenvalue " << min_eig;
    fail(os.str());
  }
  validate_rows(p.inequalities, n, "inequalities");
  validate_rows(p.equalities, n, "equalities");
  if (p.lb.size() != n)
    fail("lb has size " + std::to_string(p.lb.size()) + ", expected " + std::to_string(n));
  if (p.ub.size() != n)
    fail("ub has size " + std::to_string(p.ub.size()) + ", expected " + std::to_string(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    std::ostringstream os;
    if (std::isnan(p.lb(i)) || p.lb(i) == std::numeric_limits<double>::infinity()) {
      os << "lb[" << i << "] = " << p.lb(i) << " (must be finite or -inf)";
      fail(os.str());
    }
    if (std::isnan(p.ub(i)) || p.ub(i) == -std::numeric_limits<double>::infinity()) {
      os << "ub[" << i << "] = " << p.ub(i) << " (must be finite or +inf)";
      fail(os.str());
    }
    if (p.lb(i) > p.ub(i)) {
      os << "lb[" << i << "] = " << p.lb(i) << " > ub[" << i << "] = " << p.ub(i);
      fail(os.str());
    }
  }
  // the names are made only for a message: an MPC's problem has thousands of alternatives, and
  // making each one's name took a tenth of the solve (measured, docs/benchmarks.md)
  for (size_t d = 0; d < p.disjunctions.size(); ++d) {
    const Disjunction& dj = p.disjunctions[d];
    const auto name = [&]() {
      return "disjunctions[" + std::to_string(d) + "]" +
             (dj.label.empty() ? std::string() : " (" + dj.label + ")");
    };
    if (dj.alternatives.empty()) fail(name() + " has no alternatives (it could never hold)");
    for (size_t a = 0; a < dj.alternatives.size(); ++a) {
      const LinearRows& alt = dj.alternatives[a];
      const auto field = [&]() { return name() + ".alternatives[" + std::to_string(a) + "]"; };
      if (alt.A.rows() == 0) fail(field() + " has no rows");
      if (!rows_valid(alt, n)) validate_rows(alt, n, field());
    }
  }
}

void validate(const MiqpSettings& s) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("MiqpSettings: " + what); };
  if (s.node_limit <= 0) bad("node_limit = " + std::to_string(s.node_limit) + " must be > 0");
  if (!(s.relative_gap >= 0.0) || !std::isfinite(s.relative_gap)) {
    bad("relative_gap = " + std::to_string(s.relative_gap) + " must be finite and >= 0");
  }
  if (!(s.absolute_gap >= 0.0) || !std::isfinite(s.absolute_gap)) {
    bad("absolute_gap = " + std::to_string(s.absolute_gap) + " must be finite and >= 0");
  }
  if (!(s.feasibility_tol > 0.0) || !std::isfinite(s.feasibility_tol)) {
    bad("feasibility_tol = " + std::to_string(s.feasibility_tol) + " must be finite and > 0");
  }
}

void validate(const MiqpProblem& p, const std::vector<int>& warm) {
  validate(p);
  if (warm.empty()) return;
  if (warm.size() != p.disjunctions.size()) {
    throw std::invalid_argument("warm_start_choices has size " + std::to_string(warm.size()) +
                                ", expected 0 or " + std::to_string(p.disjunctions.size()) +
                                " (number of disjunctions)");
  }
  for (size_t d = 0; d < warm.size(); ++d) {
    const int k = static_cast<int>(p.disjunctions[d].alternatives.size());
    if (warm[d] < -1 || warm[d] >= k) {
      throw std::invalid_argument("warm_start_choices[" + std::to_string(d) +
                                  "] = " + std::to_string(warm[d]) + ", expected -1 or 0.." +
                                  std::to_string(k - 1));
    }
  }
}

double objective_value(const MiqpProblem& p, const Eigen::VectorXd& z) {
  return 0.5 * z.dot(p.H * z) + p.f.dot(z) + p.constant;
}

SolutionCheck check_solution(const MiqpProblem& p, const Eigen::VectorXd& z, double tol) {
  SolutionCheck c;
  const Eigen::Index n = p.f.size();
  if (z.size() != n) {
    c.worst_violation = std::numeric_limits<double>::infinity();
    c.worst_constraint =
        "z has size " + std::to_string(z.size()) + ", expected " + std::to_string(n);
    return c;
  }
  if (!z.allFinite()) {
    c.worst_violation = std::numeric_limits<double>::infinity();
    c.worst_constraint = "z has a non-finite entry";
    return c;
  }
  // the constraint's name is made only when it is the worst so far (the search checks every
  // incumbent, and an MPC's problem has hundreds of disjunctions)
  auto consider = [&](double v, const auto& what) {
    if (v > c.worst_violation) {
      c.worst_violation = v;
      c.worst_constraint = what();
      c.worst_inequality = -1;
    }
  };
  for (Eigen::Index i = 0; i < n; ++i) {
    consider(p.lb(i) - z(i), [&] { return "lb[" + std::to_string(i) + "]"; });
    consider(z(i) - p.ub(i), [&] { return "ub[" + std::to_string(i) + "]"; });
  }
  Eigen::Index row = -1;
  double v = row_violation(p.inequalities, z, &row);
  if (row >= 0 && v > c.worst_violation) {
    consider(v, [&] { return "inequalities row " + std::to_string(row); });
    c.worst_inequality = static_cast<int>(row);
  }
  if (p.equalities.A.rows() > 0) {
    const Eigen::VectorXd r = (p.equalities.A * z - p.equalities.b).cwiseAbs();
    Eigen::Index i = 0;
    const double worst = r.maxCoeff(&i);
    consider(worst, [&] { return "equalities row " + std::to_string(i); });
  }
  for (size_t d = 0; d < p.disjunctions.size(); ++d) {
    double best = std::numeric_limits<double>::infinity();
    // violations are ≥ 0: an alternative that holds ends the search
    for (const LinearRows& alt : p.disjunctions[d].alternatives) {
      best = std::min(best, row_violation(alt, z, nullptr));
      if (best <= 0.0) break;
    }
    consider(best, [&] {
      return "disjunction " + std::to_string(d) +
             (p.disjunctions[d].label.empty() ? "" : " (" + p.disjunctions[d].label + ")");
    });
  }
  c.feasible = c.worst_violation <= tol;
  return c;
}

}  // namespace skein::solver
