// H-representation polyhedra {x : A x <= b} and the LPs needed on them (Clp, kept private).
#pragma once

#include <Eigen/Dense>
#include <memory>

namespace skein::controller {

struct Polyhedron {
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
};

// A x <= b + tol for every row.
bool contains(const Polyhedron& P, const Eigen::VectorXd& x, double tol = 1e-9);

// {x + offset : x in P}.
Polyhedron translate(const Polyhedron& P, const Eigen::VectorXd& offset);

// Scales every row to unit 2-norm (zero rows are kept as they are).
Polyhedron normalize_rows(const Polyhedron& P);

enum class LpStatus { optimal, unbounded, infeasible, error };

struct SupportResult {
  LpStatus status = LpStatus::error;
  double value = 0.0;  // max c'x over P (valid when optimal)
  Eigen::VectorXd argmax;
};

// One LP: maximise c'x over P.
SupportResult support(const Polyhedron& P, const Eigen::VectorXd& c);

// Removes rows implied by the others (LP per row: max a_i'x subject to the remaining rows;
// redundant when <= b_i + tol). Duplicate (parallel, normalised) rows are removed first.
// Returns the reduced polyhedron; an empty set is returned unchanged.
Polyhedron remove_redundant_rows(const Polyhedron& P, double tol = 1e-9);

// True if P has no point (LP feasibility).
bool is_empty(const Polyhedron& P);

// A reusable LP over a growing polyhedron: rows can be appended, the objective changes per
// solve, and Clp warm-starts from the previous basis. Not thread-safe; one per thread.
class PolyhedronLp {
 public:
  explicit PolyhedronLp(const Polyhedron& P);
  ~PolyhedronLp();
  PolyhedronLp(PolyhedronLp&&) noexcept;
  PolyhedronLp& operator=(PolyhedronLp&&) noexcept;
  PolyhedronLp(const PolyhedronLp&) = delete;
  PolyhedronLp& operator=(const PolyhedronLp&) = delete;

  void add_rows(const Eigen::MatrixXd& A, const Eigen::VectorXd& b);
  // Changes the right-hand side of one row (+infinity drops it).
  void set_row_bound(int row, double b);
  SupportResult maximize(const Eigen::VectorXd& c);
  int rows() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skein::controller
