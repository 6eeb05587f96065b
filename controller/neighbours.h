// The neighbour graph (P4; controller.md §5): at each solve, vehicle i interacts with its
// `count` closest vehicles (∞-norm distance, ties by index) that are within d_com on every axis
// and visible (line of sight not blocked by an obstacle, via a callback so the controller stays
// free of FCL).
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <vector>

#include "controller/mpc.h"
#include "controller/plan.h"

namespace skein::controller {

using VisibilityFn = std::function<bool(const Eigen::VectorXd&, const Eigen::VectorXd&)>;

// positions[j] for every vehicle (index = vehicle).
// An empty `visible` means everything is visible.
std::vector<int> closest_visible_neighbours(int vehicle,
                                            const std::vector<Eigen::VectorXd>& positions,
                                            double d_com_m, int count, const VisibilityFn& visible);

// Neighbour j as vehicle i's MPC sees it (the controller's make_input and the recursive-
// feasibility test use this one function): j's plan sampled at i's grid times `own_times`
// (absolute ticks, N+1) with j's robust margin there (`margins_j` per grid point of j's plan, empty
// = nominal: rounded up to j's next grid point); beyond j's horizon, when j promised a hover box,
// its box centre with margin b_j (robust_design.md §1.5). With `own_hover` the box itself and j's
// plan points after i's horizon (i sits in its box while j still flies them); with `inter_sample`
// the union-grid samples (plan.h union_samples). `avoid` is true, `connect` false: the caller
// decides connectivity.
MpcNeighbour neighbour_from_plan(const Plan& pj, const std::vector<double>& margins_j,
                                 const std::vector<double>& own_times, bool own_hover,
                                 bool inter_sample);

// Whether two broadcast plans keep within d_com of each other (∞-norm per axis) at every grid
// instant of either, each tightened by both robust margins, and beyond the horizons by the hover
// boxes (a box centre with margin b against the other's points and box). This is the condition
// under which connectivity between the pair can be switched on without making either vehicle's
// next problem infeasible: both shifted candidates then satisfy the pair's rows (robust_design.md
// A7). Plans without a hover box: false (nothing is promised beyond the horizon).
bool plans_within_range(const Plan& pi, const std::vector<double>& margins_i, const Plan& pj,
                        const std::vector<double>& margins_j, double d_com_m);

// The pair conditions of the commit protocol (docs/robust_design.md §8.2), one construction for
// the check between two fixed plans (plans_clear, plans_in_range_from) and for the MPC's rows of
// a plan being solved (mpc_rows_commit.cc), so that a plan solved against another passes its check
// and the check's verdict is the rows' verdict. "Own" is a grid (absolute ticks, N+1, its margins,
// its hover box b); the other a plan. On the union of both grids from `from_tick` on, and one
// instant after both horizons, each side is in a state: inside its horizon position and margin
// linear between its grid points (A11), at and beyond its horizon's end in its box (centre, b) — at
// the end instant in both. An edge joins two states that follow each other; on every edge one
// axis-side s (p_a − q_a) ≥ d_safe + m_own + m_other must hold at both ends (each end with its own
// margins: all four are linear along the edge, so the side holds along it). A plan nested in
// another's tube (the shifted candidate in its committed plan, §8.5) keeps every edge's side.
struct OwnGrid {
  std::vector<double> times;    // absolute ticks of the own grid points (N+1)
  std::vector<double> margins;  // ∞ margin per grid point (empty: zeros)
  double box_m = -1.0;          // b (< 0: no box: no edges)
};
struct PairEnd {
  double tick = 0.0;
  int own_k = -1;  // own state: grid interval k with weight own_w, or (own_box) its box
  double own_w = 0.0;
  bool own_box = false;
  double own_m = 0.0;
  Eigen::VectorXd q;  // the other's position (its box centre in its box state)
  double q_m = 0.0;
};
struct PairEdge {
  PairEnd a, b;
};
std::vector<PairEdge> pair_edges(const OwnGrid& own, const Plan& q,
                                 const std::vector<double>& margins_q, double from_tick);

// Clear(P, Q) of docs/robust_design.md §8.2: whether two fixed plans keep d_safe from each other
// from absolute tick `from_tick` on, for ever: every pair edge (above, P as own) keeps its side;
// after both horizons that is ‖c_p − c_q‖∞ ≥ d_safe + b_p + b_q. Symmetric in the two plans (the
// edges at an instant where both switch to their boxes form a lattice); a plan the MPC solved
// against Q with the commit rows passes it (to 1e-6). Plans without a hover box: false.
bool plans_clear(const Plan& p, const std::vector<double>& margins_p, const Plan& q,
                 const std::vector<double>& margins_q, double d_safe_m, int64_t from_tick);
// The axis box enclosing a fixed plan from absolute tick `from_tick` on, for ever: every state of
// plans_clear's construction (positions linear between grid points, each with its margin, the
// hover box beyond the horizon) lies inside [lo, hi]. The commit protocol's relevance test with
// the own plan known (docs/robust_design.md §8.3). False (lo, hi untouched) without a box.
bool plan_bounds_from(const Plan& p, const std::vector<double>& margins, int64_t from_tick,
                      Eigen::VectorXd* lo, Eigen::VectorXd* hi);
// The connectivity counterpart, for the commit protocol's check of an engaged pair: at the same
// instants as plans_clear (both plans linear between grid points, boxes beyond their horizons),
// |p_a − q_a| ≤ d_com − m_p − m_q on every axis. Plans without a hover box: false.
bool plans_in_range_from(const Plan& p, const std::vector<double>& margins_p, const Plan& q,
                         const std::vector<double>& margins_q, double d_com_m, int64_t from_tick);

}  // namespace skein::controller
