// The dense node QP of the branch-and-bound: the Goldfarb–Idnani dual active-set method
// (Goldfarb & Idnani 1983, "A numerically stable dual method for solving strictly convex
// quadratic programs", Math. Programming 27) on Eigen, for the small strictly convex QPs of the
// MPC (6–60 variables):
//
//   minimise ½ z'Hz + f'z   s.t.  A_eq z = b_eq,  A_in z ≤ b_in,  lb ≤ z ≤ ub,
//                                 and the switched-on disjunction alternative rows.
//
// Why dual: the dual method starts at the unconstrained minimum −H⁻¹f and adds violated rows one
// at a time, every iterate being the optimum of the QP over its active rows (dual feasible). A
// branch-and-bound child only ADDS rows to its parent, so the parent's optimum is a dual-feasible
// start for the child: the child's solve continues from it (a warm start that Clp's primal
// simplex cannot use, docs/miqp.md). H is factored once per MIQP (Cholesky H = LL'); the method
// keeps J = L⁻ᵀQ and the upper triangular R of the QR factorisation of L⁻¹N (N = active rows'
// normals), updated by Givens rotations when a row enters or leaves (the paper's §4).
//
// Same row-switching interface as ClpNodeQp, so the branch-and-bound drives either. Not copyable;
// one per MIQP solve. Everything is allocated in the constructor: solve() does not allocate.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <vector>

#include "controller/solver/qp_node.h"

namespace skein::solver {

struct MiqpProblem;

class DenseNodeQp {
 public:
  // primal_tolerance: a row a'z ≤ b counts as satisfied if a'z − b ≤ primal_tolerance·(1 + |b|)
  // (the relative form keeps it meaningful for rows of any scale). max_iterations bounds the
  // active-set changes (adds + drops) of one solve; at the limit the solve returns failed.
  // All alternatives start switched off. A problem whose H is not numerically positive definite,
  // or with a non-finite entry anywhere (H, f, rows, ±inf is allowed in lb/ub only), makes every
  // solve() return failed (the branch-and-bound then uses Clp).
  DenseNodeQp(const MiqpProblem& problem, double primal_tolerance, int max_iterations = 0);
  DenseNodeQp(const DenseNodeQp&) = delete;
  DenseNodeQp& operator=(const DenseNodeQp&) = delete;

  // False when H is not strictly convex (numerically) or the data hold a NaN/inf; why() says why.
  bool usable() const { return usable_; }
  const char* why_unusable() const { return why_; }

  // Turn the rows of (d, a) on or off. Switching rows on keeps the current state dual feasible
  // (the next solve continues from it); switching off a row that is active discards the state.
  void set_alternative(int d, int a, bool on);

  // Solve the current node's QP: from the previous solve's optimum when that is still dual
  // feasible, else from `start_active` (active-set row ids from active_set() of an ancestor
  // node: rebuilt and used if its multipliers are still ≥ 0), else from the unconstrained
  // minimum. On optimal, z and objective (½z'Hz + f'z + constant, evaluated directly) are set.
  QpStatus solve(Eigen::VectorXd& z, double& objective,
                 const std::vector<int>* start_active = nullptr);

  // Forget the current state: the next solve starts cold (or from its start_active). For
  // benchmarks and tests that time or check cold solves.
  void discard_state() { state_valid_ = false; }

  // The row ids of the last optimal solve's active set (equalities included), for warm starts.
  void active_set(std::vector<int>& out) const;
  // Lagrange multipliers of the last optimal solve, per row id (0 for inactive rows), in the
  // convention H z + f + Σ λ_i a_i = 0, λ_i ≥ 0 for ≤ rows (bounds: the row ±e_j), free for
  // equalities. For the tests' KKT check.
  Eigen::VectorXd multipliers() const;
  // Row layout: ids [0, n_eq) equalities, then inequalities, then bounds (finite lb: −z_j ≤ −lb_j,
  // finite ub: z_j ≤ ub_j), then alternative rows in (d, a, row) order.
  int rows() const { return static_cast<int>(b_.size()); }
  const Eigen::RowVectorXd row(int id) const { return A_.row(id); }
  double rhs(int id) const { return b_(id); }

  int last_iterations() const { return iterations_; }
  bool last_was_warm() const { return last_warm_; }

 private:
  bool rebuild(const std::vector<int>* start);  // cold (equalities only) or from a row list
  // false: linearly dependent on the active rows. d_is_current: d_ = J'n for this row already
  bool add_to_qr(int id, bool d_is_current = false);
  void drop_from_qr(int k);  // remove active position k
  QpStatus iterate();

  int n_ = 0, n_eq_ = 0;
  double tol_ = 1e-9;
  int max_iterations_ = 0;
  bool usable_ = false;
  const char* why_ = "";
  double constant_ = 0.0;
  Eigen::MatrixXd H_;
  Eigen::VectorXd f_;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> A_;  // rows a_i (≤ form)
  Eigen::VectorXd b_;
  Eigen::VectorXd row_norm_;
  std::vector<char> on_;         // row switched on (fixed rows always on)
  std::vector<int> on_rows_;     // the rows switched on past the equalities, ascending
  std::vector<char> in_active_;  // row in the active set
  std::vector<std::vector<int>> alt_first_, alt_count_;
  Eigen::MatrixXd J0_;  // L⁻ᵀ
  Eigen::VectorXd z0_;  // −H⁻¹f
  // state: J, R (q×q upper part used), active row ids and multipliers (u ≥ 0 for inequalities,
  // in the ≥ form −a'z ≥ −b of GI), the point z
  Eigen::MatrixXd J_, R_;
  std::vector<int> active_;
  Eigen::VectorXd u_, z_;
  int q_ = 0;
  bool state_valid_ = false;
  // scratch
  Eigen::VectorXd d_, step_, r_, np_, y_;
  int iterations_ = 0;
  bool last_warm_ = false;
};

}  // namespace skein::solver
