// The node QP of the branch-and-bound: the fixed part (H, f, bounds, inequalities, equalities) is
// loaded into a Clp model once per MIQP solve; the disjunction alternatives' rows are switched on
// and off per node and each node's QP is that base model plus its switched-on rows.
// Backed by Clp's primal simplex with a quadratic objective (ClpSimplex + ClpQuadraticObjective);
// Clp stays private to the .cc (controller links it PRIVATE).
#pragma once

#include <Eigen/Dense>
#include <memory>

#include "controller/solver/qp_node.h"

namespace skein::solver {

struct MiqpProblem;

// Not copyable; one per solve (holds the Clp model).
class ClpNodeQp {
 public:
  // All alternatives start switched off. primal_tolerance is handed to Clp (absolute, unscaled:
  // scaling is off).
  ClpNodeQp(const MiqpProblem& problem, double primal_tolerance);
  ~ClpNodeQp();
  ClpNodeQp(const ClpNodeQp&) = delete;
  ClpNodeQp& operator=(const ClpNodeQp&) = delete;

  // Index of the first row of disjunction d, alternative a among all alternative rows.
  int alternative_row(int d, int a) const;
  // Turn the rows of (d, a) on (A z ≤ b enforced) or off (free rows). Cheap; no re-setup.
  void set_alternative(int d, int a, bool on);

  // Solve the current node's QP from the slack basis (Clp's warm basis was measured slower for
  // its quadratic primal, see docs/miqp.md). On optimal, z and objective (½z'Hz + f'z +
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

}  // namespace skein::solver
