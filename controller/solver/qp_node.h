// What a node QP backend (ClpNodeQp, DenseNodeQp) reports for one solve.
#pragma once

namespace skein::solver {

// failed: the backend could not finish (Clp: its status; dense: H not strictly convex, bad data,
// iteration limit, numerical breakdown) — the branch-and-bound then tries the other backend.
enum class QpStatus { optimal, infeasible, unbounded, failed };

}  // namespace skein::solver
