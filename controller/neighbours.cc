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

namespace {

// a's points (grid instants 1..N) against b as a's MPC sees it, and a's box beyond its horizon
bool one_way_within_range(const Plan& a, const std::vector<double>& ma, const Plan& b,
                          const std::vector<double>& mb, double d_com_m) {
  std::vector<double> times;
  for (int64_t t : a.t_ticks) times.push_back(static_cast<double>(a.start_tick + t));
  const MpcNeighbour q = neighbour_from_plan(b, mb, times, true, false);
  const int d = a.dims();
  auto margin = [](const std::vector<double>& m, size_t s) {
    return m.empty() ? 0.0 : m[std::min(s, m.size() - 1)];
  };
  for (size_t s = 1; s < a.x.size() && s < q.p_m.size(); ++s) {
    const double gap = (a.x[s].head(d) - q.p_m[s]).cwiseAbs().maxCoeff();
    if (gap > d_com_m - margin(ma, s) - q.margin_m[s]) return false;
  }
  if (q.box_m >= 0.0 && (a.terminal_point_m - q.box_center_m).cwiseAbs().maxCoeff() >
                            d_com_m - a.hold_box_m - q.box_m)
    return false;
  for (size_t k = 0; k < q.after_p_m.size(); ++k)
    if ((a.terminal_point_m - q.after_p_m[k]).cwiseAbs().maxCoeff() >
        d_com_m - a.hold_box_m - q.after_margin_m[k])
      return false;
  return true;
}

}  // namespace

bool plans_within_range(const Plan& pi, const std::vector<double>& margins_i, const Plan& pj,
                        const std::vector<double>& margins_j, double d_com_m) {
  const int d = pi.dims();
  if (pi.empty() || pj.empty() || pj.dims() != d || pi.hold_box_m < 0.0 || pj.hold_box_m < 0.0 ||
      pi.terminal_point_m.size() != d || pj.terminal_point_m.size() != d)
    return false;
  return one_way_within_range(pi, margins_i, pj, margins_j, d_com_m) &&
         one_way_within_range(pj, margins_j, pi, margins_i, d_com_m);
}

}  // namespace skein::controller
