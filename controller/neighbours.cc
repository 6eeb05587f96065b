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

MpcNeighbour neighbour_from_plan(const Plan& pj, const std::vector<double>& margins_j,
                                 const std::vector<double>& own_times, bool own_hover,
                                 bool inter_sample) {
  MpcNeighbour n;
  n.vehicle = pj.vehicle;
  const int d = pj.dims();
  const bool j_box = pj.hold_box_m >= 0.0 && pj.terminal_point_m.size() == d;
  for (double tk : own_times) {
    if (j_box && tk > static_cast<double>(pj.end_tick()) + 1e-9) {
      // beyond j's horizon j is somewhere in its hover box
      n.p_m.push_back(pj.terminal_point_m);
      n.margin_m.push_back(pj.hold_box_m);
      continue;
    }
    n.p_m.push_back(sample_position(pj, tk));
    // j's actual position lies within its plan ± R_s, s = the j-steps elapsed since its plan began
    double m = 0.0;
    if (!margins_j.empty()) {
      const double rel = tk - static_cast<double>(pj.start_tick);
      size_t s = 0;
      while (s + 1 < pj.t_ticks.size() && static_cast<double>(pj.t_ticks[s]) < rel - 1e-9) ++s;
      m = margins_j[std::min(s, margins_j.size() - 1)];
    }
    n.margin_m.push_back(m);
  }
  if (j_box && own_hover) {
    n.box_center_m = pj.terminal_point_m;
    n.box_m = pj.hold_box_m;
    for (size_t s = 0; s < pj.t_ticks.size(); ++s) {
      const double tk = static_cast<double>(pj.start_tick + pj.t_ticks[s]);
      if (tk <= own_times.back() + 1e-9) continue;
      n.after_p_m.push_back(pj.x[s].head(d));
      n.after_margin_m.push_back(margins_j.empty() ? 0.0
                                                   : margins_j[std::min(s, margins_j.size() - 1)]);
    }
  }
  if (inter_sample) n.union_samples = union_samples(pj, own_times, margins_j);
  n.avoid = true;
  n.connect = false;
  return n;
}

}  // namespace skein::controller
