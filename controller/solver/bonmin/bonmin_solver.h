// The Bonmin MIQP backend: the same disjunctions in big-M form, solved by Bonmin (B-OA by default:
// outer approximation with Cbc masters and Ipopt NLPs). A reference for tests and benchmarks only:
// ~100 ms per solve at MPC size, against well under a millisecond for the branch-and-bound.
//
// Big-M form: one binary δ_da per alternative a of disjunction d, Σ_a δ_da ≥ 1, and each row
// a'z ≤ b of alternative a becomes a'z + M δ_da ≤ b + M with M = max_{lb≤z≤ub} a'z − b (so the
// row is exact for δ = 1 and vacuous for δ = 0). M must be finite: every variable with a nonzero
// coefficient in a disjunction row needs finite lb and ub, else solve() returns status error.
//
// Thread safety: Bonmin 1.8 (through Ipopt's MUMPS) crashes when two solves run at once in one
// process, so every solve of every BonminSolver object takes one process-wide mutex: parallel
// callers are serialised, never run concurrently. The warm start is ignored. Bonmin's and Ipopt's
// printing is switched off by options, and no options file (bonmin.opt) is read.
#pragma once

#include <memory>
#include <string>

#include "controller/solver/miqp.h"

namespace skein::solver {

struct BonminOptions {
  // "B-OA" (default), "B-BB" (NLP branch-and-bound: correct but ~4 s on some instances),
  // "B-QG", "B-Hyb" (both aborted on a Cbc assertion, CbcBranchDynamic.cpp:541, within 60
  // campaign instances here: not usable)
  std::string algorithm = "B-OA";
  double integer_tolerance = 1e-9;  // on the binaries; with big-M the row error is ≤ this · M
  double ipopt_tol = 1e-10;         // Ipopt's convergence tolerance for the continuous NLPs
};

// True when Skein was built with Bonmin (it is optional: tests and benchmarks that compare against
// it skip themselves without it). Without it, make_bonmin_solver() returns a solver whose every
// solve reports status error with the message "built without Bonmin".
bool bonmin_available();

std::unique_ptr<MiqpSolver> make_bonmin_solver(const BonminOptions& options = {});

}  // namespace skein::solver
