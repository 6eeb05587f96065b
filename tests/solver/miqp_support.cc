// Instance generator and brute force for the MIQP tests (see miqp_support.h).
#include "tests/solver/miqp_support.h"

#include <cmath>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

namespace skein::solver::testing {

namespace {

constexpr double kPi = 3.14159265358979323846;

// p_t = P[t] U + c[t], v_t = V[t] U + w[t] for t = 0..N (t = 0: the measured state).
struct Condensed {
  std::vector<Eigen::MatrixXd> P, V;
  std::vector<Eigen::VectorXd> c, w;
};

Condensed condense(const Eigen::VectorXd& p0, const Eigen::VectorXd& v0, int N, double dt,
                   double kp, double kd) {
  const int d = static_cast<int>(p0.size());
  const int n = d * N;
  // exact ZOH of one axis: x = [p; v], ẋ = [[0,1],[−kp,−kd]]x + [0; kp]u
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  M(0, 1) = 1.0;
  M(1, 0) = -kp;
  M(1, 1) = -kd;
  M(1, 2) = kp;
  const Eigen::Matrix3d E = (M * dt).exp();
  const Eigen::Matrix2d Ad = E.topLeftCorner<2, 2>();
  const Eigen::Vector2d Bd = E.topRightCorner<2, 1>();
  Condensed c;
  // per axis: state as affine function of U, rows [p; v] → (2 × n) and offset
  std::vector<Eigen::MatrixXd> S(d, Eigen::MatrixXd::Zero(2, n));
  std::vector<Eigen::Vector2d> s(d);
  for (int a = 0; a < d; ++a) s[a] = Eigen::Vector2d(p0(a), v0(a));
  for (int t = 0; t <= N; ++t) {
    Eigen::MatrixXd P = Eigen::MatrixXd::Zero(d, n), V = Eigen::MatrixXd::Zero(d, n);
    Eigen::VectorXd cp(d), cv(d);
    for (int a = 0; a < d; ++a) {
      P.row(a) = S[a].row(0);
      V.row(a) = S[a].row(1);
      cp(a) = s[a](0);
      cv(a) = s[a](1);
    }
    c.P.push_back(P);
    c.V.push_back(V);
    c.c.push_back(cp);
    c.w.push_back(cv);
    if (t == N) break;
    for (int a = 0; a < d; ++a) {
      S[a] = Ad * S[a];
      S[a].col(t * d + a) += Bd;
      s[a] = Ad * s[a];
    }
  }
  return c;
}

void add_rows(LinearRows& rows, const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  const Eigen::Index m = rows.A.rows();
  Eigen::MatrixXd nA(m + A.rows(), A.cols());
  Eigen::VectorXd nb(m + A.rows());
  if (m > 0) {
    nA.topRows(m) = rows.A;
    nb.head(m) = rows.b;
  }
  nA.bottomRows(A.rows()) = A;
  nb.tail(A.rows()) = b;
  rows.A = std::move(nA);
  rows.b = std::move(nb);
}

// weight·‖M U + m‖² into (H, f, constant)
void add_cost(MiqpProblem& p, const Eigen::MatrixXd& M, const Eigen::VectorXd& m, double weight) {
  p.H += 2.0 * weight * M.transpose() * M;
  p.f += 2.0 * weight * M.transpose() * m;
  p.constant += weight * m.squaredNorm();
}

}  // namespace

MiqpProblem make_mpc_instance(std::mt19937_64& rng, const InstanceOptions& o) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::normal_distribution<double> G(0.0, 1.0);
  const int d = o.dim, N = o.horizon, n = d * N;
  const double kp = 4.0, kd = 4.0, v_max = 5.0;
  const double a_max = o.force_infeasible ? 0.3 : 6.0;
  const double r_v = 0.3, d_safe = o.force_infeasible ? 1.0 : 0.8;

  Eigen::VectorXd p0(d), v0(d), dir(d);
  for (int a = 0; a < d; ++a) {
    p0(a) = U(rng);
    v0(a) = o.force_infeasible ? 0.0 : U(rng);
    dir(a) = G(rng);
  }
  if (d == 3) dir(2) *= 0.3;  // mostly horizontal flight
  dir.normalize();
  const double dist = 4.0 + 6.0 * (0.5 + 0.5 * U(rng));
  const Eigen::VectorXd target = p0 + dist * dir;
  const Condensed cd = condense(p0, v0, N, o.step_s, kp, kd);

  MiqpProblem p;
  p.H = Eigen::MatrixXd::Zero(n, n);
  p.f = Eigen::VectorXd::Zero(n);
  for (int t = 1; t <= N; ++t) add_cost(p, cd.P[t], cd.c[t] - target, 1.0);
  for (int t = 0; t < N; ++t) {
    Eigen::MatrixXd E = Eigen::MatrixXd::Zero(d, n);
    E.middleCols(t * d, d).setIdentity();
    add_cost(p, E, -target, 0.1);
  }
  add_cost(p, cd.P[N], cd.c[N] - target, 10.0);
  add_cost(p, cd.V[N], cd.w[N], 1.0);
  p.H = 0.5 * (p.H + p.H.transpose()).eval();

  // |v_t| ≤ v_max, t = 1..N; |k_p(u_t − p_t) − k_d v_t| ≤ a_max, t = 0..N−1
  for (int t = 1; t <= N; ++t) {
    add_rows(p.inequalities, cd.V[t], Eigen::VectorXd::Constant(d, v_max) - cd.w[t]);
    add_rows(p.inequalities, -cd.V[t], Eigen::VectorXd::Constant(d, v_max) + cd.w[t]);
  }
  for (int t = 0; t < N; ++t) {
    Eigen::MatrixXd E = Eigen::MatrixXd::Zero(d, n);
    E.middleCols(t * d, d).setIdentity();
    const Eigen::MatrixXd Acc = kp * (E - cd.P[t]) - kd * cd.V[t];
    const Eigen::VectorXd acc0 = -kp * cd.c[t] - kd * cd.w[t];
    add_rows(p.inequalities, Acc, Eigen::VectorXd::Constant(d, a_max) - acc0);
    add_rows(p.inequalities, -Acc, Eigen::VectorXd::Constant(d, a_max) + acc0);
  }
  p.lb.resize(n);
  p.ub.resize(n);
  for (int t = 0; t < N; ++t) {
    for (int a = 0; a < d; ++a) {
      p.lb(t * d + a) = p0(a) - 8.0;
      p.ub(t * d + a) = p0(a) + 8.0;
    }
  }

  // obstacles: boxes between start and target, faces n_k'(p − c) ≤ h_k; safe: some face with
  // n_k'(p − c) ≥ h_k + r_v, as the row −n_k'P_t U ≤ n_k'(c_t − c) − h_k − r_v
  for (int k = 0; k < o.obstacles; ++k) {
    Eigen::VectorXd centre(d), half(d);
    Eigen::MatrixXd R = Eigen::MatrixXd::Identity(d, d);
    bool placed = false;
    for (int attempt = 0; attempt < 20 && !placed; ++attempt) {
      const double s = 0.15 + 0.3 * (0.5 + 0.5 * U(rng));
      centre = p0 + s * (target - p0);
      for (int a = 0; a < d; ++a) {
        centre(a) += 0.7 * G(rng);
        half(a) = 0.3 + 0.9 * (0.5 + 0.5 * U(rng));
      }
      if (d == 2) {
        const double th = kPi * U(rng);
        R << std::cos(th), -std::sin(th), std::sin(th), std::cos(th);
      }
      // the start must be outside the inflated box
      const Eigen::VectorXd local = R.transpose() * (p0 - centre);
      placed = (local.cwiseAbs() - half).maxCoeff() > r_v + 0.05;
    }
    if (!placed) continue;
    std::vector<Eigen::VectorXd> normals;
    std::vector<double> offsets;
    for (int a = 0; a < d; ++a) {
      for (double sign : {1.0, -1.0}) {
        normals.push_back(sign * R.col(a));
        offsets.push_back(half(a) + r_v);
      }
    }
    auto face_row = [&](int t, int f, Eigen::RowVectorXd& A, double& b) {
      A = -normals[f].transpose() * cd.P[t];
      b = normals[f].dot(cd.c[t] - centre) - offsets[f];
    };
    if (!o.inter_sample) {
      for (int t = 1; t <= N; ++t) {
        Disjunction dj;
        dj.label = "obstacle " + std::to_string(k) + " t=" + std::to_string(t);
        for (size_t f = 0; f < normals.size(); ++f) {
          LinearRows alt;
          alt.A.resize(1, n);
          alt.b.resize(1);
          Eigen::RowVectorXd A;
          double b;
          face_row(t, static_cast<int>(f), A, b);
          alt.A.row(0) = A;
          alt.b(0) = b;
          dj.alternatives.push_back(alt);
        }
        p.disjunctions.push_back(dj);
      }
    } else {
      for (int t = 0; t < N; ++t) {
        Disjunction dj;
        dj.label = "obstacle " + std::to_string(k) + " segment " + std::to_string(t) + "-" +
                   std::to_string(t + 1);
        for (size_t f = 0; f < normals.size(); ++f) {
          LinearRows alt;
          alt.A.resize(2, n);
          alt.b.resize(2);
          for (int j = 0; j < 2; ++j) {
            Eigen::RowVectorXd A;
            double b;
            face_row(t + j, static_cast<int>(f), A, b);
            alt.A.row(j) = A;
            alt.b(j) = b;
          }
          dj.alternatives.push_back(alt);
        }
        p.disjunctions.push_back(dj);
      }
    }
  }

  // neighbours: q_t = q0 + tΔ v_q; ‖p_t − q_t‖∞ ≥ d_safe, one alternative per axis and sign:
  // s(p_{t,a} − q_{t,a}) ≥ d_safe  ⇔  −s P_t[a] U ≤ s(c_t[a] − q_{t,a}) − d_safe
  for (int j = 0; j < o.neighbours; ++j) {
    Eigen::VectorXd q0(d), vq(d);
    const double s = 0.1 + 0.4 * (0.5 + 0.5 * U(rng));
    q0 = p0 + s * (target - p0);
    for (int a = 0; a < d; ++a) {
      q0(a) += 1.5 * G(rng);
      vq(a) = 1.5 * G(rng);
    }
    if (o.force_infeasible && j == 0) {
      q0 = p0;
      vq.setZero();
    }
    for (int t = 1; t <= N; ++t) {
      const Eigen::VectorXd q = q0 + t * o.step_s * vq;
      Disjunction dj;
      dj.label = "neighbour " + std::to_string(j) + " t=" + std::to_string(t);
      for (int a = 0; a < d; ++a) {
        for (double sign : {1.0, -1.0}) {
          LinearRows alt;
          alt.A = -sign * cd.P[t].row(a);
          alt.b.resize(1);
          alt.b(0) = sign * (cd.c[t](a) - q(a)) - d_safe;
          dj.alternatives.push_back(alt);
        }
      }
      p.disjunctions.push_back(dj);
    }
  }
  return p;
}

MiqpProblem campaign_instance(std::mt19937_64& rng, InstanceOptions* used) {
  std::uniform_real_distribution<double> U01(0.0, 1.0);
  InstanceOptions o;
  o.dim = U01(rng) < 0.6 ? 2 : 3;
  o.obstacles = 1 + static_cast<int>(U01(rng) * 3.0) % 3;
  o.neighbours = 1 + static_cast<int>(U01(rng) * 2.0) % 2;
  o.inter_sample = U01(rng) < 0.15;
  o.force_infeasible = U01(rng) < 0.08;
  if (used) *used = o;
  return make_mpc_instance(rng, o);
}

int64_t combinations(const MiqpProblem& p) {
  int64_t c = 1;
  for (const Disjunction& d : p.disjunctions) {
    const int64_t k = static_cast<int64_t>(d.alternatives.size());
    if (c > (int64_t{1} << 62) / k) return int64_t{1} << 62;
    c *= k;
  }
  return c;
}

BruteForce brute_force(const MiqpProblem& problem) {
  BruteForce best;
  auto solver = make_branch_and_bound_solver();
  const size_t D = problem.disjunctions.size();
  std::vector<int> pick(D, 0);
  MiqpProblem qp = problem;
  qp.disjunctions.clear();
  while (true) {
    MiqpProblem leaf = qp;
    for (size_t d = 0; d < D; ++d) {
      add_rows(leaf.inequalities, problem.disjunctions[d].alternatives[pick[d]].A,
               problem.disjunctions[d].alternatives[pick[d]].b);
    }
    ++best.combinations;
    // Clp nodes, explicitly: the reference must not be the dense QP it checks, whatever the default
    MiqpSettings clp;
    clp.node_qp = NodeQpBackend::clp;
    const MiqpResult r = solver->solve(leaf, clp);
    if (r.status == MiqpStatus::optimal && (!best.feasible || r.objective < best.objective)) {
      best.feasible = true;
      best.objective = r.objective;
      best.z = r.z;
    }
    // odometer over the alternatives
    size_t d = 0;
    while (d < D) {
      if (++pick[d] < static_cast<int>(problem.disjunctions[d].alternatives.size())) break;
      pick[d] = 0;
      ++d;
    }
    if (d == D) break;
  }
  return best;
}

}  // namespace skein::solver::testing
