// Internal to controller/ (not installed): what the MPC builders of mpc.h share. The condensed
// prediction and the row, cost and disjunction accumulators are here; each constraint family is
// one function, in the file of its family (controller.md §3, §5-§7):
//   mpc.cc                 — input checks, the prediction, the margins, the cost (15), and
//                            build_vehicle_mpc (the order in which the families are added)
//   mpc_rows_stage.cc      — stage constraints (5), (6), (26) tightened (22); the hover set S
//                            and the terminal set (11)
//   mpc_rows_obstacles.cc  — obstacles (25), inter-sample faces, spatial horizon (27), hover box
//   mpc_rows_neighbours.cc — avoidance (13)/(28), connectivity (14)/(29), inter-sample and
//                            union-grid avoidance, the hover box against neighbours (RSBK)
//   mpc_rows_cost_to_go.cc — the cost-to-go term (robust_design.md §3) and the candidate's τ that
//                            mirrors its rows (one equation's two halves stay in one file)
//   mpc_solve.cc           — solve_vehicle_mpc: the solve, the shifted candidate (A9), the
//                            solution; describe_inequality
//   mpc_warm_start.cc      — what a solve hands the next: warm-start choices, shifted candidate
//   mpc_centralized.cc     — the centralized MIQP over a fleet (controller.md §1)
#pragma once

#include <Eigen/Dense>
#include <chrono>
#include <limits>
#include <utility>
#include <vector>

#include "controller/mpc.h"

namespace skein::controller::mpc_detail {

using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();

inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

constexpr double kTauMax = 1e6;  // m: τ's bound (finite for the branch-and-bound's big-M)

// Rows of inequalities accumulated as a list, turned into one matrix at the end.
struct RowList {
  std::vector<Eigen::VectorXd> a;
  std::vector<double> b;
  std::vector<InequalityTag> tags;
  void add(const Eigen::VectorXd& row, double rhs, InequalityTag tag = {}) {
    a.push_back(row);
    b.push_back(rhs);
    tags.push_back(tag);
  }
  solver::LinearRows to_rows(int n) const {
    solver::LinearRows r;
    r.A.resize(static_cast<Eigen::Index>(a.size()), n);
    r.b.resize(static_cast<Eigen::Index>(b.size()));
    for (size_t i = 0; i < a.size(); ++i) {
      r.A.row(static_cast<Eigen::Index>(i)) = a[i].transpose();
      r.b(static_cast<Eigen::Index>(i)) = b[i];
    }
    return r;
  }
};

// The affine map z ↦ G z + g of one predicted quantity (position, state or input) in the
// problem's decision vector z (one vehicle: U; centralized: stacked U's).
struct Affine {
  Eigen::MatrixXd G;
  Eigen::VectorXd g;
};

// Quadratic cost accumulated as J = z'Hq z + 2 fq'z + c (then H = 2 Hq, f = 2 fq).
struct Cost {
  Eigen::MatrixXd Hq;
  Eigen::VectorXd fq;
  double c = 0.0;
  explicit Cost(int n) : Hq(Eigen::MatrixXd::Zero(n, n)), fq(Eigen::VectorXd::Zero(n)) {}
  // ‖G z + g‖²_W
  void add(const Affine& e, const Eigen::MatrixXd& W) {
    Hq += e.G.transpose() * W * e.G;
    fq += e.G.transpose() * W * e.g;
    c += e.g.dot(W * e.g);
  }
};

// One vehicle's condensed prediction embedded in a decision vector of size n at column offset.
struct Prediction {
  int d = 0, nx = 0, N = 0, n = 0, offset = 0;
  Eigen::MatrixXd Phi, Gamma;
  Eigen::VectorXd x0;
  // state x_t, t = 0..N
  Affine state(int t) const {
    Affine a{Eigen::MatrixXd::Zero(nx, n), x0};
    if (t == 0) return a;
    a.G.block(0, offset, nx, d * N) =
        Gamma.block(static_cast<Eigen::Index>(t - 1) * nx, 0, nx, d * N);
    a.g = Phi.block(static_cast<Eigen::Index>(t - 1) * nx, 0, nx, nx) * x0;
    return a;
  }
  Affine position(int t) const {
    Affine s = state(t);
    return {s.G.topRows(d), s.g.head(d)};
  }
  Affine input(int t) const {
    Affine a{Eigen::MatrixXd::Zero(d, n), Eigen::VectorXd::Zero(d)};
    a.G.block(0, offset + t * d, d, d).setIdentity();
    return a;
  }
};

Prediction make_prediction(const VehicleMpcInput& in, int n, int offset);

// Margins of the tightening (22) at step t (0 when nominal or t ≤ 0): stage row `row`, a position
// row a_p'p, the own ∞ position margin; and an optional per-step vector's entry t (clamped; empty:
// 0).
double stage_margin(const VehicleMpcInput& in, int t, int row);
double position_margin(const VehicleMpcInput& in, const Eigen::VectorXd& a_p, int t);
double own_inf_margin(const VehicleMpcInput& in, int t);
double at_or_zero(const std::vector<double>& v, int t);

// Throws std::invalid_argument (errors.h's message) for inconsistent sizes (mpc.h).
void check_input(const VehicleMpcInput& in);

// Adds the constraints and the cost of one vehicle (everything except the couplings that a
// centralized problem expresses between decision vectors). `decentralized` adds the neighbour
// rows from the broadcast plans; the centralized builder adds them itself.
struct Builder {
  int n;
  RowList rows;
  std::vector<solver::Disjunction> disjunctions;
  std::vector<DisjunctionChoice> keys;
  std::vector<std::vector<int>> alt_ids;
  explicit Builder(int n_) : n(n_) {}

  void add_disjunction(solver::Disjunction dj, DisjunctionChoice key, std::vector<int> ids) {
    disjunctions.push_back(std::move(dj));
    keys.push_back(key);
    alt_ids.push_back(std::move(ids));
  }
};

// ---- the constraint families, one function each (files above)
// mpc_rows_stage.cc
// stage constraints (5), (6), (26), tightened (22); terminal set (11)
void add_stage_rows(const VehicleMpcInput& in, const Prediction& pr, Builder& B);
// mpc_rows_obstacles.cc
// obstacles (25) with r_v and the tightening of each face; inter-sample option
void add_obstacle_rows(const VehicleMpcInput& in, const Prediction& pr, Builder& B);
// spatial horizon (27): ‖p_1 − p_0‖₂ ≤ H*, as an inscribed regular polygon (2D) or an inscribed
// polygon prism (3D: polygon of radius H*/√2 in xy, |Δz| ≤ H*/√2)
void add_spatial_horizon(const VehicleMpcInput& in, const Prediction& pr, Builder& B);
// the hover box c ± b (c = u_{N−1}) clear of every obstacle (robust_design.md §1.3-§1.4)
void add_terminal_obstacle_rows(const VehicleMpcInput& in, const Prediction& pr, Builder& B);
// mpc_rows_neighbours.cc
// ∞-norm avoidance (13)/(28) between affine positions pi(t), pj(t): 2d alternatives per step.
// key_object: the warm-start key's object (−1: `other`; MpcNeighbour::key_object)
void add_avoidance(int vehicle, int other, int t, const Affine& pi, const Affine& pj, double bound,
                   int d, Builder& B, DisjunctionKind kind = DisjunctionKind::neighbour,
                   int key_object = -1);
// the commit protocol's rows to one neighbour plan (MpcNeighbour::commit_plan; mpc_rows_commit.cc)
void add_commit_rows(const VehicleMpcInput& in, const Prediction& pr, const MpcNeighbour& nb,
                     Builder& B);
// per-axis connectivity (14)/(29)
void add_connectivity(const Affine& pi, const Affine& pj, double bound, int d, Builder& B, int j,
                      int t);
// one neighbour's rows from its broadcast plan (MpcNeighbour): t = 1..N and the hover box's
void add_neighbour_rows(const VehicleMpcInput& in, const Prediction& pr, const MpcNeighbour& nb,
                        Builder& B);
// mpc_rows_cost_to_go.cc
bool cost_to_go_active(const VehicleMpcInput& in);
// the cost-to-go term (mpc.h CostToGoTerm): τ = z(n−1), its cost, the node-choice disjunction
void add_cost_to_go(const VehicleMpcInput& in, const Prediction& pr, Builder& B, Cost& J);
// τ for a candidate U (dN): the smallest over the node choices whose face rows c satisfies
// (tol), else fallback_tau.
double candidate_tau(const VehicleMpcInput& in, const Eigen::VectorXd& U, double tol);

// mpc.cc: the own cost (15) (with_state_ref = false: inputs only), and the problem from the parts
void add_own_cost(const VehicleMpcInput& in, const Prediction& pr, bool with_state_ref, Cost& J);
// (B's disjunctions are moved into the problem: they are thousands of small blocks with many
// obstacles, and copying them was a fifth of the build)
solver::MiqpProblem finish(Builder& B, const Cost& J, const Eigen::VectorXd& lb,
                           const Eigen::VectorXd& ub);

}  // namespace skein::controller::mpc_detail
