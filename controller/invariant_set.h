// Maximal (robust) positively invariant sets: the terminal set X_I(K) of (11) (controller.md §4).
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "controller/polyhedron.h"
#include "controller/tightening.h"
#include "controller/vehicle_model.h"

namespace skein::controller {

enum class InvariantSetStatus { converged, iteration_limit, empty, lp_failure };

struct InvariantSetResult {
  Polyhedron set;
  int determinedness_index = -1;  // t*: O_inf = {x : H Phi^t x <= h_t, t = 0..t*}; -1 if not found
  bool converged = false;
  InvariantSetStatus status = InvariantSetStatus::iteration_limit;
  int lp_solves = 0;
};

struct InvariantSetSettings {
  int max_iterations = 200;
  double tolerance = 1e-9;  // redundancy tolerance on row values
  bool remove_redundant = true;
};

// Gilbert-Tan: the maximal positively invariant set of x+ = A_cl x inside {x : H x <= h}.
// Iteration t adds the rows H A_cl^{t} x <= h that are not redundant on the current set (LP
// each, Clp); it stops at the first t where all are redundant (t - 1 is the determinedness
// index). Throws std::invalid_argument for mismatched sizes or max_iterations < 1.
InvariantSetResult maximal_invariant_set(const Eigen::MatrixXd& A_cl, const Polyhedron& constraints,
                                         int max_iterations = 200);
InvariantSetResult maximal_invariant_set(const Eigen::MatrixXd& A_cl, const Polyhedron& constraints,
                                         const InvariantSetSettings& settings);

// Robust version with step-dependent margins: block t of rows is H Phi^t x <= h - m_{N+t}, where
// m_{N+t} = sum_{s < N+t} h_W(E_s' H_row'), E_s = Phi^s D. This set X_f satisfies
// Phi X_f (+) Phi^N D W within X_f and X_f within X (-) R_N, the conditions for recursive
// feasibility of the tightened MPC (Chisci et al. 2001, the paper's ref. [22]). Same stopping rule
// (the proof by induction is in docs/controller_math.md).
InvariantSetResult maximal_robust_invariant_set(const Eigen::MatrixXd& A_cl,
                                                const Polyhedron& constraints,
                                                const BoxDisturbance& W, int horizon,
                                                const InvariantSetSettings& settings = {});

// The terminal set (11) of one vehicle about its equilibrium (x_e, u_e) under the terminal law
// u = K (x - x_e) + u_e (19): stage rows become (Gx + Gu K) dx <= h - Gx x_e - Gu u_e, the set is
// computed in dx = x - x_e and shifted back to x. W empty (D with 0 columns) = nominal.
InvariantSetResult terminal_set(const LinearModel& model, const Eigen::MatrixXd& K,
                                const StageConstraints& constraints, const Eigen::VectorXd& x_e,
                                const Eigen::VectorXd& u_e, const BoxDisturbance& W, int horizon,
                                const InvariantSetSettings& settings = {});

}  // namespace skein::controller
