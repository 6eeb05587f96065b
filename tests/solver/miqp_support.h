// Random MPC-like MIQP instances and a brute-force reference, shared by the MIQP tests and the
// benchmark. The instances are generated here, independently of the controller's MPC code:
// a condensed horizon of the position-command model ṗ = v, v̇ = k_p(u − p) − k_d v (exact ZOH),
// decision U = (u_0 … u_{N−1}) ∈ R^{dN}, cost Σ‖p_t − target‖² + 0.1‖u_t − target‖² + 10‖p_N −
// target‖² + ‖v_N‖², box bounds on U, rows on |v_t| and on the commanded acceleration, polytope
// obstacles (boxes, optionally rotated in 2D) as face disjunctions (25) on p_1..p_N, neighbours as
// ∞-norm disjunctions (13) (one alternative per axis and sign), optionally the inter-sample form
// (p_t and p_{t+1} on the same face, two rows per alternative).
#pragma once

#include <cstdint>
#include <random>

#include "controller/solver/miqp.h"

namespace skein::solver::testing {

struct InstanceOptions {
  int dim = 2;                    // 2 (planar cases) or 3
  int horizon = 3;                // N
  int obstacles = 2;              // boxes placed between the start and the target
  int neighbours = 2;             // vehicles with a predicted straight-line plan near the path
  bool inter_sample = false;      // obstacle alternatives with 2 rows (p_t, p_{t+1} on one face)
  bool force_infeasible = false;  // a neighbour parked on the start, acceleration nearly zero
  double step_s = 0.3;            // prediction step Δ (paper: 0.3 s for σ = (1,2,3))
};

MiqpProblem make_mpc_instance(std::mt19937_64& rng, const InstanceOptions& options);

// Instance `index` of the standard campaign: options drawn from rng (2D/3D, 1–3 obstacles, 1–2
// neighbours, some inter-sample, ~8% deliberately infeasible).
MiqpProblem campaign_instance(std::mt19937_64& rng, InstanceOptions* used = nullptr);

struct BruteForce {
  bool feasible = false;
  double objective = 0.0;
  Eigen::VectorXd z;
  int64_t combinations = 0;
};
// Every combination of alternatives, each a plain QP (the combination's rows appended to the
// inequalities) solved by the branch-and-bound solver with no disjunctions and Clp node QPs
// (explicitly, whatever the default) — i.e. one Clp QP.
BruteForce brute_force(const MiqpProblem& problem);

// Number of alternative combinations (product of alternative counts), saturating at 2^62.
int64_t combinations(const MiqpProblem& problem);

}  // namespace skein::solver::testing
