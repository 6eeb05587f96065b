// Internal to controller/: the state of the FormationController and its rooms (not installed).
//   formation_controller.cc — set-up, the tick (schedule, tasks, who solves), the direct scheme,
//                             the public interface
//   vehicle_solve.cc        — one vehicle's solve and its retries; the solves of one tick,
//                             serially or on the worker pool (worker_pool.h)
//   centralized.cc          — the centralized scheme: one MIQP over the fleet (mpc.h)
//   hover_check.cc          — the start-up check of the hover guarantee (robust_design.md A8)
//   controller_config.cc    — validation of the configuration (the one place)
//   terminal_cache.cc       — per-vehicle terminal ingredients and tightening, cached by period
//   problem_assembly.cc     — one vehicle's MPC input from plans, tree, neighbours, obstacles;
//                             plans
//   fallback.cc             — the fallback of controller.md §8 and the infeasibility diagnosis
//   plan_mailbox.cc         — plans over a radio (PlanMailbox)
//   plan_commit.cc          — the commit protocol over a radio (robust_design.md §8)
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "controller/cost_to_go.h"
#include "controller/errors.h"
#include "controller/formation_controller.h"
#include "controller/mpc.h"
#include "controller/plan_mailbox.h"
#include "controller/plan_reach.h"
#include "controller/terminal_ingredients.h"
#include "controller/worker_pool.h"

namespace skein::controller {

// Per vehicle, role and prediction period: models, constraints, terminal cost, tightening and
// (leaders) the terminal set about the target.
struct Ingredients {
  std::vector<int64_t> period_ticks;
  VehicleTerminalIngredients t;
  std::vector<double> inf_margin;  // t = 0..N, robust ∞ position margin (zeros when nominal)
  bool have_set = false;
  Polyhedron set;
  bool have_hold = false;
  Polyhedron hold;                 // hold-law invariant set about the origin (dx)
  double hold_radius_m = 0.0;      // b: the bound on the actual deviation from the held point
  double hold_radius_min_m = 0.0;  // robust: the smallest b with a non-empty set (bisection)
  PlanReach reach;                 // how far its plans get from a grid state (§8.8, relevance)
};

// wall clock for the solve logs only (nothing may depend on it)
double now_s();

// The figures every solve record carries, from a per-vehicle or a centralized solution.
template <class Solution>
void copy_solve_figures(const Solution& s, double t_build_s, SolveRecord* rec) {
  rec->status = s.status;
  rec->nodes = s.nodes;
  rec->solve_time_s = s.solve_time_s;
  rec->build_time_s = t_build_s + s.build_time_s;
  rec->cost = s.cost;
  rec->disjunctions = s.disjunctions;
}

// The neighbours' pending plans a vehicle avoids besides their committed ones (the commit
// protocol, robust_design.md §8.2 step 3), per vehicle (empty plan: none), each from the tick it
// can act.
struct PendingViews {
  std::vector<Plan> plans;
  std::vector<std::vector<double>> margins;
  std::vector<int64_t> from_tick;
};

class FormationControllerImpl {
 public:
  ControllerConfig cfg;
  std::vector<VehicleSpec> vehicles;
  std::vector<ObstacleSpec> cfg_obstacles_;
  std::vector<ControllerObstacle> obstacles;
  LineOfSight los;
  UpdateSequence schedule;
  TaskManager tasks;
  SolverSet solver;  // one per worker (ControllerConfig::threads)
  int d = 2;
  int nx = 4;  // the vehicles' state size (AutopilotModel::state_size(), the same for all)
  int m = 0;
  Eigen::MatrixXd Qt, Ql, R;
  // visibility graphs for the cost-to-go, by what they are built from: (the vehicle's radius,
  // target, known obstacles, box b), not by vehicle, so identical vehicles share them (a fleet of
  // 1000 with 100 pillars built 1000 graphs of 100 obstacles at its first updates)
  std::map<std::tuple<double, std::vector<double>, std::vector<bool>, double>, CostToGoGraph>
      ctg_graphs;
  // the solves of one tick may run on the worker pool (vehicle_solve.cc), and each may add a
  // graph: the look-up and insertion hold this lock (a std::map's elements stay where they are,
  // so a graph found is read outside it). Which vehicle builds a graph first does not matter:
  // every use moves it to its own target (with_target, node for node build()'s graph there).
  std::mutex ctg_mutex;
  // fills in.cost_to_go for vehicle i when `target` is hidden (hover ingredient on): a leader's
  // target (moving = false: one graph per target, cached), or a wingman's slot (moving = true:
  // the graph cached without a target and moved to the slot at each solve, with_target)
  void add_cost_to_go(int i, const Eigen::VectorXd& target, bool moving, double horizon_s,
                      VehicleMpcInput& in);

  void apply_feedback(const std::vector<VehicleMeasurement>& measured, TickOutput& out) const;

  bool started = false;
  std::vector<Plan> plans;
  std::vector<std::vector<double>> plan_margin;  // per plan grid point, ∞ margin
  std::vector<Eigen::VectorXd> commands;
  std::vector<std::vector<DisjunctionChoice>> choices;
  std::vector<std::vector<bool>> known;  // vehicle × obstacle (pop-ups)
  std::vector<std::vector<int>> neighbour_sets;
  std::vector<bool> lost;  // mark_lost()
  // with the hover ingredient: the parent each vehicle's connectivity is switched on with (−1:
  // none yet). Switched on once both broadcast plans keep the pair within range, then kept while
  // the parent stays the same, on both sides (robust_design.md A7: a row switched on by a state
  // test alone breaks the recursion)
  std::vector<int> connect_engaged;
  std::vector<int64_t> connect_since;  // the tick the wingman switched its pair on
  // per vehicle: a wingman at rest with its slot hidden follows the cost-to-go to its slot until
  // it sees the slot again (add_cost_to_go)
  std::vector<char> wingman_stalled;
  std::vector<std::pair<int, std::string>> lost_notes;  // vehicle_lost events for the next tick
  // by what they are computed from (the vehicle's model, leader or wingman, the period, a leader's
  // target), not by vehicle: identical vehicles share them (a fleet of 1000 builds a few, not 1000)
  std::map<std::tuple<std::vector<double>, int, std::vector<int64_t>, std::vector<double>>,
           Ingredients>
      cache;

  // plans over a radio (plan_mailbox.h): inert until a channel is set and the flight starts
  PlanMailbox mailbox;
  // the commit protocol over a radio (plan_commit.cc, docs/robust_design.md §8): decided when the
  // mailbox is seeded. plans[i] is then vehicle i's committed plan (the one it flies) and
  // pending[i] the plan it made at its last update (tick pending_stamp[i]), checked at its next.
  bool commit = false;
  std::vector<Plan> pending;
  std::vector<std::vector<double>> pending_margin;
  std::vector<int64_t> pending_stamp;
  std::vector<std::vector<int64_t>> update_ticks;  // per vehicle, its recent update ticks (R4)
  // per vehicle, its measured state at its latest update (R5′; NaN: unusable) and that tick, and
  // the widest reach of the ingredients its plans came from (relevance, robust_design.md §8.8)
  std::vector<Eigen::VectorXd> update_state;
  std::vector<int64_t> update_state_tick;
  std::vector<PlanReach> reach_of;
  // records the measured states of the vehicles updating at `tick` (before any check)
  void record_update_states(const std::vector<int>& who, int64_t tick,
                            const std::vector<VehicleMeasurement>& measured,
                            const std::vector<bool>& usable);
  // per vehicle, at this tick: its plan can be checked as soon as it is made (every relevant
  // vehicle's latest message is in; commit_ready), so it acts at once with a free first input
  std::vector<char> commit_now;
  // records the update and decides the pending plan made at an earlier update (step 1 of §8.2)
  void commit_update(int i, int64_t tick, TickOutput& out);
  // whether a plan made by vehicle i now could be checked now: no relevant vehicle updates at this
  // tick too, and from each the message of its latest update is in
  bool commit_ready(int i, int64_t tick, const std::vector<int>& who) const;
  // seeds the mailbox, and switches the commit protocol on when it applies
  void seed_radio(int64_t tick);
  // the check of vehicle i's pending plan (step 1 of §8.2); commits or aborts it; true: committed
  bool commit_check(int i, int64_t tick, TickOutput& out);
  // what vehicle i solves against (step 3): per vehicle the committed plan of its newest message,
  // and its pending plan unless that conflicts with i's committed one (empty: none)
  void commit_view(int i, int64_t tick, std::vector<Plan>* view,
                   std::vector<std::vector<double>>* view_margin, PendingViews* pending);
  // an engaged (wingman, parent) pair keeps its connectivity rows on both sides (A7): the check and
  // the views keep such a pair's plans within range too, so that both shifted plans stay feasible
  bool commit_engaged(int a, int b) const;
  // the message vehicle i holds from j if it is that of j's latest update not after `tick` (the one
  // a check needs, §8.2 step 1), else null; *need: that update (−1: the tick-0 plans)
  const PlanMessage* message_of_update(int i, int j, int64_t tick, int64_t* need) const;
  // why vehicle i's plan p may not be committed beside vehicle j's plan q flown from `from` on
  // ("not clear of " / "out of range of ", for an engaged pair), or "" — the check's test, and
  // the views' test of a pending plan j's own check will make
  std::string commit_conflict(int i, const Plan& p, const std::vector<double>& mp, int j,
                              const Plan& q, const std::vector<double>& mq, int64_t from) const;
  // the tick from which vehicle j's plan made at `stamp` can act: j's next update
  int64_t acts_from(int j, int64_t stamp) const;
  // whether vehicle j's plans can come within d_safe of vehicle i's pending plan (§8.3, §8.8);
  // `own`: i's plan's axis box from the check's tick on (neighbours.h plan_bounds_from), else the
  // bound of a plan i makes now
  struct OwnBounds {
    Eigen::VectorXd lo, hi;
  };
  bool commit_relevant(int i, int j, const OwnBounds* own = nullptr) const;
  // step 4: the messages of the vehicles that updated at `tick`
  void post_messages(const std::vector<int>& who, int64_t tick);

  void setup();
  const Ingredients& ingredients(int i, bool leader, const std::vector<int64_t>& period,
                                 const Eigen::VectorXd& target);
  // vehicle i's ingredients for its first update of the period (robustness report, initial box)
  const Ingredients& first_ingredients(int i, std::vector<int64_t>* period = nullptr);
  // robust with the hover ingredient: refuses what makes the guarantee impossible (A8)
  void check_hover_guarantee(const std::vector<VehicleMeasurement>& meas);  // hover_check.cc
  std::string w_text() const {
    return cfg.w_description.empty()
               ? "max w_bar " + std::to_string(cfg.disturbance.w_bar.size()
                                                   ? cfg.disturbance.w_bar.maxCoeff()
                                                   : 0.0)
               : cfg.w_description;
  }
  // `pending` (optional): the neighbours' pending plans to avoid as well, each from the tick it can
  // act (the commit protocol, robust_design.md §8.2 step 3); also the wingman's reference
  VehicleMpcInput make_input(int i, int64_t tick, const std::vector<Plan>& snapshot,
                             const std::vector<std::vector<double>>& snap_margin,
                             const std::vector<VehicleMeasurement>& meas,
                             const std::vector<Eigen::VectorXd>& positions, TickOutput& out,
                             const Ingredients** ing_out, std::vector<int64_t>* grid,
                             const PendingViews* pending_views = nullptr);
  // make_input's parts (problem_assembly.cc): vehicle i's neighbour set (P4) and their rows' data
  // from the plans; the obstacles it can reach and the spatial horizon H* of (27)
  void add_neighbours(int i, int parent, const Ingredients& ing, const std::vector<int64_t>& steps,
                      double horizon_s, const std::vector<double>& times,
                      const std::vector<Plan>& snapshot,
                      const std::vector<std::vector<double>>& snap_margin,
                      const std::vector<Eigen::VectorXd>& positions, VehicleMpcInput& in,
                      const PendingViews* pending_views);
  void update_engagement(int i, int parent, const std::vector<double>& times,
                         const std::vector<Plan>& snapshot,
                         const std::vector<std::vector<double>>& snap_margin,
                         const PendingViews* pending_views);
  void add_obstacles(int i, int64_t tick, const Ingredients& ing, double horizon_s, double b_own,
                     TickOutput& out, VehicleMpcInput& in);
  // vehicle i's solve, its retries, its plan; or its fallback (vehicle_solve.cc)
  void solve_vehicle(int i, int64_t tick, const std::vector<Plan>& snapshot,
                     const std::vector<std::vector<double>>& snap_margin,
                     const std::vector<VehicleMeasurement>& meas,
                     const std::vector<Eigen::VectorXd>& positions, TickOutput& out,
                     const PendingViews* pending_views = nullptr);
  // the solves of one tick (vehicles `who`), serially or on the worker pool; outputs merged into
  // `out` in the order of `who`, so the result does not depend on the number of threads
  void solve_group(const std::vector<int>& who, const std::vector<bool>& usable, int64_t tick,
                   const std::vector<VehicleMeasurement>& meas,
                   const std::vector<Eigen::VectorXd>& positions, TickOutput& out);
  // fills the terminal-ingredient cache for vehicle i's solve at `tick` (serially, before the
  // parallel section); false if building them throws (the solve will report it)
  bool prefill_ingredients(int i, int64_t tick);
  // the centralized scheme's tick (centralized.cc)
  void solve_centralized(int64_t tick, const std::vector<VehicleMeasurement>& meas,
                         const std::vector<Eigen::VectorXd>& positions, TickOutput& out);
  void fallback(int i, int64_t tick, const std::string& reason, TickOutput& out);
  std::string diagnose_infeasible(const VehicleMpcInput& in);
  Plan make_plan(int i, int64_t tick, const MpcSolution& s, const std::vector<int64_t>& grid,
                 const Ingredients& ing, const Eigen::VectorXd& x_e);
  // direct scheme (no MPC): carrot commands for every vehicle
  void direct_guidance(int64_t tick, const std::vector<Eigen::VectorXd>& positions,
                       TickOutput& out);
  // pop-up obstacles entering vehicle i's detection range at p0 become known (eq. (27))
  void detect_popups(int i, int64_t tick, const Eigen::VectorXd& p0, TickOutput& out);
  ControllerEvent event(int64_t tick, ControllerEventKind kind, int v, const std::string& detail,
                        int obstacle = -1) const {
    return {tick, static_cast<double>(tick) * cfg.tick_s, kind, v, obstacle, detail};
  }
};

}  // namespace skein::controller
