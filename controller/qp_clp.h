// The node QP of the branch-and-bound: one convex QP whose rows are built once per MIQP solve and
// whose "switchable" rows (the disjunction alternatives) are turned on and off per node.
// Backed by Clp's primal simplex with a quadratic objective (ClpSimplex + ClpQuadraticObjective);
// Clp stays private to the .cc (controller links it PRIVATE).
#pragma once

#include <Eigen/Dense>

#include <memory>

namespace skein::controller {

struct MiqpProblem;

enum class QpStatus { optimal, infeasible, unbounded, failed };

// Not copyable; one per solve (holds the Clp model).
class ClpNodeQp {
 public:
  // Rows: inequalities, equalities, then every row of every alternative in order (switched off).
  // primal_tolerance is handed to Clp (absolute, unscaled: scaling is off).
  ClpNodeQp(const MiqpProblem& problem, double primal_tolerance);
  ~ClpNodeQp();
  ClpNodeQp(const ClpNodeQp&) = delete;
  ClpNodeQp& operator=(const ClpNodeQp&) = delete;

  // Index of the first model row of disjunction d, alternative a (rows are contiguous).
  int alternative_row(int d, int a) const;
  // Turn the rows of (d, a) on (A z ≤ b enforced) or off (free rows). Cheap; no re-setup.
  void set_alternative(int d, int a, bool on);

  // Solve the current QP from scratch (all-slack basis: measured faster than Clp's warm basis
  // for its quadratic primal, see docs/miqp.md). On optimal, z and objective (½z'Hz + f'z +
  // constant, evaluated by us, not by Clp) are set.
  QpStatus solve(Eigen::VectorXd& z, double& objective);
  int last_iterations() const;
  // Clp's status and secondary status of the last solve, for messages.
  int last_clp_status() const;
  int last_clp_secondary_status() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skein::controller
