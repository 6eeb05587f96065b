// Mixed-integer QP with disjunctive constraints: the problem, the settings, the result and the
// solver interface (controller.md §7). Generic on purpose: nothing here knows about MPC.
//
//   minimise    ½ z'Hz + f'z + constant
//   subject to  A_in z ≤ b_in,  A_eq z = b_eq,  lb ≤ z ≤ ub,
//               for every disjunction d: at least one alternative a of d has A_da z ≤ b_da.
//
// An alternative is a small block of rows (usually one: an obstacle face a'p_t ≥ b + r_v written as
// −a'p_t ≤ −b − r_v (25), or one axis-side of the ∞-norm avoidance (13)/(28); two for the
// inter-sample option: p_t and p_{t+1} on the same face).
//
// Shape of the API follows OSQP/Drake: the problem is plain data, the settings have defaults, the
// solver has `available()` and `solve(problem, settings, warm_start) → result`.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/stop.h"

namespace skein::solver {

// A block of linear inequalities A z ≤ b (or equalities A z = b where the field says so).
// A has as many columns as z; zero rows is an empty block.
struct LinearRows {
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
};

// At least one of `alternatives` must hold. An empty list is invalid (it could never hold).
struct Disjunction {
  std::vector<LinearRows> alternatives;
  std::string label;  // for messages and logs only, e.g. "obstacle 2 at t=1", "neighbour 3 at t=2"
};

struct MiqpProblem {
  Eigen::MatrixXd H;        // n×n, symmetric positive semidefinite (usually definite)
  Eigen::VectorXd f;        // n
  double constant = 0.0;    // added to the reported objective only
  LinearRows inequalities;  // A_in z ≤ b_in (may have 0 rows)
  LinearRows equalities;    // A_eq z = b_eq (may have 0 rows)
  Eigen::VectorXd lb, ub;   // n each; ±infinity allowed; lb ≤ ub. The Bonmin backend needs
                            // them finite wherever a disjunction row has a nonzero coefficient
                            // (its big-M comes from them).
  std::vector<Disjunction> disjunctions;
};

enum class MiqpSearch {
  best_bound,                   // always expand the open node with the lowest bound
  depth_first_then_best_bound,  // until an incumbent exists dive (cheapest / preferred child
                                // first, restarting from the best-bound node when a dive dies),
                                // then best bound
};

// Which QP solves the nodes of the branch-and-bound (docs/miqp.md, docs/benchmarks/solver.md).
enum class NodeQpBackend {
  clp,    // Clp's quadratic primal simplex, from the slack basis at every node
  dense,  // own Goldfarb–Idnani dual active set (qp_dense.h), warm from the parent's active set;
          // a node it cannot finish (status failed) is re-solved by Clp and counted
};

struct MiqpSettings {
  int64_t node_limit = 10000;  // nodes (QP relaxations) the search may open; > 0. Deterministic,
                               // never a wall-clock limit.
  double relative_gap = 1e-9;  // stop when incumbent − bound ≤ max(absolute_gap,
  double absolute_gap = 1e-9;  //   relative_gap·|incumbent|); both ≥ 0
  double feasibility_tol =
      1e-7;  // a row a'z ≤ b counts as satisfied if a'z − b ≤ feasibility_tol; > 0
  MiqpSearch search = MiqpSearch::depth_first_then_best_bound;
  NodeQpBackend node_qp = NodeQpBackend::clp;  // Bonmin ignores it
  // A stop request (core/stop.h; SIGINT/SIGTERM, --max-wall-s) ends the search as the node limit
  // does (node_limit / node_limit_no_feasible, the message says "stopped"), so a run ends within
  // one node QP of the request; the branch-and-bound polls it at every node, Bonmin ignores it.
  // An uninterrupted search never looks at anything but the nodes: still deterministic.
  StopToken stop;
};

enum class MiqpStatus {
  optimal,                 // proven optimal within the gaps
  node_limit,              // node limit reached; z is the best feasible point found
  node_limit_no_feasible,  // node limit reached before any feasible point was found; z is zero
  infeasible,              // proven infeasible
  error,                   // the backend failed (see message); z is zero
};

const char* to_string(MiqpStatus status);

// True for the two statuses that carry a feasible z (optimal, node_limit).
bool has_solution(MiqpStatus status);

struct MiqpResult {
  MiqpStatus status = MiqpStatus::error;
  Eigen::VectorXd z;        // size n always, never NaN; zero when !has_solution(status)
  double objective = 0.0;   // ½ z'Hz + f'z + constant at z (+inf when no solution)
  double best_bound = 0.0;  // proven lower bound on the optimum (+inf if infeasible)
  std::vector<int> chosen;  // per disjunction: the alternative that holds at z (the one the
                            // search fixed, else the least violated one); −1 when no solution.
                            // Shift these by one step for the next warm start.
  int64_t nodes = 0;        // nodes evaluated, each one QP (incl. a best-bound warm leaf);
                            // this is what node_limit bounds. Bonmin: its own node count
  int64_t qp_solves = 0;    // QPs solved (= nodes for the branch-and-bound; Bonmin: 0)
  int64_t node_qp_fallbacks = 0;  // node_qp = dense: nodes the dense QP could not finish, re-solved
                                  // by Clp (also counted in nodes/qp_solves once)
  double solve_time_s = 0.0;      // wall clock, for logs only: nothing may depend on it
  std::string message;            // human-readable detail (empty when optimal)
};

// Solver interface. `solve` validates the problem and settings first (std::invalid_argument on bad
// data: a programming error, not a runtime condition); after validation nothing throws, every
// failure is a status. `warm_start_choices` is empty or has one entry per disjunction: the
// preferred alternative, or −1 for none (e.g. the previous plan's `chosen` shifted by one step);
// the branch-and-bound tries that leaf first to seed its incumbent. Out-of-range entries throw.
// A solver object holds no per-problem state between calls; it is not safe to call one object
// from two threads at once (make one per thread; the Bonmin backend serialises internally).
// The backends keep this contract in one place: they derive from MiqpBackend (miqp_backend.h).
class MiqpSolver {
 public:
  virtual ~MiqpSolver() = default;
  virtual std::string name() const = 0;
  virtual bool available() const = 0;
  virtual MiqpResult solve(const MiqpProblem& problem, const MiqpSettings& settings,
                           const std::vector<int>& warm_start_choices) = 0;
  MiqpResult solve(const MiqpProblem& problem, const MiqpSettings& settings = {}) {
    return solve(problem, settings, {});
  }
};

// The branch-and-bound over disjunctions with library node QPs (miqp_bnb.cc).
std::unique_ptr<MiqpSolver> make_branch_and_bound_solver();

// Throw std::invalid_argument naming the field, the dimension and the value if the data are bad:
// wrong sizes, NaN (or ±inf outside lb/ub), H not symmetric or not PSD, lb > ub, empty disjunction.
void validate(const MiqpProblem& problem);
void validate(const MiqpSettings& settings);
// Also checks warm_start_choices against the problem (size 0 or #disjunctions, entries in [−1, k)).
void validate(const MiqpProblem& problem, const std::vector<int>& warm_start_choices);

// ½ z'Hz + f'z + constant.
double objective_value(const MiqpProblem& problem, const Eigen::VectorXd& z);

// Independent feasibility check of a point. A disjunction's violation is the minimum over its
// alternatives of that alternative's worst row violation. All violations are max(0, lhs − rhs).
struct SolutionCheck {
  double worst_violation =
      0.0;  // over all rows, bounds, equalities (|A_eq z − b_eq|), disjunctions
  std::string
      worst_constraint;   // e.g. "inequalities row 4", "ub[2]", "disjunction 3 (obstacle 1 t=2)"
  bool feasible = false;  // worst_violation ≤ tol and z has the right size and no NaN
  int worst_inequality = -1;  // the inequality row when that is the worst constraint, else −1
};
SolutionCheck check_solution(const MiqpProblem& problem, const Eigen::VectorXd& z, double tol);

}  // namespace skein::solver
