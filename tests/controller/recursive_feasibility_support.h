#pragma once
// The recursive-feasibility argument of docs/robust_design.md §1.6 checked on the controller's own
// linear model (§5, deliverable 4 of issue 10). Random leader + wingman instances (σ = (1, 2): 0.2
// s steps, the wingman one tick after the leader) with rotated box obstacles; the leader solves its
// MIQP (build_vehicle_mpc / solve_vehicle_mpc), then for EVERY vertex e of W the shifted candidate
// (shifted_candidate: K = 0, c kept) must satisfy every row and one alternative of every
// disjunction of the next problem (solver::check_solution at 1e-7):
//   round 1  the leader at tick 2, the wingman's plan unchanged (the one-vehicle argument);
//   then     the wingman at tick 1 (its hold candidate against the leader's new plan and box), its
//            solve at one vertex; the leader at tick 2 against that plan; the leader's tick-2 solve
//            (all-plus vertex); the wingman at tick 3 (its shifted plan against it).
// Negative controls (hover ingredient off, W without its velocity part in the design, hover box
// rows with b = 0) must fail: a test that cannot fail proves nothing.
//
// Finding: round 1 holds; the rounds after the other vehicle replanned do not, with today's
// neighbour rows on offset grids (mechanisms M1, M2 above union_grid_neighbour_rows). The
// prototype of a fix (neighbour rows on the union of both grids) closes the hole on the same
// instances (UnionGridNeighbourRowsCloseTheHole); ReducedOffsetGridSideSwitch is a small instance.
//
// The problems are filled as controller/problem_assembly.cc's make_input fills them (robust
// tightening, hold_lo/hi = workspace ± b, the same obstacle reach filter incl. + b·√d, neighbour
// samples with the box beyond a plan's horizon, neighbour margins rounded up to its next grid
// point), except: the other vehicle is always a neighbour (A5), no connectivity rows (A7), and
// the wingman's initial plan is a proper plan made at tick −1 (at rest, with its margins and box:
// A8) rather than hold_plan() without margins.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "controller/controller_config.h"
#include "controller/mpc.h"
#include "controller/neighbours.h"
#include "controller/plan.h"
#include "controller/terminal_ingredients.h"

// (helpers shared by recursive_feasibility_test.cc and recursive_feasibility_slow_test.cc; each
// includes this once, so the unnamed namespace gives every test binary its own copy)
// Each including test file uses only some of these helpers (the slow file two of them).
#pragma GCC diagnostic ignored "-Wunused-function"

namespace skein::controller {
namespace {

using Eigen::MatrixXd;
using Eigen::Vector2d;
using Eigen::VectorXd;

constexpr int kDims = 2;
constexpr double kTick = 0.1;      // τ
constexpr int64_t kStepTicks = 2;  // σ = (1, 2): every vehicle updates every other tick
constexpr double kStep = kStepTicks * kTick;
constexpr double kVmax = 5.0, kAmax = 6.0;
constexpr double kDsafe = 0.5, kRadius = 0.163;
constexpr double kWorkspace = 40.0;                       // [−40, 40]²
constexpr double kResidualP = 0.018, kResidualV = 0.108;  // W lag residual box (§1.1)
constexpr double kMinBox = 0.5;                           // hover_terminal's first try
constexpr double kCheckTol = 1e-7;
constexpr uint64_t kBaseSeed = 20261215;  // instance k uses seed kBaseSeed + k

AutopilotModel paper_model() { return AutopilotModel{4.0, 3.0, kDims}; }

VehicleLimits limits() {
  VehicleLimits l;
  l.v_max_mps = kVmax;
  l.a_max_mps2 = kAmax;
  l.workspace_lo_m = VectorXd::Constant(kDims, -kWorkspace);
  l.workspace_hi_m = VectorXd::Constant(kDims, kWorkspace);
  return l;
}

// k = e^{A_c τ}[1; 0]: where the hold law has taken a unit position kick one tick later
// (discretize() is the exact exponential of the continuous model).
Vector2d kick_one_tick_late(const AutopilotModel& m) {
  const LinearModel tick = discretize(m, kTick);
  return {tick.A(0, 0), tick.A(m.dims, 0)};
}

// W = kick parallelogram ⊕ residual box (§1.1) as a BoxDisturbance: per axis the 4 columns
// [g1/w, g2/w, e_p, e_v] with w_bar = (w, w, r_p, r_v).
BoxDisturbance kick_lag_disturbance(const AutopilotModel& m, double w, double rp, double rv) {
  const int d = m.dims;
  const Vector2d k = kick_one_tick_late(m);
  const Vector2d g1 = 0.5 * (Vector2d(1, 0) + k), g2 = 0.5 * (Vector2d(1, 0) - k);
  BoxDisturbance W;
  W.D = MatrixXd::Zero(static_cast<Eigen::Index>(2) * d, static_cast<Eigen::Index>(4) * d);
  W.w_bar = VectorXd::Zero(static_cast<Eigen::Index>(4) * d);
  for (int a = 0; a < d; ++a) {
    const int c = 4 * a;
    W.D(a, c) = g1(0);
    W.D(d + a, c) = g1(1);
    W.D(a, c + 1) = g2(0);
    W.D(d + a, c + 1) = g2(1);
    W.D(a, c + 2) = 1.0;
    W.D(d + a, c + 3) = 1.0;
    W.w_bar.segment(c, 4) << w, w, rp, rv;
  }
  return W;
}

// The same W with its velocity rows removed (negative control (b)).
BoxDisturbance without_velocity(BoxDisturbance W) {
  W.D.bottomRows(W.D.rows() / 2).setZero();
  return W;
}

// The lag state (robust_design.md §9.2): case 3's autopilot with a 45 ms lag of the real behind the
// commanded acceleration, and its W (production's construction; its columns are checked against
// their definition in Tightening.LagStateDisturbanceAndHoverBoxMatchTheStudy).
constexpr double kLagS = 0.045;
// the lag state's residual without the tube (tools/robust_study/lag_fit.py on kicked case 3 runs)
constexpr double kLagResidualP = 0.025, kLagResidualV = 0.055, kLagResidualA = 1.7;
AutopilotModel lag_model() {
  AutopilotModel m = paper_model();
  m.lag_s = kLagS;
  return m;
}
BoxDisturbance lag_state_disturbance(double w) {
  return kick_residual_disturbance(lag_model(), kTick, w, 1, kLagResidualP, kLagResidualV,
                                   kLagResidualA);
}
// The same W without its acceleration rows (negative control (e): designed as if the measured
// acceleration never differed from the prediction, applied with it).
BoxDisturbance without_acceleration(BoxDisturbance W) {
  W.D.bottomRows(W.D.rows() / 3).setZero();
  return W;
}

// One setting of the test: horizon, the W the ingredients are designed for, the W applied.
struct Config {
  std::string name;
  AutopilotModel model = paper_model();  // [p; v], or the lag state [p; v; a]
  int N = 3;
  BoxDisturbance W_design, W_applied;
  VehicleTerminalIngredients ing;
  HoverTerminal hover;
  std::vector<double> inf_margin;  // t = 0..N, what a plan broadcasts as its margins
  std::vector<VectorXd> vertices;  // the 2^q vertices of W_applied (D (s .* w_bar))
};

Config make_config(const std::string& name, int N, const BoxDisturbance& W_design,
                   const BoxDisturbance& W_applied, const AutopilotModel& model = paper_model()) {
  Config c;
  c.name = name;
  c.model = model;
  c.N = N;
  c.W_design = W_design;
  c.W_applied = W_applied;
  VehicleTerminalProblem p;
  p.model = model;
  p.limits = limits();
  p.prediction_steps_s = {kStep};
  p.Q = MatrixXd::Zero(model.state_size(), model.state_size());
  p.Q.topLeftCorner(kDims, kDims).setIdentity();
  p.R = 0.1 * MatrixXd::Identity(kDims, kDims);
  p.target_m = VectorXd::Zero(kDims);
  p.disturbance = W_design;
  p.horizon = N;
  p.tightening_feedback = TighteningFeedback::hold;
  c.ing = build_vehicle_terminal(p);
  c.hover = hover_terminal(p.model, c.ing.models[0], p.limits, c.ing.disturbance, N, kMinBox);
  c.inf_margin = c.ing.tightening.position_margin_inf_m;
  const int q = static_cast<int>(W_applied.w_bar.size());
  for (int v = 0; v < (1 << q); ++v) {
    VectorXd s(q);
    for (int l = 0; l < q; ++l) s(l) = ((v >> l) & 1) ? 1.0 : -1.0;
    c.vertices.push_back(W_applied.D * s.cwiseProduct(W_applied.w_bar));
  }
  return c;
}

// Pass criterion settings: N ∈ {3, 5} × {W lag w̄ 0.1, W lag w̄ 0.3, position-only W 0.3}.
const std::vector<Config>& main_configs() {
  static const std::vector<Config> configs = [] {
    std::vector<Config> out;
    const AutopilotModel m = paper_model();
    for (int N : {3, 5}) {
      for (double w : {0.1, 0.3}) {
        const BoxDisturbance W = kick_lag_disturbance(m, w, kResidualP, kResidualV);
        out.push_back(make_config(
            "N=" + std::to_string(N) + " W lag w=" + std::to_string(w).substr(0, 3), N, W, W));
      }
      const BoxDisturbance P = position_disturbance(kDims, 0.3);
      out.push_back(make_config("N=" + std::to_string(N) + " W P w=0.3", N, P, P));
    }
    return out;
  }();
  return configs;
}

// Negative control (b): tightening and hover set designed for W lag without its velocity part.
const std::vector<Config>& no_velocity_configs() {
  static const std::vector<Config> configs = [] {
    std::vector<Config> out;
    const AutopilotModel m = paper_model();
    for (int N : {3, 5}) {
      const BoxDisturbance W = kick_lag_disturbance(m, 0.3, kResidualP, kResidualV);
      out.push_back(make_config("N=" + std::to_string(N) + " design W lag w=0.3 w/o velocity", N,
                                without_velocity(W), W));
    }
    return out;
  }();
  return configs;
}

// The lag state's settings: N ∈ {3, 5} × w̄ ∈ {0.15, 0.3} (1024 vertices of W per check).
const std::vector<Config>& lag_configs() {
  static const std::vector<Config> configs = [] {
    std::vector<Config> out;
    for (int N : {3, 5})
      for (double w : {0.15, 0.3}) {
        const BoxDisturbance W = lag_state_disturbance(w);
        out.push_back(
            make_config("N=" + std::to_string(N) + " lag state w=" + std::to_string(w).substr(0, 4),
                        N, W, W, lag_model()));
      }
    return out;
  }();
  return configs;
}

// The tube (robust_design.md §9.3): the lag state with case 3's feedback K = (−1.0, −0.45) at
// every tick; the model, W's kick response, the tightening, the hover set and the candidate all
// are the closed loop's.
AutopilotModel tube_model() {
  AutopilotModel m = lag_model();
  m.feedback_p = -1.0;
  m.feedback_v = -0.45;
  m.feedback_tick_s = kTick;
  return m;
}
const std::vector<Config>& tube_configs() {
  static const std::vector<Config> configs = [] {
    std::vector<Config> out;
    for (int N : {3, 5}) {
      const BoxDisturbance W = kick_residual_disturbance(tube_model(), kTick, 0.15, 1, 0.018, 0.044,
                                                         0.85);  // case3.yaml
      out.push_back(make_config("N=" + std::to_string(N) + " tube w=0.15", N, W, W, tube_model()));
    }
    return out;
  }();
  return configs;
}

// Negative control (e): the lag state's tightening and hover set designed without W's
// acceleration part, e applied with it.
const std::vector<Config>& no_acceleration_configs() {
  static const std::vector<Config> configs = [] {
    std::vector<Config> out;
    for (int N : {3, 5}) {
      const BoxDisturbance W = lag_state_disturbance(0.3);
      out.push_back(make_config("N=" + std::to_string(N) + " lag state w=0.3 w/o acceleration", N,
                                without_acceleration(W), W, lag_model()));
    }
    return out;
  }();
  return configs;
}

// How the problems deviate from production (the negative controls).
struct Variant {
  bool hover = true;      // false: hold_set = nullptr, nobody broadcasts a box (control (a))
  bool zero_box = false;  // hold_box_m = 0 on the leader's rows while S is the real one (c)
  // the neighbour rows at the own grid instants only (the formulation before the union grid,
  // which the test found a hole in: mechanisms M1, M2 above union_grid_neighbour_rows)
  bool own_grid_rows = false;
  // the test's own, independent implementation of the union-grid rows (union_grid_neighbour_rows,
  // the prototype the production rows were ported from), as a reference for them
  bool union_grid = false;
  // connectivity between the pair (robust_design.md A7): ≥ 0 switches the rows on for both
  // vehicles with d_com = the pair's start gap + 2 b + 2 m_N + connect_extra_m (binding: the
  // leader's target is 5-20 m away); one_sided_connect gives the rows to the wingman only (the
  // paper's rule, negative control (d))
  double connect_extra_m = -1.0;
  bool one_sided_connect = false;
};

// ---- the random instance

MpcObstacle rotated_box(int id, const Vector2d& center, double hx, double hy, double theta) {
  const Vector2d ex(std::cos(theta), std::sin(theta)), ey(-std::sin(theta), std::cos(theta));
  MpcObstacle o;
  o.id = id;
  o.A.resize(4, 2);
  o.b.resize(4);
  const Vector2d n[4] = {ex, -ex, ey, -ey};
  const double h[4] = {hx, hx, hy, hy};
  for (int f = 0; f < 4; ++f) {
    o.A.row(f) = n[f].transpose();
    o.b(f) = n[f].dot(center) + h[f];
  }
  return o;
}

// Center of a box (half-sides hx, hy, rotation theta) on the ray p + r u with face distance
// max_f (a_f'p − b_f) = dist from p (face_distance(), the reach filter's measure).
Vector2d place_at_face_distance(const Vector2d& p, const Vector2d& u, double dist, double hx,
                                double hy, double theta) {
  // with center = p + r u: a_f'p − b_f = −r a_f'u − h_f, increasing in r on the faces a_f'u < 0;
  // the max first reaches dist at the smallest of their r_f
  const MpcObstacle at0 = rotated_box(0, Vector2d::Zero(), hx, hy, theta);
  double r = INFINITY;
  for (int f = 0; f < 4; ++f) {
    const double au = at0.A.row(f).dot(u);
    if (au < -1e-12) r = std::min(r, (dist + at0.b(f)) / (-au));
  }
  return p + r * u;
}

bool box_clear(const std::vector<MpcObstacle>& obstacles, const VectorXd& c, double b) {
  for (const auto& o : obstacles) {
    bool ok = false;
    for (int f = 0; f < o.A.rows() && !ok; ++f)
      ok = o.A.row(f).dot(c) >= o.b(f) + kRadius + b * o.A.row(f).lpNorm<1>() + 1e-6;
    if (!ok) return false;
  }
  return true;
}

struct Instance {
  int id = 0;
  uint64_t seed = 0;
  VectorXd x0;      // leader [p; v]
  VectorXd target;  // leader's target
  std::vector<MpcObstacle> obstacles;
  bool aimed = false;          // the leader's velocity aimed at obstacle 0
  bool edge_obstacle = false;  // one more obstacle placed at the reach filter's edge
  VectorXd p_w;                // wingman at rest, its hover box c_w = p_w
  VectorXd slot;               // its formation separation L (from the leader)
  int wingman_vertex = 0;      // the vertex at which the wingman's tick-1 problem is solved
};

double reach_radius(const Config& c, const VectorXd& x0, double b_own) {
  // make_input's filter (problem_assembly.cc), uniform steps of kStep
  const double horizon_s = c.N * kStep;
  const double speed =
      std::max(kVmax, x0.segment(kDims, kDims).cwiseAbs().maxCoeff()) + kAmax * horizon_s;
  const double sd = std::sqrt(static_cast<double>(kDims));
  return speed * horizon_s * sd + kRadius + (c.inf_margin.back() + b_own) * sd + 1e-6;
}

// Draws instance `id` for setting c (seed kBaseSeed + id). Geometry draws that admit no wingman
// position are redrawn from the same generator (deterministic).
Instance draw_instance(int id, const Config& c) {
  Instance in;
  in.id = id;
  in.seed = kBaseSeed + static_cast<uint64_t>(id);
  std::mt19937_64 rng(in.seed);
  std::uniform_real_distribution<double> U01(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto U = [&](double a, double b) { return a + (b - a) * U01(rng); };
  const double b = c.hover.box_m;
  for (;;) {
    const Vector2d p0(U(-30, 30), U(-30, 30));
    in.obstacles.clear();
    const int n_obs = 1 + static_cast<int>(U01(rng) * 3.0) % 3;
    for (int o = 0; o < n_obs; ++o) {
      const double hx = U(0.5, 3.0), hy = U(0.5, 3.0), th = U(0.0, M_PI);
      const double ang = U(0.0, 2.0 * M_PI);
      const Vector2d u(std::cos(ang), std::sin(ang));
      in.obstacles.push_back(
          rotated_box(o, place_at_face_distance(p0, u, U(2.0, 8.0), hx, hy, th), hx, hy, th));
    }
    in.aimed = U01(rng) < 0.5;
    const double speed = U(0.0, 4.0);
    Vector2d dir;
    if (in.aimed) {
      const VectorXd centre = in.obstacles[0].A.transpose() * in.obstacles[0].b / 2.0;
      // (A'b / 2 is the center of a box with rows ±ex, ±ey: the h's cancel)
      dir = (centre - p0).normalized() + 0.3 * Vector2d(normal(rng), normal(rng));
    } else {
      dir = Vector2d(normal(rng), normal(rng));
    }
    dir.normalize();
    in.x0 = make_state(c.model, p0, speed * dir, VectorXd::Zero(kDims));
    // the target: behind obstacle 0 when aimed (through it), else anywhere 5-20 m away
    const double tdist = in.aimed ? U(10.0, 20.0) : U(5.0, 20.0);
    const Vector2d tdir = in.aimed ? dir : Vector2d(normal(rng), normal(rng)).normalized();
    in.target = (p0 + tdist * tdir).cwiseMax(-kWorkspace + 1.0).cwiseMin(kWorkspace - 1.0);
    // half of the draws: one more obstacle at the edge of the leader's reach filter, so that it
    // is dropped from some problems and kept in others
    in.edge_obstacle = U01(rng) < 0.5;
    if (in.edge_obstacle) {
      const double reach = reach_radius(c, in.x0, b);
      const double hx = U(0.5, 3.0), hy = U(0.5, 3.0), th = U(0.0, M_PI);
      const double ang = U(0.0, 2.0 * M_PI);
      const Vector2d u(std::cos(ang), std::sin(ang));
      in.obstacles.push_back(rotated_box(
          n_obs, place_at_face_distance(p0, u, reach + U(-1.0, 1.0), hx, hy, th), hx, hy, th));
    }
    // the leader clear of the inflated obstacles (always: they are ≥ 2 m away)
    bool clear = true;
    for (const auto& o : in.obstacles)
      clear = clear && face_distance(o.A, o.b, in.x0.head(kDims)) >= kRadius + 0.5;
    // the wingman at rest, its box clear of the obstacles and of the leader (A8)
    bool placed = false;
    for (int k = 0; k < 100 && clear && !placed; ++k) {
      const double ang = U(0.0, 2.0 * M_PI);
      const Vector2d u(std::cos(ang), std::sin(ang));
      const double r = kDsafe + 2.0 * b + U(0.1, 3.0);
      const Vector2d pw = p0 + r * u / u.cwiseAbs().maxCoeff();
      if ((pw.array().abs() > kWorkspace - b).any()) continue;
      if (!box_clear(in.obstacles, pw, b)) continue;
      in.p_w = pw;
      // a slot closer than the boxes allow: the wingman presses against the leader's plan/box
      in.slot = (pw - p0) * U(0.5, 1.0);
      placed = true;
    }
    if (placed) break;
  }
  in.wingman_vertex = static_cast<int>(rng() % c.vertices.size());
  // the lag state: the leader's acceleration anywhere within ±a_max/2 (drawn last, so that the
  // [p; v] settings draw the instances they always drew)
  if (c.model.has_lag())
    for (int a = 0; a < kDims; ++a) in.x0(2 * kDims + a) = U(-0.5 * kAmax, 0.5 * kAmax);
  return in;
}

// ---- plans and problems as the production controller fills them

// The wingman's initial plan: made at tick −1 (one tick before the leader's first update), at rest
// at p_w with the hold law, its box p_w ± b.
Plan initial_hold_plan(const Config& c, const Variant& v, const VectorXd& p_w) {
  Plan p;
  p.vehicle = 1;
  p.start_tick = -1;
  p.tick_s = kTick;
  const VectorXd x = rest_state(c.model, p_w);
  for (int t = 0; t <= c.N; ++t) {
    p.t_ticks.push_back(t * kStepTicks);
    p.x.push_back(x);
    if (t < c.N) p.u.push_back(p_w);
  }
  p.terminal_point_m = p_w;
  p.terminal_A_cl = c.ing.models[0].A;
  p.terminal_c = c.ing.models[0].B * p_w;
  p.terminal_step_ticks = kStepTicks;
  if (v.hover) p.hold_box_m = c.hover.box_m;
  return p;
}

// make_plan with the hover ingredient (robust): tail "hold u_{N−1}", box u_{N−1} ± b.
Plan make_plan(const Config& c, const Variant& v, int vehicle, int64_t tick, const MpcSolution& s) {
  Plan p;
  p.vehicle = vehicle;
  p.start_tick = tick;
  p.tick_s = kTick;
  for (int t = 0; t <= c.N; ++t) p.t_ticks.push_back(t * kStepTicks);
  p.x = s.x;
  p.u = s.u;
  p.cost = s.cost;
  p.terminal_point_m = s.u.back();
  p.terminal_A_cl = c.ing.models[0].A;
  p.terminal_c = c.ing.models[0].B * s.u.back();
  p.terminal_step_ticks = kStepTicks;
  if (v.hover) p.hold_box_m = c.hover.box_m;
  return p;
}

struct Agent {
  int vehicle = 0;
  double d_com_m = -1.0;              // > 0: connectivity rows with the other vehicle (Variant)
  const Plan* leader_plan = nullptr;  // wingman: its reference is this plan + slot
  VectorXd target, slot;
};

VehicleMpcInput make_input(const Config& c, const Variant& v, const Agent& me, int64_t tick,
                           const VectorXd& x0, const Plan& other,
                           const std::vector<MpcObstacle>& obstacles) {
  const int N = c.N, d = kDims;
  std::vector<double> times;
  for (int t = 0; t <= N; ++t) times.push_back(static_cast<double>(tick + t * kStepTicks));
  VehicleMpcInput in;
  in.vehicle = me.vehicle;
  in.model = c.model;
  for (int t = 0; t < N; ++t) in.steps.push_back(c.ing.models[0]);
  in.stage = c.ing.constraints;
  in.tightening = &c.ing.tightening;
  in.x0 = x0;
  in.Q = MatrixXd::Identity(d, d);
  in.R = 0.1 * MatrixXd::Identity(d, d);
  in.P = c.ing.cost.P[static_cast<size_t>(N) % c.ing.cost.P.size()];
  in.d_safe_m = kDsafe;
  in.radius_m = kRadius;
  in.inter_sample = true;  // as case 3
  in.x_e = VectorXd::Zero(c.model.state_size());
  if (me.leader_plan == nullptr) {
    for (int t = 0; t < N; ++t) {
      in.p_ref.push_back(me.target);
      in.u_ref.push_back(me.target);
    }
    in.x_e.head(d) = me.target;
  } else {
    for (int t = 0; t < N; ++t) {
      const VectorXd r = sample_position(*me.leader_plan, times[static_cast<size_t>(t)]) + me.slot;
      in.p_ref.push_back(r);
      in.u_ref.push_back(r);
    }
    in.x_e.head(d) = sample_position(*me.leader_plan, times[static_cast<size_t>(N)]) + me.slot;
  }
  const bool hover = v.hover && c.hover.exists;
  const double b_own = hover ? c.hover.box_m : 0.0;
  // the other vehicle (always a neighbour here, A5), its margins and box
  {
    // production's own function (controller/neighbours.h), as make_input calls it
    MpcNeighbour n = neighbour_from_plan(other, c.inf_margin, times, hover, !v.own_grid_rows);
    n.avoid = true;
    // A7: connectivity only as an always-on pair constraint (Variant::connect_extra_m)
    n.connect = me.d_com_m > 0.0 && !(v.one_sided_connect && me.leader_plan == nullptr);
    in.d_com_m = me.d_com_m > 0.0 ? me.d_com_m : in.d_com_m;
    in.neighbours.push_back(std::move(n));
  }
  // obstacles within reach (make_input's filter, + b·√d for the hover box rows)
  const double reach = reach_radius(c, x0, b_own);
  for (const auto& o : obstacles)
    if (face_distance(o.A, o.b, x0.head(d)) <= reach) in.obstacles.push_back(o);
  const double slack = (kAmax + in.model.kd_per_s * kVmax) / in.model.kp_per_s2 + 1.0;
  in.u_lb = VectorXd::Constant(static_cast<Eigen::Index>(d) * N, -kWorkspace - slack);
  in.u_ub = VectorXd::Constant(static_cast<Eigen::Index>(d) * N, kWorkspace + slack);
  if (hover) {
    in.hold_set = &c.hover.set;
    in.hold_box_m = v.zero_box ? 0.0 : b_own;
    in.hold_lo_m = VectorXd::Constant(d, -kWorkspace + b_own);
    in.hold_hi_m = VectorXd::Constant(d, kWorkspace - b_own);
  }
  return in;
}

// ---- prototype of the proposed fix for the neighbour rows under multiplexing (σ = (1, 2))
//
// Today the neighbour rows are evaluated at this vehicle's grid instants only, against the
// neighbour's plan linearly interpolated there, with the neighbour's margin rounded up to its next
// grid point, and the inter-sample alternative "one axis-side at both ends of [t−1, t]". With
// offset grids the neighbour's next candidate is checked at ITS instants, which lie inside this
// vehicle's segments:
//  (M1) this plan switches its axis-side at one of its grid points inside the neighbour's segment
//       [τ_j, τ_j+1]: the neighbour's candidate has no side that holds at both ends of it
//       (ReducedOffsetGridSideSwitch: short by 0.026 m);
//  (M2) the neighbour reserved clearance at its instants against this plan's chord between two
//       samples, but this plan has a kink at its own grid point inside that chord, and the margins
//       are rounded up to the next grid point where the candidate argument needs them linear
//       (with decreasing margin increments rounding reserves too little at the instants in
//       between): short by 0.006-0.04 m on the leader's tick-2 candidate.
// The fix prototyped here: rows at the union of both grids (this vehicle's position and margin
// linearly interpolated between its grid points, the neighbour's position and margin likewise
// between its grid points, its box (c_j, b_j) after its horizon), one inter-sample disjunction per
// union segment. Then every instant a later problem checks is an instant of the problem that
// reserved it (the new union grid is a subset of the one the neighbour used), positions and
// margins are linear between those instants, the candidate's deviation at an instant is the same
// interpolation of the per-step deviations as the margin decrease, and the candidate keeps the
// side of the enclosing segment. (Interpolating the margins is essential: with the neighbour's
// margin rounded up as today, the union grid alone still failed on 17 of 1000 instances.)
double lerp_margin(const std::vector<double>& m, const std::vector<int64_t>& grid, double rel) {
  if (m.empty()) return 0.0;
  if (rel <= 0.0) return m.front();
  for (size_t s = 0; s + 1 < grid.size(); ++s) {
    const double a = static_cast<double>(grid[s]), b = static_cast<double>(grid[s + 1]);
    if (rel <= b + 1e-9) {
      const double w = std::clamp((rel - a) / (b - a), 0.0, 1.0);
      return (1.0 - w) * m[std::min(s, m.size() - 1)] + w * m[std::min(s + 1, m.size() - 1)];
    }
  }
  return m.back();
}

void union_grid_neighbour_rows(const Config& c, const VehicleMpcInput& in, int64_t tick,
                               const Plan& other, MpcBuild* b) {
  const int N = c.N, d = kDims, n = d * N;
  // drop today's per-step neighbour disjunctions (the box rows, neighbour_terminal, stay)
  {
    MpcBuild kept = *b;
    kept.problem.disjunctions.clear();
    kept.keys.clear();
    kept.alternative_ids.clear();
    for (size_t k = 0; k < b->keys.size(); ++k) {
      if (b->keys[k].kind == DisjunctionKind::neighbour) continue;
      kept.problem.disjunctions.push_back(b->problem.disjunctions[k]);
      kept.keys.push_back(b->keys[k]);
      kept.alternative_ids.push_back(b->alternative_ids[k]);
    }
    *b = std::move(kept);
  }
  std::vector<double> own;  // own grid, absolute ticks
  for (int t = 0; t <= N; ++t) own.push_back(static_cast<double>(tick + t * kStepTicks));
  std::vector<double> inst = own;
  for (int64_t g : other.t_ticks) {
    const double a = static_cast<double>(other.start_tick + g);
    if (a > own.front() + 1e-9 && a < own.back() - 1e-9) inst.push_back(a);
  }
  std::sort(inst.begin(), inst.end());
  inst.erase(std::unique(inst.begin(), inst.end(),
                         [](double x, double y) { return std::abs(x - y) < 1e-9; }),
             inst.end());
  auto own_pos = [&](int t, MatrixXd* G, VectorXd* g) {
    *G = MatrixXd::Zero(d, n);
    if (t == 0) {
      *g = in.x0.head(d);
      return;
    }
    const int nx = in.model.state_size();
    *G = b->Gamma.block(static_cast<Eigen::Index>(t - 1) * nx, 0, d, n);
    *g = b->Phi.block(static_cast<Eigen::Index>(t - 1) * nx, 0, d, nx) * in.x0;
  };
  const bool j_box = other.hold_box_m >= 0.0 && other.terminal_point_m.size() == d;
  struct At {
    MatrixXd G;
    VectorXd g, q;
    double bound = 0.0;
    bool fixed = false;
  };
  std::vector<At> at;
  for (double g : inst) {
    int k = 0;
    while (k + 1 < N && own[static_cast<size_t>(k) + 1] < g - 1e-9) ++k;
    const double w = std::clamp((g - own[static_cast<size_t>(k)]) /
                                    (own[static_cast<size_t>(k) + 1] - own[static_cast<size_t>(k)]),
                                0.0, 1.0);
    MatrixXd G0, G1;
    VectorXd g0, g1;
    own_pos(k, &G0, &g0);
    own_pos(k + 1, &G1, &g1);
    At a;
    a.G = (1.0 - w) * G0 + w * G1;
    a.g = (1.0 - w) * g0 + w * g1;
    a.fixed = g <= own.front() + 1e-9;
    const double m_own = (1.0 - w) * c.inf_margin[static_cast<size_t>(k)] +
                         w * c.inf_margin[static_cast<size_t>(k) + 1];
    double m_j;
    if (j_box && g > static_cast<double>(other.end_tick()) + 1e-9) {
      a.q = other.terminal_point_m;
      m_j = other.hold_box_m;
    } else {
      a.q = sample_position(other, g);
      m_j = lerp_margin(c.inf_margin, other.t_ticks, g - static_cast<double>(other.start_tick));
    }
    a.bound = in.d_safe_m + m_own + m_j;
    at.push_back(std::move(a));
  }
  for (size_t s = 0; s + 1 < at.size(); ++s) {
    solver::Disjunction dj;
    std::vector<int> ids;
    for (int ax = 0; ax < d; ++ax)
      for (int sg : {1, -1}) {
        // sg (p_i,a − q_a) ≥ bound  ⇔  −sg G_a z ≤ −bound + sg (g_a − q_a)
        std::vector<const At*> ends;
        if (at[s].fixed) {
          if (sg * (at[s].g(ax) - at[s].q(ax)) < at[s].bound - 1e-9) continue;  // fails at p_0
        } else {
          ends.push_back(&at[s]);
        }
        ends.push_back(&at[s + 1]);
        solver::LinearRows alt;
        alt.A.resize(static_cast<Eigen::Index>(ends.size()), n);
        alt.b.resize(static_cast<Eigen::Index>(ends.size()));
        for (size_t e = 0; e < ends.size(); ++e) {
          alt.A.row(static_cast<Eigen::Index>(e)) = -sg * ends[e]->G.row(ax);
          alt.b(static_cast<Eigen::Index>(e)) =
              -ends[e]->bound + sg * (ends[e]->g(ax) - ends[e]->q(ax));
        }
        dj.alternatives.push_back(alt);
        ids.push_back(2 * ax + (sg < 0 ? 1 : 0));
      }
    if (dj.alternatives.empty()) {  // too close at p_0: the far end only, any side
      for (int ax = 0; ax < d; ++ax)
        for (int sg : {1, -1}) {
          solver::LinearRows alt;
          alt.A = -sg * at[s + 1].G.row(ax);
          alt.b =
              VectorXd::Constant(1, -at[s + 1].bound + sg * (at[s + 1].g(ax) - at[s + 1].q(ax)));
          dj.alternatives.push_back(alt);
          ids.push_back(2 * ax + (sg < 0 ? 1 : 0));
        }
    }
    dj.label = "vehicle " + std::to_string(in.vehicle) + " neighbour " +
               std::to_string(other.vehicle) + " union segment [" + std::to_string(inst[s]) + ", " +
               std::to_string(inst[s + 1]) + "]";
    b->problem.disjunctions.push_back(std::move(dj));
    b->keys.push_back({DisjunctionKind::neighbour, other.vehicle, static_cast<int>(s) + 1, -1});
    b->alternative_ids.push_back(std::move(ids));
  }
}

// build_vehicle_mpc, or with the prototype's neighbour rows
MpcBuild build(const Config& c, const Variant& v, const VehicleMpcInput& in, int64_t tick,
               const Plan& other) {
  MpcBuild b = build_vehicle_mpc(in);
  if (v.union_grid) union_grid_neighbour_rows(c, in, tick, other, &b);
  return b;
}

// solve_vehicle_mpc, or the same steps on the prototype's problem (no warm start)
MpcSolution solve(const Config& c, const Variant& v, const VehicleMpcInput& in, int64_t tick,
                  const Plan& other, solver::MiqpSolver& bnb,
                  const std::vector<DisjunctionChoice>& previous, const VectorXd* candidate) {
  const solver::MiqpSettings st = default_mpc_solver_settings();
  if (!v.union_grid) return solve_vehicle_mpc(in, bnb, st, previous, 1, candidate);
  const MpcBuild b = build(c, v, in, tick, other);
  solver::MiqpResult r = bnb.solve(b.problem, st, {});
  MpcSolution sol;
  sol.status = r.status;
  sol.nodes = r.nodes;
  sol.solve_time_s = r.solve_time_s;
  if (!solver::has_solution(r.status) && candidate != nullptr &&
      solver::check_solution(b.problem, *candidate, st.feasibility_tol).feasible) {
    r.z = *candidate;
    r.objective = solver::objective_value(b.problem, r.z);
    sol.status = solver::MiqpStatus::node_limit;
    sol.from_candidate = true;
  }
  if (!solver::has_solution(sol.status)) {
    sol.cost = INFINITY;
    return sol;
  }
  sol.cost = r.objective;
  sol.U = r.z;
  const int d = kDims;
  const VectorXd X = b.Phi * in.x0 + b.Gamma * r.z;
  sol.x.push_back(in.x0);
  const int nx = c.model.state_size();
  for (int t = 1; t <= c.N; ++t)
    sol.x.push_back(X.segment(static_cast<Eigen::Index>(t - 1) * nx, nx));
  for (int t = 0; t < c.N; ++t) sol.u.push_back(r.z.segment(static_cast<Eigen::Index>(t) * d, d));
  return sol;
}

// Names an inequality row of build_vehicle_mpc (add_stage_rows' order: per t the stage rows,
// then the hover set S and the box on c); disjunctions carry their own labels.
std::string describe(const VehicleMpcInput& in, const std::string& worst) {
  const std::string key = "inequalities row ";
  if (worst.rfind(key, 0) != 0) return worst;
  int r = std::stoi(worst.substr(key.size()));
  const StageConstraints& sc = in.stage;
  const int N = static_cast<int>(in.steps.size());
  for (int t = 0; t <= N; ++t)
    for (int k = 0; k < sc.h.size(); ++k) {
      const bool has_u = sc.Gu.row(k).cwiseAbs().maxCoeff() > 0.0;
      if ((t == N && has_u) || (t == 0 && !has_u)) continue;
      if (r-- == 0) {
        const char* kind = k < sc.velocity_rows                          ? "velocity"
                           : k < sc.velocity_rows + sc.acceleration_rows ? "acceleration"
                                                                         : "workspace";
        return worst + " (" + kind + " row " + std::to_string(k) + " t=" + std::to_string(t) + ")";
      }
    }
  const int s_rows = in.hold_set ? static_cast<int>(in.hold_set->A.rows()) : 0;
  if (r < s_rows) return worst + " (hover set S row " + std::to_string(r) + ")";
  r -= s_rows;
  if (in.hold_set && r < 2 * kDims) return worst + " (hover box c in workspace ± b)";
  return worst + " (other row)";
}

// The row family of a failure (for the counts): "obstacle t=", "hover box", ...
std::string family(const std::string& described) {
  for (const char* k : {"hover box", "segment", "obstacle", "neighbour", "terminal", "velocity",
                        "acceleration", "workspace", "hover set"})
    if (described.find(k) != std::string::npos) return k;
  return described;
}

struct Failure {
  int instance = 0;
  uint64_t seed = 0;
  std::string round, row;
  int vertex = 0;
  double violation = 0.0;
};

struct Counts {
  int drawn = 0, solved = 0, skipped_infeasible = 0, skipped_no_point = 0;
  long vertex_checks = 0, failed_checks = 0;
  int failed_instances = 0, failed_aimed = 0, aimed = 0;
  int wingman_solves = 0, wingman_no_solution = 0;
  int incumbent_checks = 0, incumbent_worse = 0, next_no_solution = 0;
  long obstacle_set_grew = 0;  // vertex problems with an obstacle the first problem had filtered
  std::map<std::string, long> rows;
  std::vector<Failure> failures;
  std::vector<double> solve_time_s;
  std::map<int, std::vector<double>> solve_time_by_N;
  std::vector<int64_t> nodes;
  std::map<std::string, long> round_failures, round_checks;
  std::map<std::string, double> round_worst;
  void fail(const Instance& I, const std::string& round, int vertex, const VehicleMpcInput& in,
            const solver::SolutionCheck& chk) {
    ++failed_checks;
    ++round_failures[round];
    round_worst[round] = std::max(round_worst[round], chk.worst_violation);
    const std::string row = describe(in, chk.worst_constraint);
    ++rows[round + ": " + family(row)];
    // one entry per (instance, round): its worst vertex
    for (auto& f : failures)
      if (f.instance == I.id && f.round == round) {
        if (chk.worst_violation > f.violation)
          f = {I.id, I.seed, round, row, vertex, chk.worst_violation};
        return;
      }
    if (failures.size() < 8)
      failures.push_back({I.id, I.seed, round, row, vertex, chk.worst_violation});
  }
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = std::ceil(q * static_cast<double>(v.size())) - 1.0;
  return v[static_cast<size_t>(std::clamp(pos, 0.0, static_cast<double>(v.size() - 1)))];
}

constexpr const char* kRound1 = "leader tick 2, wingman unchanged";

// One instance: leader at tick 0, its candidate at tick 2 against the wingman's unchanged plan for
// every vertex of W (round 1); with `wingman_turn` also the wingman at tick 1 (its candidate for
// every vertex, then a solve at one vertex) and the leader's candidate at tick 2 against the
// wingman's new plan for every vertex (round 2).
// NOLINTNEXTLINE(readability-function-size): the rounds of one instance in the order §5 gives them
void run_instance(const Config& c, const Variant& v, const Instance& I, bool wingman_turn,
                  bool incumbent_check, solver::MiqpSolver& bnb, Counts* n) {
  ++n->drawn;
  const Plan w0 = initial_hold_plan(c, v, I.p_w);
  Agent leader;
  leader.vehicle = 0;
  leader.target = I.target;
  const double d_com = v.connect_extra_m < 0.0 ? -1.0
                                               : (I.x0.head(kDims) - I.p_w).cwiseAbs().maxCoeff() +
                                                     2.0 * c.hover.box_m +
                                                     2.0 * c.inf_margin.back() + v.connect_extra_m;
  leader.d_com_m = d_com;
  const VehicleMpcInput in0 = make_input(c, v, leader, 0, I.x0, w0, I.obstacles);
  const MpcSolution s0 = solve(c, v, in0, 0, w0, bnb, {}, nullptr);
  if (s0.status == solver::MiqpStatus::infeasible) {
    ++n->skipped_infeasible;
    return;
  }
  if (!solver::has_solution(s0.status)) {
    ++n->skipped_no_point;
    return;
  }
  ++n->solved;
  n->aimed += I.aimed ? 1 : 0;
  n->solve_time_s.push_back(s0.solve_time_s);
  n->solve_time_by_N[c.N].push_back(s0.solve_time_s);
  n->nodes.push_back(s0.nodes);
  const Plan l0 = make_plan(c, v, 0, 0, s0);
  const VectorXd z = shifted_candidate(s0.u);
  std::vector<int> ids0;
  for (const auto& o : in0.obstacles) ids0.push_back(o.id);
  bool failed = false;

  // the wingman's turn at tick 1: its candidate (the hold plan shifted) for every vertex, then
  // its solve at one vertex against the leader's new plan and box
  Plan w1;
  bool have_w1 = false;
  if (wingman_turn) {
    Agent wing;
    wing.vehicle = 1;
    wing.leader_plan = &l0;
    wing.slot = I.slot;
    wing.d_com_m = d_com;
    const VectorXd zw = shifted_candidate(w0.u);
    const VectorXd xw_pred = w0.x[1];
    for (size_t k = 0; k < c.vertices.size(); ++k) {
      const VehicleMpcInput inw =
          make_input(c, v, wing, 1, xw_pred + c.vertices[k], l0, I.obstacles);
      const solver::SolutionCheck chk =
          solver::check_solution(build(c, v, inw, 1, l0).problem, zw, kCheckTol);
      ++n->vertex_checks;
      ++n->round_checks["wingman tick 1"];
      if (!chk.feasible) {
        failed = true;
        n->fail(I, "wingman tick 1", static_cast<int>(k), inw, chk);
      }
    }
    const VehicleMpcInput inw =
        make_input(c, v, wing, 1, xw_pred + c.vertices[static_cast<size_t>(I.wingman_vertex)], l0,
                   I.obstacles);
    const MpcSolution sw = solve(c, v, inw, 1, l0, bnb, {}, &zw);
    ++n->wingman_solves;
    if (solver::has_solution(sw.status)) {
      w1 = make_plan(c, v, 1, 1, sw);
      have_w1 = true;
    } else {
      ++n->wingman_no_solution;
    }
  }

  // the leader at tick 2, for every vertex: round 1 with the wingman's plan unchanged, round 2
  // with the wingman's tick-1 plan
  const VectorXd x1_pred = s0.x[1];
  Plan l2;
  bool have_l2 = false;
  for (size_t k = 0; k < c.vertices.size(); ++k) {
    const VectorXd x1 = x1_pred + c.vertices[k];
    const VehicleMpcInput in1 = make_input(c, v, leader, 2, x1, w0, I.obstacles);
    for (const auto& o : in1.obstacles)
      if (std::find(ids0.begin(), ids0.end(), o.id) == ids0.end()) {
        ++n->obstacle_set_grew;
        break;
      }
    const MpcBuild b1 = build(c, v, in1, 2, w0);
    const solver::SolutionCheck chk = solver::check_solution(b1.problem, z, kCheckTol);
    ++n->vertex_checks;
    ++n->round_checks[kRound1];
    if (!chk.feasible) {
      failed = true;
      n->fail(I, kRound1, static_cast<int>(k), in1, chk);
    }
    if (have_w1) {
      const VehicleMpcInput in2 = make_input(c, v, leader, 2, x1, w1, I.obstacles);
      const solver::SolutionCheck chk2 =
          solver::check_solution(build(c, v, in2, 2, w1).problem, z, kCheckTol);
      ++n->vertex_checks;
      ++n->round_checks["leader tick 2, wingman's new plan"];
      if (!chk2.feasible) {
        failed = true;
        n->fail(I, "leader tick 2, wingman's new plan", static_cast<int>(k), in2, chk2);
      }
    }
    // the candidate is an incumbent: the next problem's optimum is no worse (all-plus vertex;
    // with the wingman's plan unchanged and, when it has one, with its tick-1 plan, whose
    // solution is the leader's tick-2 plan the wingman meets at tick 3)
    if (incumbent_check && k + 1 == c.vertices.size()) {
      for (const Plan* wnext : {&w0, have_w1 ? static_cast<const Plan*>(&w1) : nullptr}) {
        if (wnext == nullptr) continue;
        const VehicleMpcInput inn = make_input(c, v, leader, 2, x1, *wnext, I.obstacles);
        const MpcBuild bn = build(c, v, inn, 2, *wnext);
        const double cand = solver::objective_value(bn.problem, z);
        const bool cand_ok = solver::check_solution(bn.problem, z, kCheckTol).feasible;
        const MpcSolution sn = solve(c, v, inn, 2, *wnext, bnb, s0.choices, &z);
        ++n->incumbent_checks;
        if (!solver::has_solution(sn.status)) {
          ++n->next_no_solution;
          std::printf(
              "  instance %d (seed %llu): next problem without a solution (%s), candidate %s\n",
              I.id, static_cast<unsigned long long>(I.seed), solver::to_string(sn.status),
              cand_ok ? "feasible" : "infeasible");
          continue;
        }
        if (cand_ok && sn.cost > cand + 1e-9 * std::max(1.0, std::abs(cand)) + 1e-9) {
          ++n->incumbent_worse;
          std::printf("  instance %d (seed %llu): next objective %.12g > candidate %.12g (%s)\n",
                      I.id, static_cast<unsigned long long>(I.seed), sn.cost, cand,
                      solver::to_string(sn.status));
        }
        if (wnext == &w1) {
          l2 = make_plan(c, v, 0, 2, sn);
          have_l2 = true;
        }
      }
    }
  }
  // the wingman again at tick 3: its shifted tick-1 plan against the leader's tick-2 plan (the
  // all-plus vertex's solve), for every vertex of its own disturbance
  if (have_w1 && have_l2) {
    Agent wing;
    wing.vehicle = 1;
    wing.leader_plan = &l2;
    wing.slot = I.slot;
    wing.d_com_m = d_com;
    const VectorXd zw = shifted_candidate(w1.u);
    for (size_t k = 0; k < c.vertices.size(); ++k) {
      const VehicleMpcInput inw =
          make_input(c, v, wing, 3, w1.x[1] + c.vertices[k], l2, I.obstacles);
      const solver::SolutionCheck chk =
          solver::check_solution(build(c, v, inw, 3, l2).problem, zw, kCheckTol);
      ++n->vertex_checks;
      ++n->round_checks["wingman tick 3"];
      if (!chk.feasible) {
        failed = true;
        n->fail(I, "wingman tick 3", static_cast<int>(k), inw, chk);
      }
    }
  }
  if (failed) {
    ++n->failed_instances;
    n->failed_aimed += I.aimed ? 1 : 0;
  }
}

void print_counts(const char* title, const Counts& n) {
  std::printf(
      "%s: %d instances drawn, %d solved (%d aimed at an obstacle), skipped: %d first problems "
      "infeasible, %d without a point; %ld vertex checks, %ld failed, on %d instances (%d aimed)\n",
      title, n.drawn, n.solved, n.aimed, n.skipped_infeasible, n.skipped_no_point, n.vertex_checks,
      n.failed_checks, n.failed_instances, n.failed_aimed);
  if (n.wingman_solves > 0)
    std::printf("  wingman tick-1 solves: %d, without a solution: %d\n", n.wingman_solves,
                n.wingman_no_solution);
  if (n.incumbent_checks > 0)
    std::printf(
        "  next-problem solves: %d, without a solution: %d, objective above the candidate: %d\n",
        n.incumbent_checks, n.next_no_solution, n.incumbent_worse);
  std::printf("  vertex problems that kept an obstacle the first problem had filtered out: %ld\n",
              n.obstacle_set_grew);
  for (const auto& [round, checks] : n.round_checks) {
    auto f = n.round_failures.find(round);
    const long failed = f == n.round_failures.end() ? 0 : f->second;
    std::printf("  %s: %ld vertex checks, %ld failed", round.c_str(), checks, failed);
    if (failed > 0) std::printf(" (worst violation %.4f m)", n.round_worst.at(round));
    std::printf("\n");
  }
  for (const auto& [row, count] : n.rows)
    std::printf("  failed rows: %s: %ld\n", row.c_str(), count);
  for (const auto& f : n.failures)
    std::printf("  e.g. instance %d (seed %llu), %s, vertex %d: %s, violation %.3g\n", f.instance,
                static_cast<unsigned long long>(f.seed), f.round.c_str(), f.vertex, f.row.c_str(),
                f.violation);
  if (!n.solve_time_s.empty()) {
    std::vector<double> nodes(n.nodes.begin(), n.nodes.end());
    std::printf(
        "  first solves: solve_time_s median %.3g ms, p99 %.3g ms, max %.3g ms; nodes median %.0f, "
        "p99 %.0f, max %.0f\n",
        1e3 * percentile(n.solve_time_s, 0.5), 1e3 * percentile(n.solve_time_s, 0.99),
        1e3 * percentile(n.solve_time_s, 1.0), percentile(nodes, 0.5), percentile(nodes, 0.99),
        percentile(nodes, 1.0));
    for (const auto& [N, t] : n.solve_time_by_N)
      std::printf("    N = %d: %zu solves, median %.3g ms, p99 %.3g ms\n", N, t.size(),
                  1e3 * percentile(t, 0.5), 1e3 * percentile(t, 0.99));
  }
}

void print_config(const Config& c) {
  std::printf("  %s: hover set %s, b = %.3f m (b_min %.3f), S %ld rows, m^p_t (inf) =",
              c.name.c_str(), c.hover.exists ? "exists" : "EMPTY", c.hover.box_m, c.hover.box_min_m,
              static_cast<long>(c.hover.set.A.rows()));
  for (double m : c.inf_margin) std::printf(" %.3f", m);
  std::printf("\n");
}

// Runs `count` solved instances over the settings (instance k uses configs[k % size]), drawing
// from instance `first` on (the slow label's slices start past the default tests' instances).
Counts run_suite(const std::vector<Config>& configs, const Variant& v, int count, bool wingman_turn,
                 bool incumbent_check, bool aimed_only = false, int first = 0) {
  auto bnb = solver::make_branch_and_bound_solver();
  Counts n;
  for (int k = first; n.solved < count; ++k) {
    const Config& c = configs[static_cast<size_t>(k) % configs.size()];
    const Instance I = draw_instance(k, c);
    if (aimed_only && !I.aimed) continue;
    run_instance(c, v, I, wingman_turn, incumbent_check, *bnb, &n);
  }
  return n;
}

// The instance count of the default tests: `count`, or SKEIN_RF_INSTANCES (≥ 20) when set — the
// sanitizer job (scripts/sanitize.sh) sets 20, since under ASan one instance costs ~1.7 s; the
// Release suite and the slow label always run the full counts.
int instances(int count) {
  const char* env = std::getenv("SKEIN_RF_INSTANCES");
  if (env == nullptr) return count;
  const int n = std::atoi(env);
  return n >= 20 ? std::min(n, count) : count;
}

long failures_in(const Counts& n, const std::string& round) {
  auto it = n.round_failures.find(round);
  return it == n.round_failures.end() ? 0 : it->second;
}

void candidate_feasible_over(int count, const std::vector<Config>& configs = main_configs(),
                             const char* label = "hover ingredient on", int first = 0) {
  const Counts n = run_suite(configs, Variant{}, count, /*wingman_turn=*/true,
                             /*incumbent_check=*/true, /*aimed_only=*/false, first);
  print_counts(label, n);
  EXPECT_GE(n.solved, count);
  // the one-vehicle argument (the other's plan unchanged)
  EXPECT_EQ(failures_in(n, kRound1), 0);
  // the multiplexed rounds (σ = (1, 2)): with the neighbour rows at the own grid only there was a
  // hole (M1/M2 above union_grid_neighbour_rows); the union-grid rows close it
  EXPECT_EQ(n.failed_checks - failures_in(n, kRound1), 0)
      << "candidate infeasible after the other vehicle replanned: neighbour rows on offset grids";
  EXPECT_EQ(n.wingman_no_solution, 0);
  EXPECT_EQ(n.next_no_solution, 0);
  EXPECT_EQ(n.incumbent_worse, 0);
}

// Connectivity as an always-on pair constraint on both vehicles (robust_design.md A7, the
// controller's plans_within_range latch): the candidates stay feasible; control (d), the rows on
// the wingman only (the paper's rule), fails: the leader runs away from the wingman's candidate.
void connectivity_over(int count, bool with_control, int first = 0) {
  Variant v;
  v.connect_extra_m = 1.0;
  const Counts n = run_suite(main_configs(), v, count, true, true, false, first);
  print_counts("connectivity on both sides (d_com = gap + 2b + 2m_N + 1 m)", n);
  EXPECT_GE(n.solved, count / 2);
  EXPECT_EQ(n.failed_checks, 0);
  EXPECT_EQ(n.wingman_no_solution, 0);
  EXPECT_EQ(n.next_no_solution, 0);
  if (!with_control) return;
  v.one_sided_connect = true;
  const Counts one = run_suite(main_configs(), v, count, true, true);
  print_counts("control (d): connectivity rows on the wingman only", one);
  EXPECT_GT(one.failed_instances, 0);
}

// The test's independent implementation of the union-grid rows (union_grid_neighbour_rows) on the
// same instances: the same verdict as production's.
void union_grid_over(int count, int first = 0) {
  Variant v;
  v.union_grid = true;
  const Counts n = run_suite(main_configs(), v, count, true, true, false, first);
  print_counts("prototype: neighbour rows on the union grid", n);
  EXPECT_EQ(n.failed_checks, 0);
  EXPECT_EQ(n.wingman_no_solution, 0);
  EXPECT_EQ(n.next_no_solution, 0);
  EXPECT_EQ(n.incumbent_worse, 0);
}

}  // namespace
}  // namespace skein::controller
