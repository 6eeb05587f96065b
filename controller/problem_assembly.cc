// One vehicle's MPC problem from the fleet's state (controller.md §3, §5, §6): references from the
// formation tree and the parent's broadcast plan, neighbours and their margins, the obstacles it
// can reach, the spatial horizon (27), the terminal constraints; and the plan it broadcasts.
#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

#include "controller/formation_controller_impl.h"
#include "controller/neighbours.h"

namespace skein::controller {
namespace {

// The cost-to-go's node choices (mpc.h CostToGoChoice) for graph g, into in.cost_to_go.choices;
// false if no node is a candidate. `best`: the 3 best nodes visible from p0 (best_visible).
bool add_node_choices(const CostToGoGraph& g, const std::vector<int>& best,
                      const std::vector<DisjunctionChoice>& previous, VehicleMpcInput& in) {
  // candidate nodes: the 3 best visible from p0, and the node the previous plan chose (so the
  // shifted candidate keeps an alternative it satisfies)
  std::vector<int> nodes = best;
  for (const auto& ch : previous)
    if (ch.kind == DisjunctionKind::cost_to_go && ch.alternative_id >= 0 &&
        ch.alternative_id < static_cast<int>(g.nodes().size()) &&
        std::find(nodes.begin(), nodes.end(), ch.alternative_id) == nodes.end())
      nodes.push_back(ch.alternative_id);
  if (nodes.empty()) return false;
  // graph obstacle order → index into in.obstacles (the reach-filtered list the rows refer to)
  std::vector<int> in_index(g.obstacles().size(), -1);
  for (size_t k = 0; k < g.obstacles().size(); ++k)
    for (size_t j = 0; j < in.obstacles.size(); ++j)
      if (in.obstacles[j].id == g.obstacles()[k].id) in_index[k] = static_cast<int>(j);
  constexpr size_t kMaxFaceSets = 16;  // per node: one face per obstacle, all combinations
  for (int nid : nodes) {
    const CostToGoNode& node = g.nodes()[static_cast<size_t>(nid)];
    if (!std::isfinite(node.dist_m)) continue;
    std::vector<std::vector<std::pair<int, int>>> sets{{}};
    for (size_t k = 0; k < g.obstacles().size(); ++k) {
      if (in_index[k] < 0) continue;  // beyond reach: c cannot come near it
      std::vector<std::vector<std::pair<int, int>>> next;
      for (const auto& s : sets)
        for (int f : node.clear_faces[k]) {
          if (next.size() >= kMaxFaceSets) break;
          auto t = s;
          t.emplace_back(in_index[k], f);
          next.push_back(std::move(t));
        }
      sets = std::move(next);
    }
    for (auto& s : sets) in.cost_to_go.choices.push_back({nid, node.p, node.dist_m, std::move(s)});
  }
  return true;
}

// The stage references along p0's shortest path on g (add_cost_to_go), whose first node is
// `node` (g.carrot(p0)).
void follow_path_references(const CostToGoGraph& g, const Eigen::VectorXd& p0, int node,
                            double v_max_mps, VehicleMpcInput& in) {
  if (node >= 0) {
    std::vector<Eigen::VectorXd> path{p0};
    for (int k = 0; node >= 0 && k < static_cast<int>(g.nodes().size()); ++k) {
      path.push_back(g.nodes()[static_cast<size_t>(node)].p);
      node = g.nodes()[static_cast<size_t>(node)].next;
    }
    const double v_ref = 0.9 * v_max_mps;
    double t_s = 0.0;
    for (size_t t = 0; t < in.p_ref.size(); ++t) {
      if (t > 0) t_s += in.steps[t - 1].step_s;
      double s = v_ref * t_s;
      Eigen::VectorXd r = path.back();
      for (size_t k = 0; k + 1 < path.size(); ++k) {
        const double len = (path[k + 1] - path[k]).norm();
        if (s <= len) {
          r = len > 0.0 ? Eigen::VectorXd(path[k] + (s / len) * (path[k + 1] - path[k])) : path[k];
          break;
        }
        s -= len;
      }
      in.p_ref[t] = r;
      in.u_ref[t] = r;
    }
  }
}

}  // namespace

VehicleMpcInput FormationControllerImpl::make_input(
    int i, int64_t tick, const std::vector<Plan>& snapshot,
    const std::vector<std::vector<double>>& snap_margin,
    const std::vector<VehicleMeasurement>& meas, const std::vector<Eigen::VectorXd>& positions,
    TickOutput& out, const Ingredients** ing_out, std::vector<int64_t>* grid,
    const PendingViews* pending_views) {
  const auto& v = vehicles[static_cast<size_t>(i)];
  const int N = cfg.horizon;
  const FormationTree& tree = tasks.tree_of(i);
  const bool leader = tree.leader == i;
  // prediction steps: the gaps to i's next updates (controller.md §1)
  std::vector<int64_t> steps = schedule.step_ticks(i, tick, N, cfg.scheme);
  double horizon_s = 0.0;
  for (int64_t s : steps) horizon_s += static_cast<double>(s) * cfg.tick_s;
  const int Li = cfg.scheme == Scheme::multiplexed ? static_cast<int>(schedule.gaps(i).size()) : 1;
  std::vector<int64_t> period = schedule.step_ticks(i, tick, std::max(Li, 1), cfg.scheme);
  const Ingredients& ing = ingredients(i, leader, period, tree.target_m);
  *ing_out = &ing;
  grid->assign(1, 0);
  for (int64_t s : steps) grid->push_back(grid->back() + s);
  std::vector<double> times;
  for (int64_t g : *grid) times.push_back(static_cast<double>(tick + g));

  VehicleMpcInput in;
  in.vehicle = i;
  in.model = v.model;
  for (int t = 0; t < N; ++t)
    in.steps.push_back(ing.t.models[static_cast<size_t>(t) % ing.t.models.size()]);
  in.stage = ing.t.constraints;
  in.tightening = cfg.robust ? &ing.t.tightening : nullptr;
  in.x0 = meas[static_cast<size_t>(i)].x;
  in.R = R;
  in.P = ing.t.cost.P[static_cast<size_t>(N) % ing.t.cost.P.size()];
  in.d_safe_m = cfg.d_safe_m;
  in.d_com_m = cfg.d_com_m;
  in.radius_m = v.radius_m;
  in.polygon_sides = cfg.popup_polygon_sides;
  in.inter_sample = cfg.inter_sample;
  // references (15): leader to its target, wingman to the parent's re-sampled plan + L
  const int parent = leader ? -1 : tree.parent_of(i);
  in.x_e = Eigen::VectorXd::Zero(nx);
  if (leader) {
    in.Q = Qt;
    for (int t = 0; t < N; ++t) {
      in.p_ref.push_back(tree.target_m);
      in.u_ref.push_back(tree.target_m);
    }
    in.x_e.head(d) = tree.target_m;
  } else {
    in.Q = Ql;
    const Eigen::VectorXd L = tree.separation_of(i);
    // the parent's newest intent: its pending plan when the commit protocol has one
    const bool has_pending =
        pending_views != nullptr && !pending_views->plans[static_cast<size_t>(parent)].empty();
    const Plan& pj = has_pending ? pending_views->plans[static_cast<size_t>(parent)]
                                 : snapshot[static_cast<size_t>(parent)];
    // over a radio the plan held of the parent can be one whose horizon has passed (a partition,
    // a long loss): the wingman then follows the parent's measured position (R5′), which it
    // knows; only the cost sees the reference, so this changes nothing the argument uses
    const Eigen::VectorXd& pp = positions[static_cast<size_t>(parent)];
    const bool measured_parent = commit && pp.allFinite() && (pj.empty() || pj.end_tick() < tick);
    for (int t = 0; t < N; ++t) {
      Eigen::VectorXd r =
          (measured_parent ? pp : sample_position(pj, times[static_cast<size_t>(t)])) + L;
      in.p_ref.push_back(r);
      in.u_ref.push_back(r);
    }
    in.x_e.head(d) =
        (measured_parent ? pp : sample_position(pj, times[static_cast<size_t>(N)])) + L;
  }
  in.own_times = times;
  add_neighbours(i, parent, ing, steps, horizon_s, times, snapshot, snap_margin, positions, in,
                 pending_views);
  const Eigen::VectorXd p0 = in.x0.head(d);
  const bool hover = ing.have_hold;
  const double b_own = hover ? ing.hold_radius_m : 0.0;
  add_obstacles(i, tick, ing, horizon_s, b_own, out, in);
  // box on the commanded positions: |u − p| ≤ (a_max + kd v_max)/kp around the workspace;
  // with the tube's feedback u is the reference r, and the acceleration
  // kp (1 − k_p)(r − p) + (kp k_v − kd) v + kp k_a a bounds it the same way
  const AutopilotModel& am = v.model;
  const double slack =
      am.has_feedback()
          ? (cfg.limits.a_max_mps2 +
             std::abs(am.kp_per_s2 * am.feedback_v - am.kd_per_s) * cfg.limits.v_max_mps +
             am.kp_per_s2 * std::abs(am.feedback_a) * cfg.limits.a_max_mps2) /
                    (am.kp_per_s2 * (1.0 - am.feedback_p)) +
                1.0
          : (cfg.limits.a_max_mps2 + am.kd_per_s * cfg.limits.v_max_mps) / am.kp_per_s2 + 1.0;
  in.u_lb.resize(static_cast<Eigen::Index>(d) * N);
  in.u_ub.resize(static_cast<Eigen::Index>(d) * N);
  for (int t = 0; t < N; ++t) {
    in.u_lb.segment(static_cast<Eigen::Index>(t) * d, d) =
        cfg.limits.workspace_lo_m.array() - slack;
    in.u_ub.segment(static_cast<Eigen::Index>(t) * d, d) =
        cfg.limits.workspace_hi_m.array() + slack;
  }
  if (hover) {
    // the hover box c ± b inside the workspace; b already contains the step-N margin
    in.hold_set = &ing.hold;
    in.hold_box_m = b_own;
    in.hold_lo_m = cfg.limits.workspace_lo_m.array() + b_own;
    in.hold_hi_m = cfg.limits.workspace_hi_m.array() - b_own;
    // a workspace too small for the box: drop the hold constraint rather than make every solve
    // infeasible (the robustness() report shows it)
    if ((in.hold_lo_m.array() > in.hold_hi_m.array()).any()) in.hold_set = nullptr;
  }
  if (cfg.cost_to_go && in.hold_set != nullptr) {
    if (leader)
      add_cost_to_go(i, tree.target_m, false, horizon_s, in);
    else if (cfg.cost_to_go_wingmen)
      add_cost_to_go(i, in.x_e.head(d), true, horizon_s, in);
  }
  // leader's terminal set about the target, when the target is within reach (docs/mpc.md)
  // (not with the hover ingredient: a row switched on by a state test breaks the recursion, A7)
  if (leader && cfg.leader_terminal_set && ing.have_set && in.hold_set == nullptr) {
    const double dist_inf = (p0 - tree.target_m).cwiseAbs().maxCoeff();
    if (dist_inf <= cfg.limits.v_max_mps * horizon_s) in.terminal_set = &ing.set;
  }
  return in;
}

// A7 over the pair (i, its parent): switches the pair on once both plans keep it within range
// (and, over a radio, from the parent's latest message), off when the parent changes.
void FormationControllerImpl::update_engagement(int i, int parent, const std::vector<double>& times,
                                                const std::vector<Plan>& snapshot,
                                                const std::vector<std::vector<double>>& snap_margin,
                                                const PendingViews* pending_views) {
  if (parent >= 0) {
    int& e = connect_engaged[static_cast<size_t>(i)];
    if (e != parent) e = -1;
    // (the commit protocol: on its own pair edges, the construction its rows use, robust_design
    // §8.2; and against the parent's pending plan too, which it may fly next)
    const size_t si = static_cast<size_t>(i), sp = static_cast<size_t>(parent);
    auto in_range = [&] {
      return pending_views == nullptr
                 ? plans_within_range(snapshot[si], snap_margin[si], snapshot[sp], snap_margin[sp],
                                      cfg.d_com_m)
                 : plans_in_range_from(snapshot[si], snap_margin[si], snapshot[sp], snap_margin[sp],
                                       cfg.d_com_m, static_cast<int64_t>(times.front())) &&
                       (pending_views->plans[sp].empty() ||
                        plans_in_range_from(snapshot[si], snap_margin[si], pending_views->plans[sp],
                                            pending_views->margins[sp], cfg.d_com_m,
                                            pending_views->from_tick[sp]));
    };
    // over a radio the view must be the parent's latest update's message: an older one may not
    // show the plan the parent flies now, which was not checked for range against this
    // wingman (the pair was not engaged then), and the parent's candidate would then break the
    // rows it switches on from the wingman's next message (robust_design.md §8.7)
    int64_t need = 0;
    const bool latest =
        pending_views == nullptr ||
        message_of_update(i, parent, static_cast<int64_t>(times.front()), &need) != nullptr;
    if (e < 0 && latest && in_range()) {
      e = parent;
      connect_since[si] = static_cast<int64_t>(times.front());
    }
  } else {
    connect_engaged[static_cast<size_t>(i)] = -1;
  }
}

// neighbour graph (P4): two closest visible within d_com, plus the formation parent; with the
// hover ingredient also the engaged pairs and (robust) every vehicle that could come near
void FormationControllerImpl::add_neighbours(int i, int parent, const Ingredients& ing,
                                             const std::vector<int64_t>& steps, double horizon_s,
                                             const std::vector<double>& times,
                                             const std::vector<Plan>& snapshot,
                                             const std::vector<std::vector<double>>& snap_margin,
                                             const std::vector<Eigen::VectorXd>& positions,
                                             VehicleMpcInput& in,
                                             const PendingViews* pending_views) {
  std::vector<int> nb =
      closest_visible_neighbours(i, positions, cfg.d_com_m, cfg.neighbour_count, los);
  if (parent >= 0 && std::find(nb.begin(), nb.end(), parent) == nb.end()) nb.push_back(parent);
  const Eigen::VectorXd p0 = in.x0.head(d);
  const bool hover = ing.have_hold;
  const double b_own = hover ? ing.hold_radius_m : 0.0;
  // connectivity with the hover ingredient (robust_design.md A7): a pair (wingman, parent) is
  // switched on once both broadcast plans keep it within range (plans_within_range: then both
  // shifted candidates satisfy the pair's rows) and stays on, on both sides, while the parent is
  // the same; the parent then also keeps its engaged wingmen within range, so neither can leave
  // the other's candidate behind
  auto engaged_child = [&](int k) {
    return k != i && !lost[static_cast<size_t>(k)] &&
           connect_engaged[static_cast<size_t>(k)] == i && tasks.tree_of(k).parent_of(k) == i;
  };
  // The parent keeps an engaged wingman within range only once it holds a message the wingman
  // sent since it switched the pair on (commit protocol): the wingman switches it on from its view
  // of the parent, and over a radio the parent may still hold an older message of the wingman,
  // made before the pair came within range, against which its own shifted plan — the candidate —
  // violates the rows (measured: case 2 at loss 0.5, group 2's pair after the split, infeasible
  // at every update). From that message on, the wingman's plans are within range of every plan
  // of the parent they were checked against, and the parent's commits are checked for range
  // against the wingman's latest (commit_engaged). With a perfect radio (no commit views) the
  // parent always holds the wingman's latest plan: nothing changes there.
  auto parent_holds_engaged_message = [&](int k) {
    if (pending_views == nullptr) return true;
    const PlanMessage* msg = mailbox.newest(i, k);
    return msg != nullptr && msg->stamp >= connect_since[static_cast<size_t>(k)];
  };
  if (hover) {
    update_engagement(i, parent, times, snapshot, snap_margin, pending_views);
    for (int k = 0; k < static_cast<int>(vehicles.size()); ++k)
      if (engaged_child(k) && std::find(nb.begin(), nb.end(), k) == nb.end()) nb.push_back(k);
  }
  if (hover && cfg.robust) {
    // A5 (robust_design.md §1.6): the guarantee needs avoidance sets that are symmetric and
    // persistent, and "the two closest visible" is neither: an obstacle between two vehicles
    // hides them from each other (measured with random prisms in case 2: two wingmen each
    // planning without the other, the shifted candidate 1.1 m inside the pair's bound, then a
    // collision). So every vehicle whose plan or box could come within d_safe of this one's is
    // avoided: each plan stays within `travel` of its vehicle for the horizon (and the update
    // gap), its actual position within its margin and box; beyond that no pair row can bind.
    const double sq = std::sqrt(static_cast<double>(d));
    const double gap_s = steps.empty() ? 0.0 : static_cast<double>(steps.front()) * cfg.tick_s;
    const double travel =
        (cfg.limits.v_max_mps + cfg.limits.a_max_mps2 * horizon_s) * (horizon_s + gap_s) * sq;
    double box = b_own;
    for (const Plan& q : snapshot) box = std::max(box, q.hold_box_m);
    const double reach_pair = cfg.d_safe_m + 2.0 * (travel + (ing.inf_margin.back() + box) * sq);
    for (int k = 0; k < static_cast<int>(vehicles.size()); ++k) {
      if (k == i || lost[static_cast<size_t>(k)]) continue;
      if (std::find(nb.begin(), nb.end(), k) != nb.end()) continue;
      if ((positions[static_cast<size_t>(k)] - p0).norm() <= reach_pair) nb.push_back(k);
    }
  }
  neighbour_sets[static_cast<size_t>(i)] = nb;
  for (int j : nb) {
    MpcNeighbour n =
        neighbour_from_plan(snapshot[static_cast<size_t>(j)], snap_margin[static_cast<size_t>(j)],
                            times, hover, cfg.inter_sample);
    if (pending_views != nullptr && hover) {
      // the commit protocol: the check's own pair edges (robust_design.md §8.2)
      n.commit_plan = snapshot[static_cast<size_t>(j)];
      n.commit_margin_m = snap_margin[static_cast<size_t>(j)];
      n.commit_from_tick = times.front();
    }
    if (hover) {
      n.connect = (j == parent && connect_engaged[static_cast<size_t>(i)] == parent) ||
                  (engaged_child(j) && parent_holds_engaged_message(j));
    } else {
      // connectivity with the parent, if the pair is within (tightened) range now; else the
      // cost term brings the wingman back and the constraint would only make the problem
      // infeasible (the paper's rule; a switched row, outside the recursive argument)
      const double gap = (positions[static_cast<size_t>(j)] - p0).cwiseAbs().maxCoeff();
      n.connect = (j == parent) && gap <= cfg.d_com_m - ing.inf_margin.back() - n.margin_m.back();
    }
    const bool connect = n.connect;
    in.neighbours.push_back(std::move(n));
    if (pending_views != nullptr && !pending_views->plans[static_cast<size_t>(j)].empty()) {
      // the commit protocol: j may fly this plan too, from its next update on (its own warm-start
      // keys; connectivity as with the committed one: the check asks both)
      MpcNeighbour n2 = neighbour_from_plan(pending_views->plans[static_cast<size_t>(j)],
                                            pending_views->margins[static_cast<size_t>(j)], times,
                                            hover, cfg.inter_sample);
      n2.key_object = j + static_cast<int>(vehicles.size());
      n2.commit_plan = pending_views->plans[static_cast<size_t>(j)];
      n2.commit_margin_m = pending_views->margins[static_cast<size_t>(j)];
      n2.commit_from_tick = static_cast<double>(pending_views->from_tick[static_cast<size_t>(j)]);
      n2.connect = connect;
      in.neighbours.push_back(std::move(n2));
    }
  }
}

// obstacles (25), only those reachable within the horizon; pop-ups once detected (27)
void FormationControllerImpl::add_obstacles(int i, int64_t tick, const Ingredients& ing,
                                            double horizon_s, double b_own, TickOutput& out,
                                            VehicleMpcInput& in) {
  const auto& v = vehicles[static_cast<size_t>(i)];
  const Eigen::VectorXd p0 = in.x0.head(d);
  const double speed =
      std::max(cfg.limits.v_max_mps, velocity_of(v.model, in.x0).cwiseAbs().maxCoeff()) +
      cfg.limits.a_max_mps2 * horizon_s;
  // (the hover box's rows need every obstacle within reach + b of the terminal point: a
  // silently dropped one would break the recursive-feasibility argument, robust_design.md §6)
  const double reach = speed * horizon_s * std::sqrt(static_cast<double>(d)) + v.radius_m +
                       (ing.inf_margin.back() + b_own) * std::sqrt(static_cast<double>(d)) + 1e-6;
  double H_star = -1.0;
  detect_popups(i, tick, p0, out);
  for (size_t o = 0; o < obstacles.size(); ++o) {
    const ControllerObstacle& ob = obstacles[o];
    if (!ob.present) continue;
    const double dist = face_distance(ob.A, ob.b, p0);
    const bool is_known = ob.known_in_advance || known[static_cast<size_t>(i)][o];
    if (!is_known) continue;
    if (!ob.known_in_advance && cfg.popup_constraint && dist <= v.detection_range_m) {
      // H* = clearance to the obstacle less r_v (face distance: a lower bound, conservative),
      // less the first-step robust margin (2-norm radius of the ∞-box)
      double h = dist - v.radius_m - ing.inf_margin[1] * std::sqrt(static_cast<double>(d));
      h = std::max(0.0, h);
      H_star = H_star < 0.0 ? h : std::min(H_star, h);
    }
    if (dist > reach) continue;
    in.obstacles.push_back({static_cast<int>(o), ob.A, ob.b});
  }
  in.spatial_horizon_m = H_star;
}

void FormationControllerImpl::add_cost_to_go(int i, const Eigen::VectorXd& target, bool moving,
                                             double horizon_s, VehicleMpcInput& in) {
  const auto& v = vehicles[static_cast<size_t>(i)];
  const double b = in.hold_box_m;
  // the graph over the known obstacles, inflated like the hover box: a node is a hover point
  std::vector<bool> known_now(obstacles.size());
  for (size_t o = 0; o < obstacles.size(); ++o)
    known_now[o] =
        obstacles[o].present && (obstacles[o].known_in_advance || known[static_cast<size_t>(i)][o]);
  // (the graph reads of vehicle i only its radius, below). One graph per radius, known
  // obstacles and box, built once at the first target asked for; a fixed target (a leader's) gets
  // its own copy moved there (with_target: node for node the graph build() makes at that target,
  // sharing the vertex graph — a fleet of 100 lanes builds one graph, not 100).
  std::unique_lock<std::mutex> lock(ctg_mutex);
  auto base_key = std::make_tuple(v.radius_m, std::vector<double>{}, known_now, b);
  auto bit = ctg_graphs.find(base_key);
  if (bit == ctg_graphs.end()) {
    std::vector<CostToGoObstacle> inflated;
    for (size_t o = 0; o < obstacles.size(); ++o) {
      if (!known_now[o]) continue;
      CostToGoObstacle c{static_cast<int>(o), obstacles[o].A, obstacles[o].b};
      // hover_face_offset(), associated as b_f + (r_v + b‖a‖₁): the same value to rounding; the
      // trajectories measured in docs/results.md were flown with this association
      for (int f = 0; f < c.A.rows(); ++f) c.b(f) += v.radius_m + b * c.A.row(f).lpNorm<1>();
      inflated.push_back(std::move(c));
    }
    try {
      bit = ctg_graphs.emplace(base_key, CostToGoGraph::build(d, target, inflated)).first;
    } catch (const std::invalid_argument&) {
      return;  // e.g. the target inside an inflated obstacle: no cost-to-go (check refuses it)
    }
  }
  auto it = bit;
  if (!moving) {
    auto key = std::make_tuple(v.radius_m,
                               std::vector<double>(target.data(), target.data() + target.size()),
                               known_now, b);
    it = ctg_graphs.find(key);
    if (it == ctg_graphs.end()) {
      try {
        it = ctg_graphs.emplace(key, bit->second.with_target(target)).first;
      } catch (const std::invalid_argument&) {
        return;  // the target inside an inflated obstacle, as above
      }
    }
  }
  lock.unlock();
  const CostToGoGraph& base = it->second;
  // The vehicle itself may be inside an inflated obstacle (only its hover box must be outside:
  // plan points keep r_v + m_t), from where no node is visible: query from p0 pushed out of it
  // across its least-violated face instead (a few passes for overlapping obstacles).
  Eigen::VectorXd p0 = in.x0.head(d);
  for (int pass = 0; pass < 4; ++pass) {
    bool moved = false;
    for (const auto& o : base.obstacles()) {
      Eigen::Index f = 0;
      const double depth = (o.A * p0 - o.b).maxCoeff(&f);
      if (depth >= 0.0) continue;
      p0 += (-depth + 1e-3) * o.A.row(f).transpose();
      moved = true;
    }
    if (!moved) break;
  }
  // (visibility depends on the obstacles only, not on where node 0 is)
  char& stalled = wingman_stalled[static_cast<size_t>(i)];
  if (base.visible(p0, target)) {  // the target is in sight: the ordinary costs
    if (moving) stalled = 0;
    return;
  }
  if (moving) {
    // A wingman keeps its formation cost (the paper's (15)) while its slot is hidden and it is
    // moving: passing an obstacle, the slot is often behind a corner for a few updates, and the
    // path-following costs below would trade formation-keeping for a detour (measured on cases 1,
    // 2, 4, 6: formation error up to +50 %). Only a wingman that has come to rest with its slot
    // hidden — pressed against a face that stands across the straight line to its slot, where the
    // formation cost's gradient is normal to the face — follows the shortest path, and keeps it
    // until it sees its slot again (latched: leaving the face it speeds up again).
    if (!stalled && velocity_of(vehicles[static_cast<size_t>(i)].model, in.x0).norm() >=
                        cfg.cost_to_go_wingmen_rest_speed * cfg.limits.v_max_mps)
      return;
    stalled = 1;
  }
  CostToGoGraph retargeted;
  if (moving) {
    try {
      retargeted = base.with_target(target);
    } catch (const std::invalid_argument&) {
      return;  // the slot inside an inflated obstacle: no hover point there, the ordinary costs
    }
  }
  const CostToGoGraph& g = moving ? retargeted : base;
  // one visibility scan from p0 for the choices, the fallback and the path (carrot(p0) is best[0],
  // cost_to_go(p0) its length: the same doubles as the three separate queries)
  const std::vector<int> best = g.best_visible(p0, 3);
  const int carrot = best.empty() ? -1 : best.front();
  if (!add_node_choices(g, best, choices[static_cast<size_t>(i)], in)) return;
  if (in.cost_to_go.choices.empty()) return;
  const double T = horizon_s;
  in.cost_to_go.weight = cfg.cost_to_go_weight > 0.0
                             ? cfg.cost_to_go_weight
                             : 2.0 * in.Q.diagonal().maxCoeff() * cfg.limits.v_max_mps * T;
  // "no node": dominated by every node c can see (τ ≤ cost_to_go(p0) + reach there)
  const double to_go = carrot < 0 ? std::numeric_limits<double>::infinity()
                                  : (p0 - g.nodes()[static_cast<size_t>(carrot)].p).norm() +
                                        g.nodes()[static_cast<size_t>(carrot)].dist_m;
  in.cost_to_go.fallback_tau = to_go + 2.0 * cfg.limits.v_max_mps * T + 1.0;
  if (!std::isfinite(in.cost_to_go.fallback_tau)) in.cost_to_go.fallback_tau = 1e5;
  // stage references: a point running along p0's shortest path at 0.9 v_max (p0 → first node,
  // visible from p0 → … → target), not the target behind the obstacle: a fixed "carrot" at the
  // next node would make every plan brake towards that corner. The terminal LQ cost about the
  // target gives way to weight·τ.
  follow_path_references(g, p0, carrot, cfg.limits.v_max_mps, in);
  in.P.setZero();
}

void FormationControllerImpl::detect_popups(int i, int64_t tick, const Eigen::VectorXd& p0,
                                            TickOutput& out) {
  const auto& v = vehicles[static_cast<size_t>(i)];
  for (size_t o = 0; o < obstacles.size(); ++o) {
    const ControllerObstacle& ob = obstacles[o];
    if (!ob.present || ob.known_in_advance || known[static_cast<size_t>(i)][o]) continue;
    const double dist = face_distance(ob.A, ob.b, p0);
    if (dist > v.detection_range_m) continue;
    known[static_cast<size_t>(i)][o] = true;
    out.events.push_back(event(tick, ControllerEventKind::popup_detected, i,
                               "obstacle '" + ob.name + "' at " + num_text(dist) + " m",
                               static_cast<int>(o)));
  }
}

Plan FormationControllerImpl::make_plan(int i, int64_t tick, const MpcSolution& s,
                                        const std::vector<int64_t>& grid, const Ingredients& ing,
                                        const Eigen::VectorXd& x_e) {
  Plan p;
  p.vehicle = i;
  p.start_tick = tick;
  p.tick_s = cfg.tick_s;
  p.t_ticks = grid;
  p.x = s.x;
  p.u = s.u;
  p.cost = s.cost;
  p.terminal_point_m = s.x.back().head(d);
  // terminal law (19) u = K (x − x_e) + u_e at the phase after the horizon
  const size_t ph = static_cast<size_t>(cfg.horizon) % ing.t.models.size();
  const LinearModel& M = ing.t.models[ph];
  const Eigen::MatrixXd& K = ing.t.cost.K[ph % ing.t.cost.K.size()];
  const Eigen::VectorXd u_e = x_e.head(d);
  p.terminal_A_cl = M.A + M.B * K;
  p.terminal_c = M.B * (u_e - K * x_e);
  p.terminal_step_ticks = ing.period_ticks[ph % ing.period_ticks.size()];
  if (ing.have_hold) {
    // with the hold terminal set the tail is the hold law about u_{N−1}: the vehicle comes to
    // rest there, within its hover box, which is also what the fallback flies (§8)
    p.terminal_point_m = s.u.back();
    p.terminal_A_cl = M.A;
    p.terminal_c = M.B * s.u.back();
    // a box is promised only under W ≠ {0}: nominal, the tail is the deterministic hold law and
    // neighbours sample it exactly (boxes would only keep them further apart)
    if (cfg.robust) p.hold_box_m = ing.hold_radius_m;
  }
  return p;
}

}  // namespace skein::controller
