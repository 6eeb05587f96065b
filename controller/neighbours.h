// The neighbour graph (P4; controller.md §5): at each solve, vehicle i interacts with its
// `count` closest vehicles (∞-norm distance, ties by index) that are within d_com on every axis
// and visible (line of sight not blocked by an obstacle, via a callback so the controller stays
// free of FCL).
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <vector>

namespace skein::controller {

using VisibilityFn = std::function<bool(const Eigen::VectorXd&, const Eigen::VectorXd&)>;

// positions[j] for every vehicle (index = vehicle).
// An empty `visible` means everything is visible.
std::vector<int> closest_visible_neighbours(int vehicle,
                                            const std::vector<Eigen::VectorXd>& positions,
                                            double d_com_m, int count, const VisibilityFn& visible);

}  // namespace skein::controller
