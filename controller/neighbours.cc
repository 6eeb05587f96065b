#include "controller/neighbours.h"

#include <algorithm>
#include <cmath>
#include <limits>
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

namespace {

// A plan's region at absolute tick `tk` for the pair edges: its position and its ∞ margin, both
// linear between its grid points (A11), and beyond its horizon its hover box (centre, b).
struct RegionAt {
  Eigen::VectorXd p;
  double m = 0.0;
};
RegionAt region_at(const Plan& plan, const std::vector<double>& margins, double tk) {
  if (tk > static_cast<double>(plan.end_tick()) + 1e-9)
    return {plan.terminal_point_m, plan.hold_box_m};
  RegionAt r{sample_position(plan, tk), 0.0};
  if (margins.empty() || plan.t_ticks.empty()) return r;
  auto at = [&](size_t s) { return margins[std::min(s, margins.size() - 1)]; };
  const double rel = tk - static_cast<double>(plan.start_tick);
  size_t k = 0;
  while (k + 2 < plan.t_ticks.size() && static_cast<double>(plan.t_ticks[k + 1]) <= rel) ++k;
  const double t0 = static_cast<double>(plan.t_ticks[k]);
  const double t1 = static_cast<double>(plan.t_ticks[std::min(k + 1, plan.t_ticks.size() - 1)]);
  const double w = t1 > t0 ? std::clamp((rel - t0) / (t1 - t0), 0.0, 1.0) : 0.0;
  r.m = (1.0 - w) * at(k) + w * at(k + 1);
  return r;
}

// a plan solved against another keeps the MIQP's rows to the solver's feasibility tolerance
// (1e-7 by default); its check must not refuse it for that
constexpr double kClearTol = 1e-6;

bool boxed(const Plan& a, int d) {
  return !a.empty() && a.dims() == d && a.hold_box_m >= 0.0 && a.terminal_point_m.size() == d;
}

}  // namespace

std::vector<PairEdge> pair_edges(const OwnGrid& own, const Plan& q,
                                 const std::vector<double>& margins_q, double from_tick) {
  std::vector<PairEdge> edges;
  const int d = q.dims();
  const bool q_box = q.hold_box_m >= 0.0 && q.terminal_point_m.size() == d;
  if (own.times.size() < 2 || q.empty() || !q_box || own.box_m < 0.0) return edges;
  const double own_end = own.times.back(), q_end = static_cast<double>(q.end_tick());
  const double from = std::max(from_tick, own.times.front());
  std::vector<double> instants{from};
  for (double tk : own.times)
    if (tk > from) instants.push_back(tk);
  for (int64_t t : q.t_ticks) {
    const double tk = static_cast<double>(q.start_tick + t);
    if (tk > from) instants.push_back(tk);
  }
  instants.push_back(std::max(from, std::max(own_end, q_end)) + 0.5);
  std::sort(instants.begin(), instants.end());
  instants.erase(std::unique(instants.begin(), instants.end(),
                             [](double a, double b) { return std::abs(a - b) < 1e-9; }),
                 instants.end());
  auto own_margin = [&](size_t k) {
    return own.margins.empty() ? 0.0 : own.margins[std::min(k, own.margins.size() - 1)];
  };
  // own states at an instant: inside the horizon (grid interval k, weight w; at a grid point the
  // margin there, inside an interval the larger of its two), then at its end its box as well
  auto own_states = [&](double tk) {
    std::vector<PairEnd> out;
    if (tk <= own_end + 1e-9) {
      size_t k = 0;
      while (k + 2 < own.times.size() && own.times[k + 1] <= tk + 1e-9) ++k;
      const double t0 = own.times[k], t1 = own.times[k + 1];
      const double w = std::clamp((tk - t0) / (t1 - t0), 0.0, 1.0);
      PairEnd e;
      e.own_k = static_cast<int>(k);
      e.own_w = w;
      e.own_m = (1.0 - w) * own_margin(k) + w * own_margin(k + 1);
      out.push_back(e);
    }
    if (tk >= own_end - 1e-9) {
      PairEnd e;
      e.own_box = true;
      e.own_m = own.box_m;
      out.push_back(e);
    }
    return out;
  };
  auto q_states = [&](double tk) {
    std::vector<std::pair<Eigen::VectorXd, double>> out;
    if (tk <= q_end + 1e-9) out.emplace_back(sample_position(q, tk), region_at(q, margins_q, tk).m);
    if (tk >= q_end - 1e-9) out.emplace_back(q.terminal_point_m, q.hold_box_m);
    return out;
  };
  auto state = [](PairEnd o, const std::pair<Eigen::VectorXd, double>& qs, double tk) {
    o.tick = tk;
    o.q = qs.first;
    o.q_m = qs.second;
    return o;
  };
  // the lattice of (own, other) states at one instant: from (first, first) to (last, last) through
  // every order, so the edges do not depend on which plan is called own (symmetry)
  std::vector<PairEnd> prev_last;
  for (const double tk : instants) {
    const auto os = own_states(tk);
    const auto qs = q_states(tk);
    if (os.empty() || qs.empty()) continue;
    std::vector<std::vector<PairEnd>> grid;
    for (const PairEnd& o : os) {
      grid.emplace_back();
      for (const auto& q : qs) grid.back().push_back(state(o, q, tk));
    }
    if (!prev_last.empty()) edges.push_back({prev_last.front(), grid[0][0]});
    for (size_t a = 0; a < grid.size(); ++a)
      for (size_t b = 0; b < grid[a].size(); ++b) {
        if (a + 1 < grid.size()) edges.push_back({grid[a][b], grid[a + 1][b]});
        if (b + 1 < grid[a].size()) edges.push_back({grid[a][b], grid[a][b + 1]});
      }
    prev_last = {grid.back().back()};
  }
  return edges;
}

namespace {

OwnGrid own_grid_of(const Plan& p, const std::vector<double>& margins) {
  OwnGrid g;
  for (int64_t t : p.t_ticks) g.times.push_back(static_cast<double>(p.start_tick + t));
  g.margins = margins;
  g.box_m = p.hold_box_m;
  return g;
}

Eigen::VectorXd own_position(const Plan& p, const PairEnd& e) {
  if (e.own_box) return p.terminal_point_m;
  const size_t k = static_cast<size_t>(e.own_k);
  const int d = p.dims();
  return (1.0 - e.own_w) * p.x[k].head(d) + e.own_w * p.x[std::min(k + 1, p.x.size() - 1)].head(d);
}

// The pair edges of two fixed plans (p as own); empty when either has no box (nothing is promised
// beyond its horizon) or p has no step.
std::vector<PairEdge> fixed_pair_edges(const Plan& p, const std::vector<double>& margins_p,
                                       const Plan& q, const std::vector<double>& margins_q,
                                       int64_t from_tick) {
  const int d = p.dims();
  if (!boxed(p, d) || !boxed(q, d) || p.t_ticks.size() < 2) return {};
  return pair_edges(own_grid_of(p, margins_p), q, margins_q, static_cast<double>(from_tick));
}

}  // namespace

bool plans_clear(const Plan& p, const std::vector<double>& margins_p, const Plan& q,
                 const std::vector<double>& margins_q, double d_safe_m, int64_t from_tick) {
  const int d = p.dims();
  const std::vector<PairEdge> edges = fixed_pair_edges(p, margins_p, q, margins_q, from_tick);
  if (edges.empty()) return false;
  for (const PairEdge& e : edges) {
    const double ba = d_safe_m + e.a.own_m + e.a.q_m - kClearTol;
    const double bb = d_safe_m + e.b.own_m + e.b.q_m - kClearTol;
    const Eigen::VectorXd pa = own_position(p, e.a), pb = own_position(p, e.b);
    bool any = false;
    for (int ax = 0; ax < d && !any; ++ax)
      for (int s : {1, -1})
        any = any || (s * (pa(ax) - e.a.q(ax)) >= ba && s * (pb(ax) - e.b.q(ax)) >= bb);
    if (!any) return false;
  }
  return true;
}

bool plan_bounds_from(const Plan& p, const std::vector<double>& margins, int64_t from_tick,
                      Eigen::VectorXd* lo, Eigen::VectorXd* hi) {
  // the plan against itself: its own states at every instant of its grid from from_tick on
  const std::vector<PairEdge> edges = fixed_pair_edges(p, margins, p, margins, from_tick);
  if (edges.empty()) return false;
  const int d = p.dims();
  Eigen::VectorXd l = Eigen::VectorXd::Constant(d, std::numeric_limits<double>::infinity());
  Eigen::VectorXd h = -l;
  for (const PairEdge& e : edges)
    for (const PairEnd* end : {&e.a, &e.b}) {
      const Eigen::VectorXd c = own_position(p, *end);
      l = l.cwiseMin((c.array() - end->own_m).matrix());
      h = h.cwiseMax((c.array() + end->own_m).matrix());
    }
  *lo = l;
  *hi = h;
  return true;
}

bool plans_in_range_from(const Plan& p, const std::vector<double>& margins_p, const Plan& q,
                         const std::vector<double>& margins_q, double d_com_m, int64_t from_tick) {
  const std::vector<PairEdge> edges = fixed_pair_edges(p, margins_p, q, margins_q, from_tick);
  if (edges.empty()) return false;
  for (const PairEdge& e : edges)
    for (const PairEnd* end : {&e.a, &e.b})
      if ((own_position(p, *end) - end->q).cwiseAbs().maxCoeff() >
          d_com_m - end->own_m - end->q_m + kClearTol)
        return false;
  return true;
}

}  // namespace skein::controller
