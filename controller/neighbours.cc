#include "controller/neighbours.h"

#include <algorithm>
#include <utility>

namespace skein::controller {

std::vector<int> closest_visible_neighbours(int vehicle,
                                            const std::vector<Eigen::VectorXd>& positions,
                                            double d_com_m, int count,
                                            const VisibilityFn& visible) {
  std::vector<std::pair<double, int>> cand;
  const Eigen::VectorXd& pi = positions[static_cast<size_t>(vehicle)];
  for (size_t j = 0; j < positions.size(); ++j) {
    if (static_cast<int>(j) == vehicle) continue;
    const double dist = (positions[j] - pi).cwiseAbs().maxCoeff();
    if (!(dist <= d_com_m)) continue;  // also drops NaN
    cand.emplace_back(dist, static_cast<int>(j));
  }
  std::sort(cand.begin(), cand.end());
  std::vector<int> out;
  for (const auto& [dist, j] : cand) {
    if (static_cast<int>(out.size()) >= count) break;
    if (visible && !visible(pi, positions[static_cast<size_t>(j)])) continue;
    out.push_back(j);
  }
  return out;
}

}  // namespace skein::controller
