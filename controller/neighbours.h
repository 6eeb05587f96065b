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

}  // namespace skein::controller
