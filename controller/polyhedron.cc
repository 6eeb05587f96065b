#include "controller/polyhedron.h"

#include <cmath>
#include <coin/ClpSimplex.hpp>
#include <coin/CoinPackedMatrix.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace skein::controller {
namespace {

void check_shape(const Polyhedron& P) {
  if (P.A.rows() != P.b.size()) {
    std::ostringstream os;
    os << "Polyhedron.b.size() = " << P.b.size() << ": must equal A.rows() = " << P.A.rows();
    throw std::invalid_argument(os.str());
  }
}

// Row-major triplets of a dense block, skipping exact zeros.
void append_rows(ClpSimplex& lp, const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  const int rows = static_cast<int>(A.rows());
  if (rows == 0) return;
  std::vector<CoinBigIndex> starts{0};
  std::vector<int> cols;
  std::vector<double> vals;
  std::vector<double> lo(rows, -COIN_DBL_MAX), hi(rows);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < A.cols(); ++c)
      if (A(r, c) != 0.0) {
        cols.push_back(c);
        vals.push_back(A(r, c));
      }
    starts.push_back(static_cast<CoinBigIndex>(cols.size()));
    hi[r] = std::isfinite(b(r)) ? b(r) : COIN_DBL_MAX;
  }
  lp.addRows(rows, lo.data(), hi.data(), starts.data(), cols.data(), vals.data());
}

}  // namespace

struct PolyhedronLp::Impl {
  ClpSimplex lp;
  int n = 0;
  bool solved_once = false;
};

PolyhedronLp::PolyhedronLp(const Polyhedron& P) : impl_(std::make_unique<Impl>()) {
  check_shape(P);
  impl_->n = static_cast<int>(P.A.cols());
  ClpSimplex& lp = impl_->lp;
  lp.setLogLevel(0);
  lp.resize(0, impl_->n);
  for (int c = 0; c < impl_->n; ++c) {
    lp.setColumnLower(c, -COIN_DBL_MAX);
    lp.setColumnUpper(c, COIN_DBL_MAX);
  }
  lp.setOptimizationDirection(-1.0);  // maximise
  append_rows(lp, P.A, P.b);
}

PolyhedronLp::~PolyhedronLp() = default;
PolyhedronLp::PolyhedronLp(PolyhedronLp&&) noexcept = default;
PolyhedronLp& PolyhedronLp::operator=(PolyhedronLp&&) noexcept = default;

void PolyhedronLp::add_rows(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  if (A.cols() != impl_->n || A.rows() != b.size()) {
    std::ostringstream os;
    os << "PolyhedronLp::add_rows: A is " << A.rows() << "x" << A.cols() << ", b has " << b.size()
       << ", expected " << impl_->n << " columns";
    throw std::invalid_argument(os.str());
  }
  append_rows(impl_->lp, A, b);
}

void PolyhedronLp::set_row_bound(int row, double b) {
  impl_->lp.setRowUpper(row, std::isfinite(b) ? b : COIN_DBL_MAX);
}

int PolyhedronLp::rows() const { return impl_->lp.numberRows(); }

SupportResult PolyhedronLp::maximize(const Eigen::VectorXd& c) {
  SupportResult res;
  ClpSimplex& lp = impl_->lp;
  if (c.size() != impl_->n) {
    std::ostringstream os;
    os << "PolyhedronLp::maximize: c.size() = " << c.size() << ", expected " << impl_->n;
    throw std::invalid_argument(os.str());
  }
  for (int j = 0; j < impl_->n; ++j) lp.setObjectiveCoefficient(j, c(j));
  // warm start: Clp keeps the previous basis, which stays primal feasible when only the
  // objective changed (and is repaired by its phase 1 after rows were added)
  lp.primal();
  impl_->solved_once = true;
  switch (lp.status()) {
    case 0:
      res.status = LpStatus::optimal;
      break;
    case 1:
      res.status = LpStatus::infeasible;
      return res;
    case 2:
      res.status = LpStatus::unbounded;
      return res;
    default:
      res.status = LpStatus::error;
      return res;
  }
  const double* x = lp.primalColumnSolution();
  res.argmax = Eigen::Map<const Eigen::VectorXd>(x, impl_->n);
  res.value = c.dot(res.argmax);
  return res;
}

bool contains(const Polyhedron& P, const Eigen::VectorXd& x, double tol) {
  check_shape(P);
  if (P.A.rows() == 0) return true;
  return ((P.A * x - P.b).array() <= tol).all();
}

Polyhedron translate(const Polyhedron& P, const Eigen::VectorXd& offset) {
  check_shape(P);
  return {P.A, P.b + P.A * offset};
}

Polyhedron normalize_rows(const Polyhedron& P) {
  check_shape(P);
  Polyhedron out = P;
  for (int r = 0; r < P.A.rows(); ++r) {
    const double s = P.A.row(r).norm();
    if (s > 0.0) {
      out.A.row(r) /= s;
      out.b(r) /= s;
    }
  }
  return out;
}

SupportResult support(const Polyhedron& P, const Eigen::VectorXd& c) {
  PolyhedronLp lp(P);
  return lp.maximize(c);
}

bool is_empty(const Polyhedron& P) {
  if (P.A.rows() == 0) return false;
  PolyhedronLp lp(P);
  return lp.maximize(Eigen::VectorXd::Zero(P.A.cols())).status == LpStatus::infeasible;
}

Polyhedron remove_redundant_rows(const Polyhedron& P, double tol) {
  check_shape(P);
  const Polyhedron N = normalize_rows(P);
  const int rows = static_cast<int>(N.A.rows());
  // duplicates: the same normalised direction keeps only its tightest bound
  std::vector<bool> keep(rows, true);
  for (int i = 0; i < rows; ++i) {
    if (!keep[i]) continue;
    if (N.A.row(i).norm() == 0.0) {
      if (N.b(i) >= -tol) keep[i] = false;  // 0 <= b: always true
      continue;
    }
    for (int j = i + 1; j < rows; ++j) {
      if (!keep[j]) continue;
      if ((N.A.row(i) - N.A.row(j)).cwiseAbs().maxCoeff() <= 1e-12) {
        if (N.b(j) < N.b(i)) {
          keep[i] = false;
          break;
        }
        keep[j] = false;
      }
    }
  }
  std::vector<int> idx;
  for (int i = 0; i < rows; ++i)
    if (keep[i]) idx.push_back(i);
  Polyhedron Q;
  Q.A.resize(static_cast<int>(idx.size()), N.A.cols());
  Q.b.resize(static_cast<int>(idx.size()));
  for (size_t k = 0; k < idx.size(); ++k) {
    Q.A.row(k) = N.A.row(idx[k]);
    Q.b(k) = N.b(idx[k]);
  }
  if (Q.A.rows() == 0) return Q;
  PolyhedronLp lp(Q);
  if (lp.maximize(Eigen::VectorXd::Zero(Q.A.cols())).status == LpStatus::infeasible) return P;
  // row i is redundant if maximising its normal with row i relaxed still stays within b_i
  std::vector<bool> redundant(Q.A.rows(), false);
  for (int i = 0; i < Q.A.rows(); ++i) {
    lp.set_row_bound(i, Q.b(i) + 1.0 + std::abs(Q.b(i)));
    const SupportResult s = lp.maximize(Q.A.row(i).transpose());
    if (s.status == LpStatus::optimal && s.value <= Q.b(i) + tol) {
      redundant[i] = true;
      lp.set_row_bound(i, INFINITY);
    } else {
      lp.set_row_bound(i, Q.b(i));
    }
  }
  Polyhedron out;
  int kept = 0;
  for (int i = 0; i < Q.A.rows(); ++i) kept += redundant[i] ? 0 : 1;
  out.A.resize(kept, Q.A.cols());
  out.b.resize(kept);
  for (int i = 0, k = 0; i < Q.A.rows(); ++i)
    if (!redundant[i]) {
      out.A.row(k) = Q.A.row(i);
      out.b(k++) = Q.b(i);
    }
  return out;
}

}  // namespace skein::controller
