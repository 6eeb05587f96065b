// The recursive-feasibility argument on the controller's model (issue 10, deliverable 4): the
// shifted candidate completed by the hover law is a feasible point of the next problem at every
// vertex of W, with 1000-instance versions in recursive_feasibility_slow_test.cc. The instance
// generator, the rounds and the negative controls are in recursive_feasibility_support.h.
#include "tests/controller/recursive_feasibility_support.h"

namespace skein::controller {
namespace {

TEST(RecursiveFeasibility, DisturbanceAndIngredientsMatchTheDesignStudy) {
  // k = e^{A_c τ}[1; 0] = [0.9819; −0.3433] (robust_design.md §1.1)
  const Vector2d k = kick_one_tick_late(paper_model());
  EXPECT_NEAR(k(0), 0.9819, 1e-4);
  EXPECT_NEAR(k(1), -0.3433, 1e-4);
  // W lag at w̄ = 0.3: box hull per axis |e_p| ≤ 0.318 m, |e_v| ≤ 0.211 m/s (§1.1 table)
  const BoxDisturbance W = kick_lag_disturbance(paper_model(), 0.3, kResidualP, kResidualV);
  // the production W (controller/tightening.h, what `controller.robust.kick_lag_ticks: 1` and the
  // residual keys give a scenario) is this test's own construction, column for column
  const BoxDisturbance P =
      kick_residual_disturbance(paper_model(), 0.1, 0.3, 1, kResidualP, kResidualV);
  ASSERT_EQ(P.D.cols(), W.D.cols());
  EXPECT_LT((P.D - W.D).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((P.w_bar - W.w_bar).cwiseAbs().maxCoeff(), 1e-15);
  const VectorXd hull = W.D.cwiseAbs() * W.w_bar;
  EXPECT_NEAR(hull(0), 0.318, 5e-4);
  EXPECT_NEAR(hull(2), 0.211, 5e-4);
  std::printf("settings:\n");
  for (const auto& c : main_configs()) {
    print_config(c);
    EXPECT_TRUE(c.hover.exists) << c.name;
  }
  for (const auto& c : no_velocity_configs()) print_config(c);
  // §1.4: b_min = 1.60 m for W lag at w̄ = 0.3 (K = 0), b = b_min + 0.1
  for (const auto& c : main_configs()) {
    if (c.name.find("lag w=0.3") != std::string::npos) {
      EXPECT_NEAR(c.hover.box_min_m, 1.60, 0.01);
    }
  }
}

TEST(RecursiveFeasibility, CandidateFeasibleAtEveryVertex) {
  candidate_feasible_over(instances(200));
}

// The lag state's and the tube's settings check 1024 vertices per instance, 4× the others: under
// the sanitizer's instance cap (SKEIN_RF_INSTANCES) a quarter of it, at least 6.
int instances_1024(int count) {
  const int n = instances(count);
  return n == count ? count : std::max(6, n / 4);
}

// The lag state [p; v; a] (robust_design.md §9.2): the same argument on the larger state, with
// W's acceleration part and a random initial acceleration; control (e): designed without W's
// acceleration part, it fails.
TEST(RecursiveFeasibility, LagStateCandidateFeasibleAtEveryVertex) {
  for (const auto& c : lag_configs()) {
    print_config(c);
    ASSERT_TRUE(c.hover.exists) << c.name;
    ASSERT_EQ(c.vertices.size(), 1024u);  // 2^10: per axis the kick pair and three residuals
  }
  candidate_feasible_over(instances_1024(60), lag_configs(), "lag state, hover ingredient on");
}

TEST(RecursiveFeasibility, TubeCandidateFeasibleAtEveryVertex) {
  for (const auto& c : tube_configs()) {
    print_config(c);
    ASSERT_TRUE(c.hover.exists) << c.name;
  }
  candidate_feasible_over(instances_1024(40), tube_configs(), "the tube, hover ingredient on");
}

TEST(RecursiveFeasibility, NegativeControlLagStateWithoutAccelerationDisturbanceFails) {
  const Counts n =
      run_suite(no_acceleration_configs(), Variant{}, instances_1024(60), false, false);
  print_counts("control (e): lag state designed without W's acceleration part", n);
  EXPECT_GT(n.failed_instances, 0);
}

TEST(RecursiveFeasibility, UnionGridNeighbourRowsCloseTheHole) { union_grid_over(instances(200)); }

TEST(RecursiveFeasibility, ConnectivityOnBothSidesKeepsTheCandidate) {
  connectivity_over(instances(200), true);
}

// (a) hover ingredient off: the candidate's hold tail is unconstrained and runs into obstacles.
TEST(RecursiveFeasibility, NegativeControlWithoutHoverIngredientFails) {
  Variant v;
  v.hover = false;
  const Counts n = run_suite(main_configs(), v, instances(200), false, false);
  print_counts("control (a): hold_set = nullptr", n);
  EXPECT_GT(n.failed_instances, 0);
  EXPECT_GT(n.failed_aimed, 0);
}

// (b) tightening and hover set designed without W's velocity part, e applied with it.
TEST(RecursiveFeasibility, NegativeControlWithoutVelocityDisturbanceFails) {
  const Counts n = run_suite(no_velocity_configs(), Variant{}, instances(200), false, false);
  print_counts("control (b): design W without its velocity part", n);
  EXPECT_GT(n.failed_instances, 0);
}

// (c) the hover box rows with b = 0 (obstacles, neighbour box) while S is the real one.
TEST(RecursiveFeasibility, NegativeControlWithZeroBoxFails) {
  Variant v;
  v.zero_box = true;
  const Counts n = run_suite(main_configs(), v, instances(200), false, false);
  print_counts("control (c): hold_box_m = 0", n);
  EXPECT_GT(n.failed_instances, 0);
}

// Prints instance I's plans, the leader's tick-0 neighbour rows, the wingman's tick-1 candidate
// rows at its vertex wv (< 0: not), the wingman's tick-1 plan and the leader's tick-2 candidate
// rows at vertex vtx against it (today's formulation).
void explain(const Config& c, const Instance& I, int vtx, int wv) {
  const Variant v;
  auto bnb = solver::make_branch_and_bound_solver();
  const solver::MiqpSettings st = default_mpc_solver_settings();
  auto pr = [](const char* name, const VectorXd& x) {
    std::printf("%s = [", name);
    for (int i = 0; i < x.size(); ++i) std::printf(" %.6f", x(i));
    std::printf(" ]\n");
  };
  std::printf("%s, aimed %d, edge obstacle %d, wingman vertex %d\n", c.name.c_str(), I.aimed,
              I.edge_obstacle, I.wingman_vertex);
  pr("x0", I.x0);
  pr("target", I.target);
  pr("p_w", I.p_w);
  pr("slot", I.slot);
  const Plan w0 = initial_hold_plan(c, v, I.p_w);
  Agent leader;
  leader.target = I.target;
  const VehicleMpcInput in0 = make_input(c, v, leader, 0, I.x0, w0, I.obstacles);
  const MpcSolution s0 = solve_vehicle_mpc(in0, *bnb, st);
  if (!solver::has_solution(s0.status)) return;
  const Plan l0 = make_plan(c, v, 0, 0, s0);
  std::printf("leader tick-0 plan (ticks 0, 2, ...) against the wingman's hold plan:\n");
  for (int t = 0; t <= c.N; ++t) {
    const VectorXd p = s0.x[static_cast<size_t>(t)].head(kDims);
    const VectorXd q = in0.neighbours[0].p_m[static_cast<size_t>(t)];
    const double m_j = in0.neighbours[0].margin_m[static_cast<size_t>(t)];
    std::printf(
        "  t=%d: x = (%.4f, %.4f, %.4f, %.4f), u = (%.4f, %.4f), bound %.4f (m_l %.4f, m_w %.4f), "
        "dp = (%.4f, %.4f)\n",
        t, p(0), p(1), s0.x[static_cast<size_t>(t)](2), s0.x[static_cast<size_t>(t)](3),
        t < c.N ? s0.u[static_cast<size_t>(t)](0) : NAN,
        t < c.N ? s0.u[static_cast<size_t>(t)](1) : NAN,
        kDsafe + c.inf_margin[static_cast<size_t>(t)] + m_j, c.inf_margin[static_cast<size_t>(t)],
        m_j, p(0) - q(0), p(1) - q(1));
  }
  if (wv >= 0) {
    Agent wg;
    wg.vehicle = 1;
    wg.leader_plan = &l0;
    wg.slot = I.slot;
    const VectorXd xw = w0.x[1] + c.vertices[static_cast<size_t>(wv)];
    const VehicleMpcInput inw = make_input(c, v, wg, 1, xw, l0, I.obstacles);
    const MpcBuild bw = build_vehicle_mpc(inw);
    const VectorXd zw = shifted_candidate(w0.u);
    const solver::SolutionCheck chk = solver::check_solution(bw.problem, zw, kCheckTol);
    std::printf("wingman tick-1 candidate at vertex %d: %s %s %.4g\n", wv,
                chk.feasible ? "feasible" : "INFEASIBLE", chk.worst_constraint.c_str(),
                chk.worst_violation);
    pr("  e", c.vertices[static_cast<size_t>(wv)]);
    const VectorXd X = bw.Phi * xw + bw.Gamma * zw;
    for (int t = 0; t <= c.N; ++t) {
      const VectorXd p =
          t == 0 ? VectorXd(xw.head(kDims))
                 : VectorXd(X.segment(static_cast<Eigen::Index>(t - 1) * 2 * kDims, kDims));
      const VectorXd q = inw.neighbours[0].p_m[static_cast<size_t>(t)];
      const double m_j = inw.neighbours[0].margin_m[static_cast<size_t>(t)];
      std::printf(
          "  t=%d tick %d: candidate (%.4f, %.4f), leader sample (%.4f, %.4f), bound %.4f (m_w "
          "%.4f, m_l %.4f), dp = (%.4f, %.4f)\n",
          t, 1 + 2 * t, p(0), p(1), q(0), q(1), kDsafe + c.inf_margin[static_cast<size_t>(t)] + m_j,
          c.inf_margin[static_cast<size_t>(t)], m_j, p(0) - q(0), p(1) - q(1));
    }
  }
  Agent wing;
  wing.vehicle = 1;
  wing.leader_plan = &l0;
  wing.slot = I.slot;
  const VectorXd zw = shifted_candidate(w0.u);
  const VehicleMpcInput inw = make_input(
      c, v, wing, 1, w0.x[1] + c.vertices[static_cast<size_t>(I.wingman_vertex)], l0, I.obstacles);
  const MpcSolution sw = solve_vehicle_mpc(inw, *bnb, st, {}, 1, &zw);
  if (!solver::has_solution(sw.status)) return;
  const Plan w1 = make_plan(c, v, 1, 1, sw);
  std::printf("wingman tick-1 plan (ticks 1, 3, ...), its rows against the leader's plan:\n");
  const MpcNeighbour& nw = inw.neighbours[0];
  for (int t = 0; t <= c.N; ++t) {
    const VectorXd p = sw.x[static_cast<size_t>(t)].head(kDims);
    const VectorXd q = nw.p_m[static_cast<size_t>(t)];
    const double bound =
        kDsafe + c.inf_margin[static_cast<size_t>(t)] + nw.margin_m[static_cast<size_t>(t)];
    std::printf(
        "  t=%d tick %d: p_w = (%.4f, %.4f), leader sample (%.4f, %.4f), bound %.4f (m_w %.4f, m_l "
        "%.4f), |dp| = (%.4f, %.4f)\n",
        t, 1 + 2 * t, p(0), p(1), q(0), q(1), bound, c.inf_margin[static_cast<size_t>(t)],
        nw.margin_m[static_cast<size_t>(t)], p(0) - q(0), p(1) - q(1));
  }
  const VectorXd x1 = s0.x[1] + c.vertices[static_cast<size_t>(vtx)];
  const VehicleMpcInput in2 = make_input(c, v, leader, 2, x1, w1, I.obstacles);
  const MpcBuild b2 = build_vehicle_mpc(in2);
  const VectorXd z = shifted_candidate(s0.u);
  const solver::SolutionCheck chk = solver::check_solution(b2.problem, z, kCheckTol);
  std::printf("leader tick-2 candidate at vertex %d: %s %s %.4g\n", vtx,
              chk.feasible ? "feasible" : "INFEASIBLE", chk.worst_constraint.c_str(),
              chk.worst_violation);
  pr("  e", c.vertices[static_cast<size_t>(vtx)]);
  const VectorXd X = b2.Phi * x1 + b2.Gamma * z;
  const MpcNeighbour& nl = in2.neighbours[0];
  for (int t = 0; t <= c.N; ++t) {
    const VectorXd p =
        t == 0 ? VectorXd(x1.head(kDims))
               : VectorXd(X.segment(static_cast<Eigen::Index>(t - 1) * 2 * kDims, kDims));
    const VectorXd q = nl.p_m[static_cast<size_t>(t)];
    const double bound =
        kDsafe + c.inf_margin[static_cast<size_t>(t)] + nl.margin_m[static_cast<size_t>(t)];
    const VectorXd old =
        t < c.N ? VectorXd(s0.x[static_cast<size_t>(t) + 1].head(kDims)) : VectorXd(z.tail(kDims));
    std::printf(
        "  t=%d tick %d: candidate (%.4f, %.4f) [old plan (%.4f, %.4f)], wingman sample (%.4f, "
        "%.4f), bound %.4f (m_l %.4f, m_w %.4f), dp = (%.4f, %.4f)\n",
        t, 2 + 2 * t, p(0), p(1), old(0), old(1), q(0), q(1), bound,
        c.inf_margin[static_cast<size_t>(t)], nl.margin_m[static_cast<size_t>(t)], p(0) - q(0),
        p(1) - q(1));
  }
}

// RF_INSTANCE=k [RF_VERTEX=v] [RF_WVERTEX=w] [RF_DROP_OBSTACLES=1]
// build/tests/controller/controller_test
//   --gtest_also_run_disabled_tests --gtest_filter='*ReproduceInstance'
// reruns instance k (optionally without its obstacles) and explains it (explain()).
TEST(RecursiveFeasibility, DISABLED_ReproduceInstance) {
  const char* env = std::getenv("RF_INSTANCE");
  if (env == nullptr) GTEST_SKIP() << "set RF_INSTANCE";
  const int k = std::atoi(env);
  const Config& c = main_configs()[static_cast<size_t>(k) % main_configs().size()];
  const int vtx = std::getenv("RF_VERTEX") ? std::atoi(std::getenv("RF_VERTEX"))
                                           : static_cast<int>(c.vertices.size()) - 1;
  const int wv = std::getenv("RF_WVERTEX") ? std::atoi(std::getenv("RF_WVERTEX")) : -1;
  Instance I = draw_instance(k, c);
  if (std::getenv("RF_DROP_OBSTACLES")) I.obstacles.clear();
  auto bnb = solver::make_branch_and_bound_solver();
  Counts n;
  run_instance(c, Variant{}, I, true, true, *bnb, &n);
  print_counts("this instance", n);
  explain(c, I, vtx, wv);
}

// The hole reduced (instance 642 without its obstacles, rounded and moved): N = 3, W lag
// w̄ = 0.1, no obstacles. The leader passes below-right of the wingman, its plan keeps the y-side at
// ticks 2 and 4 and switches to the x-side at tick 4 → 6; the wingman's hold candidate at tick 1
// is checked on ITS segment [3, 5], which straddles tick 4: at vertex 15 neither side holds at both
// ends (x short at tick 3, y short at tick 5) — mechanism M1. The prototype has the segments
// [3, 4] and [4, 5] and keeps the candidate feasible.
TEST(RecursiveFeasibility, ReducedOffsetGridSideSwitch) {
  const Config& c = main_configs()[0];
  ASSERT_EQ(c.N, 3);
  Instance I;
  I.id = -1;
  I.x0 = VectorXd(4);
  I.x0 << 0.03, -0.94, 2.83, 2.19;
  I.target = Vector2d(1.65, 4.98);
  I.p_w = Vector2d(-0.03, 1.51);
  I.slot = Vector2d(-0.03, 1.45);
  I.wingman_vertex = 156;
  auto bnb = solver::make_branch_and_bound_solver();
  Counts before, production, reference;
  Variant old;
  old.own_grid_rows = true;
  run_instance(c, old, I, true, true, *bnb, &before);
  run_instance(c, Variant{}, I, true, true, *bnb, &production);
  Variant v;
  v.union_grid = true;
  run_instance(c, v, I, true, true, *bnb, &reference);
  print_counts("reduced instance, neighbour rows at the own grid only (before)", before);
  print_counts("reduced instance, production (union grid)", production);
  print_counts("reduced instance, the test's own union-grid rows", reference);
  ASSERT_EQ(production.solved, 1);
  if (production.failed_checks > 0) explain(c, I, static_cast<int>(c.vertices.size()) - 1, 15);
  // negative control: the old rows have the hole (M1), so this test can fail
  EXPECT_GT(before.failed_checks, 0) << "the own-grid rows no longer show the hole";
  EXPECT_EQ(production.failed_checks, 0) << "the hole (M1): see the printed rows";
  EXPECT_EQ(reference.failed_checks, 0);
}

}  // namespace
}  // namespace skein::controller
