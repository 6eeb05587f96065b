// Per-vehicle and centralized MPC as condensed MIQPs (controller.md §3, §5-§7).
// Why one file of ~970 lines: the per-vehicle and the centralized builders share the row builder
// (RowList/Builder below) and every constraint family's formulation, (13)/(14)/(25)/(27), the
// inter-sample rows, the hover terminal rows (robust_design.md §1.4) and the cost-to-go rows (§3);
// each family is one function below, and splitting them into files would put one equation's
// halves (its rows and the candidate check that mirrors them) in two places.
#include "controller/mpc.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <tuple>

#include "controller/errors.h"

namespace skein::controller {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Inconsistent sizes in a VehicleMpcInput are the caller's programming error (mpc.h), reported in
// the one message shape of errors.h: "build_vehicle_mpc: <field> = <value>: <why>".
[[noreturn]] void bad(const std::string& field, const std::string& value, const std::string& why) {
  throw_invalid("build_vehicle_mpc: " + field, value, why);
}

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
    a.G.block(0, offset, nx, d * N) = Gamma.block((t - 1) * nx, 0, nx, d * N);
    a.g = Phi.block((t - 1) * nx, 0, nx, nx) * x0;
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

Prediction make_prediction(const VehicleMpcInput& in, int n, int offset) {
  Prediction pr;
  pr.d = in.model.dims;
  pr.nx = 2 * pr.d;
  pr.N = static_cast<int>(in.steps.size());
  pr.n = n;
  pr.offset = offset;
  Condensed c = condense(in.steps);
  pr.Phi = c.Phi;
  pr.Gamma = c.Gamma;
  pr.x0 = in.x0;
  return pr;
}

double stage_margin(const VehicleMpcInput& in, int t, int row) {
  if (in.tightening == nullptr || t <= 0) return 0.0;
  const auto& m = in.tightening->margins;
  if (t >= static_cast<int>(m.size()) || row >= m[static_cast<size_t>(t)].size()) return 0.0;
  return m[static_cast<size_t>(t)](row);
}

double position_margin(const VehicleMpcInput& in, const Eigen::VectorXd& a_p, int t) {
  if (in.tightening == nullptr || t <= 0) return 0.0;
  const int tmax = static_cast<int>(in.tightening->margins.size()) - 1;
  return position_row_margin(*in.tightening, a_p, std::min(t, tmax));
}

double own_inf_margin(const VehicleMpcInput& in, int t) {
  if (in.tightening == nullptr || t <= 0) return 0.0;
  const auto& m = in.tightening->position_margin_inf_m;
  if (m.empty()) return 0.0;
  return m[static_cast<size_t>(std::min<int>(t, static_cast<int>(m.size()) - 1))];
}

double at_or_zero(const std::vector<double>& v, int t) {
  if (v.empty()) return 0.0;
  return v[static_cast<size_t>(std::clamp<int>(t, 0, static_cast<int>(v.size()) - 1))];
}

void check_input(const VehicleMpcInput& in) {
  const int d = in.model.dims;
  const int nx = 2 * d;
  const int N = static_cast<int>(in.steps.size());
  if (d < 1 || d > 3) bad("model.dims", std::to_string(d), "must be 1..3");
  if (N < 1) bad("steps", "[]", "needs one model per prediction step (horizon ≥ 1)");
  if (in.x0.size() != nx || !in.x0.allFinite())
    bad("x0", std::to_string(in.x0.size()) + " entries", "must have 2d finite entries");
  if (in.Q.rows() != d || in.Q.cols() != d)
    bad("Q", std::to_string(in.Q.rows()) + "×" + std::to_string(in.Q.cols()), "must be d×d");
  if (in.R.rows() != d || in.R.cols() != d)
    bad("R", std::to_string(in.R.rows()) + "×" + std::to_string(in.R.cols()), "must be d×d");
  if (static_cast<int>(in.p_ref.size()) != N || static_cast<int>(in.u_ref.size()) != N)
    bad("p_ref/u_ref",
        std::to_string(in.p_ref.size()) + ", " + std::to_string(in.u_ref.size()) + " entries",
        "must have N = " + std::to_string(N) + " entries");
  for (int t = 0; t < N; ++t)
    if (in.p_ref[static_cast<size_t>(t)].size() != d ||
        in.u_ref[static_cast<size_t>(t)].size() != d ||
        !in.p_ref[static_cast<size_t>(t)].allFinite() ||
        !in.u_ref[static_cast<size_t>(t)].allFinite())
      bad("p_ref/u_ref[" + std::to_string(t) + "]", "", "wrong size or not finite");
  if (in.P.rows() != nx || in.P.cols() != nx)
    bad("P", std::to_string(in.P.rows()) + "×" + std::to_string(in.P.cols()), "must be 2d×2d");
  if (in.x_e.size() != nx || !in.x_e.allFinite())
    bad("x_e", std::to_string(in.x_e.size()) + " entries", "must have 2d finite entries");
  if (in.u_lb.size() != d * N || in.u_ub.size() != d * N)
    bad("u_lb/u_ub",
        std::to_string(in.u_lb.size()) + ", " + std::to_string(in.u_ub.size()) + " entries",
        "must have dN entries");
  for (const auto& nb : in.neighbours) {
    if (static_cast<int>(nb.p_m.size()) != N + 1)
      bad("neighbours[" + std::to_string(nb.vehicle) + "].p_m",
          std::to_string(nb.p_m.size()) + " entries", "must have N+1 entries");
    for (const auto& p : nb.p_m)
      if (p.size() != d || !p.allFinite())
        bad("neighbours[" + std::to_string(nb.vehicle) + "].p_m", "",
            "a position of the wrong size or not finite");
  }
  for (const auto& o : in.obstacles)
    if (o.A.cols() != d || o.A.rows() != o.b.size() || o.A.rows() == 0)
      bad("obstacles[" + std::to_string(o.id) + "].A",
          std::to_string(o.A.rows()) + "×" + std::to_string(o.A.cols()),
          "must be faces×d with faces ≥ 1");
  // the cost-to-go's node choices name obstacles by their index in `obstacles`
  for (size_t c = 0; c < in.cost_to_go.choices.size(); ++c)
    for (const auto& [k, f] : in.cost_to_go.choices[c].faces)
      if (k < 0 || k >= static_cast<int>(in.obstacles.size()) || f < 0 ||
          f >= in.obstacles[static_cast<size_t>(k)].A.rows())
        bad("cost_to_go.choices[" + std::to_string(c) + "].faces",
            "(" + std::to_string(k) + ", " + std::to_string(f) + ")",
            "names an obstacle or face not in obstacles (" + std::to_string(in.obstacles.size()) +
                " obstacles)");
  if (in.polygon_sides < 3) bad("polygon_sides", std::to_string(in.polygon_sides), "need ≥ 3");
}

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

// stage constraints (5), (6), (26), tightened (22); terminal set (11)
void add_stage_rows(const VehicleMpcInput& in, const Prediction& pr, Builder& B) {
  const auto& sc = in.stage;
  for (int t = 0; t <= pr.N; ++t) {
    Affine x = pr.state(t);
    for (int r = 0; r < sc.h.size(); ++r) {
      const bool has_u = sc.Gu.row(r).cwiseAbs().maxCoeff() > 0.0;
      if (t == pr.N && has_u) continue;  // no input at N
      if (t == 0 && !has_u) continue;    // x_0 is measured: nothing to decide
      Eigen::VectorXd row = x.G.transpose() * sc.Gx.row(r).transpose();
      double rhs = sc.h(r) - stage_margin(in, t, r) - sc.Gx.row(r).dot(x.g);
      if (has_u && t < pr.N) {
        Affine u = pr.input(t);
        row += u.G.transpose() * sc.Gu.row(r).transpose();
        rhs -= sc.Gu.row(r).dot(u.g);
      }
      B.rows.add(row, rhs, {InequalityTag::Kind::stage, t, r, -1});
    }
  }
  if (in.hold_set != nullptr && in.hold_set->A.rows() > 0) {
    Affine x = pr.state(pr.N);
    Affine u = pr.input(pr.N - 1);
    x.G.topRows(pr.d) -= u.G;
    x.g.head(pr.d) -= u.g;
    for (int r = 0; r < in.hold_set->A.rows(); ++r)
      B.rows.add(x.G.transpose() * in.hold_set->A.row(r).transpose(),
                 in.hold_set->b(r) - in.hold_set->A.row(r).dot(x.g),
                 {InequalityTag::Kind::hold_set, pr.N, r, -1});
    for (int a = 0; a < pr.d && in.hold_lo_m.size() == pr.d && in.hold_hi_m.size() == pr.d; ++a) {
      B.rows.add(u.G.row(a).transpose(), in.hold_hi_m(a) - u.g(a),
                 {InequalityTag::Kind::hold_box, pr.N, 2 * a, -1});
      B.rows.add(-u.G.row(a).transpose(), -in.hold_lo_m(a) + u.g(a),
                 {InequalityTag::Kind::hold_box, pr.N, 2 * a + 1, -1});
    }
  }
  if (in.terminal_set != nullptr && in.terminal_set->A.rows() > 0) {
    Affine x = pr.state(pr.N);
    for (int r = 0; r < in.terminal_set->A.rows(); ++r)
      B.rows.add(x.G.transpose() * in.terminal_set->A.row(r).transpose(),
                 in.terminal_set->b(r) - in.terminal_set->A.row(r).dot(x.g),
                 {InequalityTag::Kind::terminal_set, pr.N, r, -1});
  }
}

// obstacles (25) with r_v and the tightening of each face; inter-sample option
void add_obstacle_rows(const VehicleMpcInput& in, const Prediction& pr, Builder& B) {
  const int d = pr.d;
  for (const auto& o : in.obstacles) {
    const int F = static_cast<int>(o.A.rows());
    auto face_row = [&](int f, int t, Eigen::VectorXd* row, double* rhs) {
      // a_f' p_t ≥ b_f + r_v + m_t(a_f)   ⇔   −a_f' p_t ≤ −(b_f + r_v + m)
      Affine p = pr.position(t);
      Eigen::VectorXd a = o.A.row(f).transpose();
      *row = -(p.G.transpose() * a);
      *rhs = -(o.b(f) + in.radius_m + position_margin(in, a, t)) + a.dot(p.g);
    };
    const Eigen::VectorXd p0 = in.x0.head(d);
    std::vector<bool> p0_clear(static_cast<size_t>(F));
    bool any_clear = false;
    for (int f = 0; f < F; ++f) {
      p0_clear[static_cast<size_t>(f)] = o.A.row(f).dot(p0) >= o.b(f) + in.radius_m - 1e-9;
      any_clear = any_clear || p0_clear[static_cast<size_t>(f)];
    }
    for (int t = 1; t <= pr.N; ++t) {
      // point form: one disjunction per predicted point (25)
      solver::Disjunction dj;
      std::vector<int> ids;
      for (int f = 0; f < F; ++f) {
        solver::LinearRows alt;
        alt.A.resize(1, B.n);
        alt.b.resize(1);
        Eigen::VectorXd row;
        double rhs;
        face_row(f, t, &row, &rhs);
        alt.A.row(0) = row.transpose();
        alt.b(0) = rhs;
        dj.alternatives.push_back(alt);
        ids.push_back(f);
      }
      dj.label = "vehicle " + std::to_string(in.vehicle) + " obstacle " + std::to_string(o.id) +
                 " t=" + std::to_string(t);
      B.add_disjunction(std::move(dj), {DisjunctionKind::obstacle_point, o.id, t, -1},
                        std::move(ids));
      if (!in.inter_sample) continue;
      // segment [p_{t−1}, p_t] on one face: both ends on its outer side keeps the segment clear
      // (the half-space is convex). At t−1 = 0 the end is measured: only faces p_0 clears.
      solver::Disjunction sj;
      std::vector<int> sids;
      for (int f = 0; f < F; ++f) {
        if (t - 1 == 0 && !p0_clear[static_cast<size_t>(f)]) continue;
        solver::LinearRows alt;
        const int k = (t - 1 == 0) ? 1 : 2;
        alt.A.resize(k, B.n);
        alt.b.resize(k);
        Eigen::VectorXd row;
        double rhs;
        face_row(f, t, &row, &rhs);
        alt.A.row(0) = row.transpose();
        alt.b(0) = rhs;
        if (k == 2) {
          face_row(f, t - 1, &row, &rhs);
          alt.A.row(1) = row.transpose();
          alt.b(1) = rhs;
        }
        sj.alternatives.push_back(alt);
        sids.push_back(f);
      }
      if (sj.alternatives.empty()) continue;  // p_0 inside the inflated obstacle: points only
      (void)any_clear;
      sj.label = "vehicle " + std::to_string(in.vehicle) + " obstacle " + std::to_string(o.id) +
                 " segment t=" + std::to_string(t - 1);
      B.add_disjunction(std::move(sj), {DisjunctionKind::obstacle_segment, o.id, t - 1, -1},
                        std::move(sids));
    }
  }
}

// spatial horizon (27): ‖p_1 − p_0‖₂ ≤ H*, as an inscribed regular polygon (2D) or an inscribed
// polygon prism (3D: polygon of radius H*/√2 in xy, |Δz| ≤ H*/√2)
void add_spatial_horizon(const VehicleMpcInput& in, const Prediction& pr, Builder& B) {
  if (in.spatial_horizon_m < 0.0) return;
  const int d = pr.d;
  const double H = std::max(0.0, in.spatial_horizon_m);
  Affine p1 = pr.position(1);
  const Eigen::VectorXd p0 = in.x0.head(d);
  const int sides = in.polygon_sides;
  const double rho = (d == 3) ? H / std::sqrt(2.0) : H;
  if (d == 1) {
    for (int s : {1, -1}) {
      Eigen::VectorXd c = Eigen::VectorXd::Constant(1, s);
      B.rows.add(p1.G.transpose() * c, H + c.dot(p0) - c.dot(p1.g),
                 {InequalityTag::Kind::spatial_horizon, 1});
    }
    return;
  }
  for (int k = 0; k < sides; ++k) {
    const double ang = 2.0 * M_PI * k / sides;
    Eigen::VectorXd c = Eigen::VectorXd::Zero(d);
    c(0) = std::cos(ang);
    c(1) = std::sin(ang);
    // inscribed polygon: vertices on the circle, edges at distance ρ cos(π/n)
    B.rows.add(p1.G.transpose() * c, rho * std::cos(M_PI / sides) + c.dot(p0) - c.dot(p1.g),
               {InequalityTag::Kind::spatial_horizon, 1, k});
  }
  if (d == 3) {
    for (int s : {1, -1}) {
      Eigen::VectorXd c = Eigen::VectorXd::Zero(3);
      c(2) = s;
      B.rows.add(p1.G.transpose() * c, rho + c.dot(p0) - c.dot(p1.g),
                 {InequalityTag::Kind::spatial_horizon, 1});
    }
  }
}

// ∞-norm avoidance (13)/(28) between affine positions pi(t), pj(t): 2d alternatives per step
void add_avoidance(int vehicle, int other, int t, const Affine& pi, const Affine& pj, double bound,
                   int d, Builder& B, DisjunctionKind kind = DisjunctionKind::neighbour) {
  solver::Disjunction dj;
  std::vector<int> ids;
  for (int a = 0; a < d; ++a) {
    for (int s : {1, -1}) {
      // s (p_i,a − p_j,a) ≥ bound  ⇔  −s (G_i − G_j)_a z ≤ −bound + s (g_i − g_j)_a
      solver::LinearRows alt;
      alt.A = -s * (pi.G.row(a) - pj.G.row(a));
      alt.b = Eigen::VectorXd::Constant(1, -bound + s * (pi.g(a) - pj.g(a)));
      dj.alternatives.push_back(alt);
      ids.push_back(2 * a + (s < 0 ? 1 : 0));
    }
  }
  dj.label = "vehicle " + std::to_string(vehicle) + " neighbour " + std::to_string(other) +
             (kind == DisjunctionKind::neighbour ? " t=" : " terminal k=") + std::to_string(t);
  B.add_disjunction(std::move(dj), {kind, other, t, -1}, std::move(ids));
}

// Inter-sample avoidance on the union of both grids, for the segments inside own step t
// (MpcNeighbour::union_samples): one disjunction per union segment, an axis-side that holds at
// both of its ends. Own position and margin are linear between own grid points; the neighbour's
// come with the samples. A segment starting at the measured p_0 keeps only the sides p_0 meets.
void add_union_avoidance(const VehicleMpcInput& in, const Prediction& pr, const MpcNeighbour& nb,
                         int t, Builder& B) {
  const int d = pr.d;
  auto own = [&](double u, Affine* p, double* m) {
    const int k = std::clamp(static_cast<int>(std::floor(u + 1e-12)), 0, pr.N - 1);
    const double w = std::clamp(u - k, 0.0, 1.0);
    const Affine a = pr.position(k), b = pr.position(k + 1);
    p->G = (1.0 - w) * a.G + w * b.G;
    p->g = (1.0 - w) * a.g + w * b.g;
    *m = (1.0 - w) * own_inf_margin(in, k) + w * own_inf_margin(in, k + 1);
  };
  int sub = 0;
  const auto& S = nb.union_samples;
  for (size_t s = 0; s + 1 < S.size(); ++s) {
    const double u0 = S[s].own_step, u1 = S[s + 1].own_step;
    if (u0 < t - 1 - 1e-9 || u1 > t + 1e-9) continue;  // not inside own step t
    struct End {
      Affine p;
      double bound;
      const Eigen::VectorXd* q;
    };
    End e0, e1;
    double m0 = 0.0, m1 = 0.0;
    own(u0, &e0.p, &m0);
    own(u1, &e1.p, &m1);
    e0.bound = in.d_safe_m + m0 + S[s].margin_m;
    e1.bound = in.d_safe_m + m1 + S[s + 1].margin_m;
    e0.q = &S[s].p_m;
    e1.q = &S[s + 1].p_m;
    const bool fixed0 = u0 <= 1e-9;
    solver::Disjunction dj;
    std::vector<int> ids;
    for (int a = 0; a < d; ++a)
      for (int sg : {1, -1}) {
        if (fixed0 && sg * (e0.p.g(a) - (*e0.q)(a)) < e0.bound - 1e-9) continue;  // fails at p_0
        const int k = fixed0 ? 1 : 2;
        solver::LinearRows alt;
        alt.A.resize(k, B.n);
        alt.b.resize(k);
        // sg (p_a − q_a) ≥ bound  ⇔  −sg G_a z ≤ −bound + sg (g_a − q_a)
        alt.A.row(0) = -sg * e1.p.G.row(a);
        alt.b(0) = -e1.bound + sg * (e1.p.g(a) - (*e1.q)(a));
        if (k == 2) {
          alt.A.row(1) = -sg * e0.p.G.row(a);
          alt.b(1) = -e0.bound + sg * (e0.p.g(a) - (*e0.q)(a));
        }
        dj.alternatives.push_back(alt);
        ids.push_back(2 * a + (sg < 0 ? 1 : 0));
      }
    if (dj.alternatives.empty()) {
      // too close at p_0: the far end only, any side
      const Affine q{Eigen::MatrixXd::Zero(d, B.n), *e1.q};
      add_avoidance(in.vehicle, nb.vehicle, t, e1.p, q, e1.bound, d, B);
      B.keys.back().sub = sub++;
      continue;
    }
    dj.label = "vehicle " + std::to_string(in.vehicle) + " neighbour " +
               std::to_string(nb.vehicle) + " union segment t=" + std::to_string(t) + "." +
               std::to_string(sub);
    DisjunctionChoice key{DisjunctionKind::neighbour, nb.vehicle, t, -1};
    key.sub = sub++;
    B.add_disjunction(std::move(dj), key, std::move(ids));
  }
}

// The hover box c ± b (c = u_{N−1}) clear of every obstacle (docs/robust_design.md §1.3-§1.4):
// one disjunction per obstacle, a_f'c ≥ b_f + r_v + b‖a_f‖₁. b already contains the step-N
// margin (it bounds the actual deviation from c), so no tightening is added on top.
void add_terminal_obstacle_rows(const VehicleMpcInput& in, const Prediction& pr, Builder& B) {
  if (in.hold_set == nullptr) return;
  const Affine c = pr.input(pr.N - 1);
  for (const auto& o : in.obstacles) {
    solver::Disjunction dj;
    std::vector<int> ids;
    for (int f = 0; f < o.A.rows(); ++f) {
      const Eigen::VectorXd a = o.A.row(f).transpose();
      solver::LinearRows alt;
      alt.A = -(c.G.transpose() * a).transpose();
      alt.b = Eigen::VectorXd::Constant(
          1, -hover_face_offset(a, o.b(f), in.radius_m, in.hold_box_m) + a.dot(c.g));
      dj.alternatives.push_back(alt);
      ids.push_back(f);
    }
    dj.label = "vehicle " + std::to_string(in.vehicle) + " obstacle " + std::to_string(o.id) +
               " hover box";
    B.add_disjunction(std::move(dj), {DisjunctionKind::obstacle_terminal, o.id, pr.N, -1},
                      std::move(ids));
  }
}

// per-axis connectivity (14)/(29)
void add_connectivity(const Affine& pi, const Affine& pj, double bound, int d, Builder& B, int j,
                      int t) {
  for (int a = 0; a < d; ++a) {
    for (int s : {1, -1}) {
      Eigen::VectorXd row = s * (pi.G.row(a) - pj.G.row(a)).transpose();
      B.rows.add(row, bound - s * (pi.g(a) - pj.g(a)),
                 {InequalityTag::Kind::connectivity, t, 2 * a + (s > 0 ? 0 : 1), j});
    }
  }
}

// The hover box against a neighbour's box and against its plan points after this vehicle's
// horizon (RSBK, docs/robust_design.md §1.5), for avoidance and, once engaged, connectivity.
void add_terminal_neighbour_rows(const VehicleMpcInput& in, const Prediction& pr,
                                 const MpcNeighbour& nb, Builder& B) {
  if (in.hold_set == nullptr) return;
  const int d = pr.d;
  const Affine c = pr.input(pr.N - 1);
  if (nb.connect) {
    // connectivity beyond the horizon (robust_design.md A7): i sits in c ± b for ever, so its box
    // must stay within d_com of j's box and of j's plan points after i's horizon; without these
    // rows the candidate's new last step has nothing that keeps j in range
    if (nb.box_m >= 0.0 && nb.box_center_m.size() == d) {
      const Affine cj{Eigen::MatrixXd::Zero(d, pr.n), nb.box_center_m};
      add_connectivity(c, cj, in.d_com_m - in.hold_box_m - nb.box_m, d, B, nb.vehicle, pr.N);
    }
    for (size_t k = 0; k < nb.after_p_m.size(); ++k) {
      const Affine q{Eigen::MatrixXd::Zero(d, pr.n), nb.after_p_m[k]};
      add_connectivity(
          c, q, in.d_com_m - in.hold_box_m - at_or_zero(nb.after_margin_m, static_cast<int>(k)), d,
          B, nb.vehicle, pr.N + 1 + static_cast<int>(k));
    }
  }
  if (!nb.avoid) return;
  if (nb.box_m >= 0.0 && nb.box_center_m.size() == d) {
    const Affine cj{Eigen::MatrixXd::Zero(d, pr.n), nb.box_center_m};
    add_avoidance(in.vehicle, nb.vehicle, pr.N, c, cj, in.d_safe_m + in.hold_box_m + nb.box_m, d, B,
                  DisjunctionKind::neighbour_terminal);
  }
  for (size_t k = 0; k < nb.after_p_m.size(); ++k) {
    const Affine q{Eigen::MatrixXd::Zero(d, pr.n), nb.after_p_m[k]};
    add_avoidance(in.vehicle, nb.vehicle, pr.N + 1 + static_cast<int>(k), c, q,
                  in.d_safe_m + in.hold_box_m + at_or_zero(nb.after_margin_m, static_cast<int>(k)),
                  d, B, DisjunctionKind::neighbour_terminal);
  }
}

void add_own_cost(const VehicleMpcInput& in, const Prediction& pr, bool with_state_ref, Cost& J) {
  for (int t = 0; t < pr.N; ++t) {
    if (with_state_ref) {
      Affine p = pr.position(t);
      p.g -= in.p_ref[static_cast<size_t>(t)];
      J.add(p, in.Q);
    }
    Affine u = pr.input(t);
    u.g -= in.u_ref[static_cast<size_t>(t)];
    J.add(u, in.R);
  }
  if (with_state_ref) {
    Affine x = pr.state(pr.N);
    x.g -= in.x_e;
    J.add(x, in.P);
  }
}

solver::MiqpProblem finish(const Builder& B, const Cost& J, const Eigen::VectorXd& lb,
                           const Eigen::VectorXd& ub) {
  solver::MiqpProblem p;
  p.H = 2.0 * J.Hq;
  p.H = 0.5 * (p.H + p.H.transpose());
  p.f = 2.0 * J.fq;
  p.constant = J.c;
  p.inequalities = B.rows.to_rows(B.n);
  p.equalities.A.resize(0, B.n);
  p.equalities.b.resize(0);
  p.lb = lb;
  p.ub = ub;
  p.disjunctions = B.disjunctions;
  return p;
}

constexpr double kTauMax = 1e6;    // m: τ's bound (finite for the branch-and-bound's big-M)
constexpr double kTauQuad = 1e-6;  // the τ² weight that keeps the node QP strictly convex

bool cost_to_go_active(const VehicleMpcInput& in) {
  return in.cost_to_go.weight > 0.0 && in.hold_set != nullptr;
}

// Directions of the octagon that underestimates ‖c − n‖₂ (±e_z added in 3D).
std::vector<Eigen::VectorXd> ctg_directions(int d) {
  std::vector<Eigen::VectorXd> g;
  if (d == 1) {
    for (int s : {1, -1}) g.push_back(Eigen::VectorXd::Constant(1, s));
    return g;
  }
  for (int k = 0; k < 8; ++k) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(d);
    v(0) = std::cos(k * M_PI / 4.0);
    v(1) = std::sin(k * M_PI / 4.0);
    g.push_back(v);
  }
  if (d == 3)
    for (int s : {1, -1}) {
      Eigen::VectorXd v = Eigen::VectorXd::Zero(3);
      v(2) = s;
      g.push_back(v);
    }
  return g;
}

// The cost-to-go term (mpc.h CostToGoTerm): τ = z(n−1), cost weight·τ, the node-choice
// disjunction. Face rows are those of the hover box (add_terminal_obstacle_rows).
void add_cost_to_go(const VehicleMpcInput& in, const Prediction& pr, Builder& B, Cost& J) {
  const int n = B.n, d = pr.d;
  J.fq(n - 1) += 0.5 * in.cost_to_go.weight;  // f = 2 fq
  J.Hq(n - 1, n - 1) += kTauQuad;
  const Affine c = pr.input(pr.N - 1);
  const auto dirs = ctg_directions(d);
  solver::Disjunction dj;
  std::vector<int> ids;
  for (const auto& ch : in.cost_to_go.choices) {
    solver::LinearRows alt;
    const int rows = static_cast<int>(ch.faces.size() + dirs.size());
    alt.A = Eigen::MatrixXd::Zero(rows, n);
    alt.b.resize(rows);
    int r = 0;
    for (const auto& [k, f] : ch.faces) {
      const MpcObstacle& o = in.obstacles[static_cast<size_t>(k)];
      const Eigen::VectorXd a = o.A.row(f).transpose();
      alt.A.row(r) = -(c.G.transpose() * a).transpose();
      alt.b(r) = -hover_face_offset(a, o.b(f), in.radius_m, in.hold_box_m) + a.dot(c.g);
      ++r;
    }
    for (const auto& g : dirs) {
      // g'(c − node) + dist ≤ τ  ⇔  g'G_c z − τ ≤ g'node − dist − g'g_c
      alt.A.row(r) = (c.G.transpose() * g).transpose();
      alt.A(r, n - 1) -= 1.0;
      alt.b(r) = g.dot(ch.p_m) - ch.dist_m - g.dot(c.g);
      ++r;
    }
    dj.alternatives.push_back(std::move(alt));
    ids.push_back(ch.node);
  }
  solver::LinearRows none;  // τ ≥ fallback_tau
  none.A = Eigen::MatrixXd::Zero(1, n);
  none.A(0, n - 1) = -1.0;
  none.b = Eigen::VectorXd::Constant(1, -in.cost_to_go.fallback_tau);
  dj.alternatives.push_back(std::move(none));
  ids.push_back(-2);
  dj.label = "vehicle " + std::to_string(in.vehicle) + " cost-to-go node";
  B.add_disjunction(std::move(dj), {DisjunctionKind::cost_to_go, -1, pr.N, -1}, std::move(ids));
}

// τ for a candidate U (dN): the smallest over the node choices whose face rows c satisfies
// (tol), else fallback_tau.
double candidate_tau(const VehicleMpcInput& in, const Eigen::VectorXd& U, double tol) {
  const int d = in.model.dims, N = static_cast<int>(in.steps.size());
  const Eigen::VectorXd c = U.segment((N - 1) * d, d);
  double tau = in.cost_to_go.fallback_tau;
  const auto dirs = ctg_directions(d);
  for (const auto& ch : in.cost_to_go.choices) {
    bool ok = true;
    for (const auto& [k, f] : ch.faces) {
      const MpcObstacle& o = in.obstacles[static_cast<size_t>(k)];
      const Eigen::VectorXd a = o.A.row(f).transpose();
      ok = ok && a.dot(c) >= hover_face_offset(a, o.b(f), in.radius_m, in.hold_box_m) - tol;
    }
    if (!ok) continue;
    double t = -kInf;
    for (const auto& g : dirs) t = std::max(t, g.dot(c - ch.p_m) + ch.dist_m);
    tau = std::min(tau, t);
  }
  return std::clamp(tau, 0.0, kTauMax);
}

// Per disjunction the first alternative that holds at z (within tol); −1 if none.
std::vector<int> satisfied_alternatives(const solver::MiqpProblem& p, const Eigen::VectorXd& z,
                                        double tol) {
  std::vector<int> out;
  for (const auto& dj : p.disjunctions) {
    int found = -1;
    for (size_t a = 0; a < dj.alternatives.size() && found < 0; ++a) {
      const auto& alt = dj.alternatives[a];
      if (alt.A.rows() == 0 || ((alt.A * z - alt.b).array() <= tol).all())
        found = static_cast<int>(a);
    }
    out.push_back(found);
  }
  return out;
}

}  // namespace

double face_distance(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const Eigen::VectorXd& p) {
  return (A * p - b).maxCoeff();
}

MpcBuild build_vehicle_mpc(const VehicleMpcInput& in) {
  check_input(in);
  const int d = in.model.dims;
  const int N = static_cast<int>(in.steps.size());
  const bool ctg = cost_to_go_active(in);
  const int n = d * N + (ctg ? 1 : 0);  // [U; τ]
  Prediction pr = make_prediction(in, n, 0);
  Builder B(n);
  Cost J(n);
  add_own_cost(in, pr, true, J);
  if (ctg) add_cost_to_go(in, pr, B, J);
  add_stage_rows(in, pr, B);
  add_obstacle_rows(in, pr, B);
  add_terminal_obstacle_rows(in, pr, B);
  add_spatial_horizon(in, pr, B);
  for (const auto& nb : in.neighbours) {
    add_terminal_neighbour_rows(in, pr, nb, B);
    for (int t = 1; t <= N; ++t) {
      Affine pi = pr.position(t);
      Affine pj{Eigen::MatrixXd::Zero(d, n), nb.p_m[static_cast<size_t>(t)]};
      const double mi = own_inf_margin(in, t);
      const double mj = at_or_zero(nb.margin_m, t);
      if (nb.avoid && !in.inter_sample)
        add_avoidance(in.vehicle, nb.vehicle, t, pi, pj, in.d_safe_m + mi + mj, d, B);
      if (nb.avoid && in.inter_sample && !nb.union_samples.empty()) {
        add_union_avoidance(in, pr, nb, t, B);
      } else if (nb.avoid && in.inter_sample) {
        // inter-sample: the axis-side must hold at both ends of [t−1, t]; the relative position
        // of two vehicles moving linearly between samples is then on that side throughout
        Affine pi0 = pr.position(t - 1);
        Affine pj0{Eigen::MatrixXd::Zero(d, n), nb.p_m[static_cast<size_t>(t - 1)]};
        const double bound = in.d_safe_m + mi + mj;
        const double bound0 =
            in.d_safe_m + own_inf_margin(in, t - 1) + at_or_zero(nb.margin_m, t - 1);
        solver::Disjunction dj;
        std::vector<int> ids;
        for (int a = 0; a < d; ++a)
          for (int sg : {1, -1}) {
            solver::LinearRows alt;
            const bool end0_fixed = (t - 1 == 0);
            if (end0_fixed && sg * (pi0.g(a) - pj0.g(a)) < bound0 - 1e-9) continue;  // fails at p_0
            const int k = end0_fixed ? 1 : 2;
            alt.A.resize(k, n);
            alt.b.resize(k);
            alt.A.row(0) = -sg * (pi.G.row(a) - pj.G.row(a));
            alt.b(0) = -bound + sg * (pi.g(a) - pj.g(a));
            if (k == 2) {
              alt.A.row(1) = -sg * (pi0.G.row(a) - pj0.G.row(a));
              alt.b(1) = -bound0 + sg * (pi0.g(a) - pj0.g(a));
            }
            dj.alternatives.push_back(alt);
            ids.push_back(2 * a + (sg < 0 ? 1 : 0));
          }
        if (dj.alternatives.empty()) {
          add_avoidance(in.vehicle, nb.vehicle, t, pi, pj, bound, d,
                        B);  // too close at p_0: points only
        } else {
          dj.label = "vehicle " + std::to_string(in.vehicle) + " neighbour " +
                     std::to_string(nb.vehicle) + " segment t=" + std::to_string(t - 1);
          B.add_disjunction(std::move(dj), {DisjunctionKind::neighbour, nb.vehicle, t, -1},
                            std::move(ids));
        }
      }
      if (nb.connect) add_connectivity(pi, pj, in.d_com_m - mi - mj, d, B, nb.vehicle, t);
    }
  }
  MpcBuild out;
  Eigen::VectorXd lb = in.u_lb, ub = in.u_ub;
  if (ctg) {
    lb.conservativeResize(n);
    ub.conservativeResize(n);
    lb(n - 1) = 0.0;
    ub(n - 1) = kTauMax;
  }
  out.problem = finish(B, J, lb, ub);
  out.inequality_tags = B.rows.tags;
  out.Phi = pr.Phi;
  out.Gamma = pr.Gamma;
  out.keys = B.keys;
  out.alternative_ids = B.alt_ids;
  return out;
}

std::vector<int> warm_start_choices(const MpcBuild& build,
                                    const std::vector<DisjunctionChoice>& previous, int shift) {
  std::vector<int> ws(build.keys.size(), -1);
  if (previous.empty()) return ws;
  std::map<std::tuple<DisjunctionKind, int, int, int>, int> prev;
  int last_step = 0;  // the previous plan's largest step over the stepped kinds
  auto terminal = [](DisjunctionKind k) {
    return k == DisjunctionKind::obstacle_terminal || k == DisjunctionKind::neighbour_terminal ||
           k == DisjunctionKind::cost_to_go;
  };
  // per (terminal kind, object): the box's own choice (the smallest step: N; after-points > N)
  std::map<std::pair<DisjunctionKind, int>, std::pair<int, int>> box_choice;
  for (const auto& c : previous) {
    prev[{c.kind, c.object, c.step, c.sub}] = c.alternative_id;
    if (!terminal(c.kind)) {
      last_step = std::max(last_step, c.step);
    } else {
      auto [it, fresh] = box_choice.try_emplace({c.kind, c.object}, c.step, c.alternative_id);
      if (!fresh && c.step < it->second.first) it->second = {c.step, c.alternative_id};
    }
  }
  auto lookup = [&](DisjunctionKind kind, int object, int step, int sub = 0) {
    auto it = prev.find({kind, object, step, sub});
    return it == prev.end() ? -1 : it->second;
  };
  for (size_t k = 0; k < build.keys.size(); ++k) {
    const auto& key = build.keys[k];
    int id = -1;
    if (terminal(key.kind)) {
      // the candidate keeps its hover point c: the same alternative as before
      id = lookup(key.kind, key.object, key.step);
    } else {
      // the shifted step; the last step has no shifted predecessor (as before the hover box:
      // the previous plan's choice at the largest step of any kind, if it has one)
      const int s = std::min(key.step + shift, last_step);
      if (key.step + shift <= last_step) id = lookup(key.kind, key.object, s, key.sub);
      if (id < 0) {
        // beyond the previous horizon the candidate holds c: the face (obstacles) or axis-side
        // (neighbours' boxes) that kept the hover box clear keeps these steps clear too
        const DisjunctionKind tk = key.kind == DisjunctionKind::neighbour
                                       ? DisjunctionKind::neighbour_terminal
                                       : DisjunctionKind::obstacle_terminal;
        auto box = box_choice.find({tk, key.object});
        if (box != box_choice.end()) id = box->second.second;
      }
      if (id < 0 && key.step + shift > last_step) id = lookup(key.kind, key.object, s, key.sub);
    }
    if (id < 0) continue;
    const auto& ids = build.alternative_ids[k];
    auto pos = std::find(ids.begin(), ids.end(), id);
    if (pos != ids.end()) ws[k] = static_cast<int>(pos - ids.begin());
  }
  return ws;
}

std::string describe_inequality(const VehicleMpcInput& in, const InequalityTag& tag) {
  using Kind = InequalityTag::Kind;
  static const char* const kAxis[] = {"x", "y", "z"};
  auto axis_sign = [](int r) {
    return std::string(r % 2 == 0 ? "+" : "-") + kAxis[std::min(2, std::max(0, r / 2))];
  };
  const std::string at = " at t=" + std::to_string(tag.t);
  switch (tag.kind) {
    case Kind::stage: {
      const auto& sc = in.stage;
      int r = tag.r;
      if (r < sc.velocity_rows) return "velocity " + axis_sign(r) + at;
      r -= sc.velocity_rows;
      if (r < sc.acceleration_rows) return "acceleration " + axis_sign(r) + at;
      r -= sc.acceleration_rows;
      if (r < sc.workspace_rows) return "workspace " + axis_sign(r) + at;
      return "stage row " + std::to_string(tag.r) + at;
    }
    case Kind::hold_set:
      return "hover set row " + std::to_string(tag.r) + at;
    case Kind::hold_box:
      return "hover point inside the workspace " + axis_sign(tag.r) + at;
    case Kind::terminal_set:
      return "terminal set row " + std::to_string(tag.r) + at;
    case Kind::spatial_horizon:
      return "spatial horizon (27) face " + std::to_string(tag.r) + at;
    case Kind::connectivity:
      return "connectivity to vehicle " + std::to_string(tag.other) + " " + axis_sign(tag.r) + at;
    case Kind::unknown:
      break;
  }
  return "inequality" + at;
}

Eigen::VectorXd shifted_candidate(const std::vector<Eigen::VectorXd>& previous_u) {
  if (previous_u.empty()) return {};
  const Eigen::Index d = previous_u.front().size();
  const size_t N = previous_u.size();
  Eigen::VectorXd U(d * static_cast<Eigen::Index>(N));
  for (size_t t = 0; t < N; ++t)
    U.segment(static_cast<Eigen::Index>(t) * d, d) = previous_u[std::min(t + 1, N - 1)];
  return U;
}

MpcSolution solve_vehicle_mpc(const VehicleMpcInput& in, solver::MiqpSolver& solver,
                              const solver::MiqpSettings& settings,
                              const std::vector<DisjunctionChoice>& previous, int shift,
                              const Eigen::VectorXd* candidate) {
  const auto t0 = Clock::now();
  MpcBuild build = build_vehicle_mpc(in);
  std::vector<int> ws = warm_start_choices(build, previous, shift);
  MpcSolution sol;
  sol.build_time_s = seconds_since(t0);
  sol.disjunctions = static_cast<int>(build.problem.disjunctions.size());
  solver::MiqpResult r = solver.solve(build.problem, settings, ws);
  sol.status = r.status;
  sol.nodes = r.nodes;
  sol.solve_time_s = r.solve_time_s;
  sol.message = r.message;
  Eigen::VectorXd cand;
  if (candidate != nullptr) {
    cand = *candidate;
    if (cost_to_go_active(in) && cand.size() + 1 == build.problem.H.rows()) {
      cand.conservativeResize(cand.size() + 1);
      cand(cand.size() - 1) = candidate_tau(in, *candidate, settings.feasibility_tol);
    }
  }
  solver::SolutionCheck cand_check;
  if (!solver::has_solution(r.status) && cand.size() == build.problem.H.rows()) {
    cand_check = solver::check_solution(build.problem, cand, settings.feasibility_tol);
    if (!cand_check.feasible) {
      char b[64];
      std::snprintf(b, sizeof(b), " by %.3g", cand_check.worst_violation);
      const int row = cand_check.worst_inequality;
      sol.candidate_violation =
          "shifted candidate violates " +
          (row >= 0 && row < static_cast<int>(build.inequality_tags.size())
               ? describe_inequality(in, build.inequality_tags[static_cast<size_t>(row)])
               : cand_check.worst_constraint) +
          b;
    }
  }
  if (cand_check.feasible) {
    // A9: the search ended without a point although the shifted candidate is one (a node limit
    // before the first incumbent): fly the candidate, say so
    sol.message = std::string("solver: ") + solver::to_string(r.status) +
                  (r.message.empty() ? "" : " (" + r.message + ")") +
                  "; flying the shifted candidate";
    sol.status = solver::MiqpStatus::node_limit;
    sol.from_candidate = true;
    r.z = cand;
    r.objective = solver::objective_value(build.problem, r.z);
    r.chosen = satisfied_alternatives(build.problem, r.z, settings.feasibility_tol);
    r.status = sol.status;
  }
  if (!solver::has_solution(r.status) || !r.z.allFinite()) {
    if (solver::has_solution(r.status)) sol.status = solver::MiqpStatus::error;
    sol.cost = kInf;
    return sol;
  }
  sol.cost = r.objective;
  const int d = in.model.dims, nx = 2 * d, N = static_cast<int>(in.steps.size());
  sol.U = r.z.head(d * N);  // (without τ, the cost-to-go's extra variable)
  Eigen::VectorXd X = build.Phi * in.x0 + build.Gamma * sol.U;
  sol.x.push_back(in.x0);
  for (int t = 1; t <= N; ++t) sol.x.push_back(X.segment((t - 1) * nx, nx));
  for (int t = 0; t < N; ++t) sol.u.push_back(r.z.segment(t * d, d));
  for (size_t k = 0; k < build.keys.size(); ++k) {
    DisjunctionChoice c = build.keys[k];
    const int ch = k < r.chosen.size() ? r.chosen[k] : -1;
    if (ch >= 0 && ch < static_cast<int>(build.alternative_ids[k].size()))
      c.alternative_id = build.alternative_ids[k][static_cast<size_t>(ch)];
    sol.choices.push_back(c);
  }
  return sol;
}

// ---- centralized

namespace {
struct CentralLayout {
  std::vector<Prediction> pred;
  int n = 0;
};
CentralLayout layout(const CentralizedInput& in) {
  CentralLayout L;
  if (in.vehicles.empty()) throw std::invalid_argument("build_centralized_mpc: vehicles is empty");
  const int d = in.vehicles.front().mpc.model.dims;
  const int N = static_cast<int>(in.vehicles.front().mpc.steps.size());
  for (size_t i = 0; i < in.vehicles.size(); ++i) {
    const auto& v = in.vehicles[i].mpc;
    if (v.model.dims != d || static_cast<int>(v.steps.size()) != N)
      throw std::invalid_argument("build_centralized_mpc: vehicles[" + std::to_string(i) +
                                  "] has a different dims or horizon");
    check_input(v);
  }
  L.n = d * N * static_cast<int>(in.vehicles.size());
  for (size_t i = 0; i < in.vehicles.size(); ++i)
    L.pred.push_back(make_prediction(in.vehicles[i].mpc, L.n, static_cast<int>(i) * d * N));
  return L;
}
}  // namespace

solver::MiqpProblem build_centralized_mpc(const CentralizedInput& in) {
  CentralLayout L = layout(in);
  const int m = static_cast<int>(in.vehicles.size());
  const int d = L.pred.front().d, N = L.pred.front().N;
  Builder B(L.n);
  Cost J(L.n);
  Eigen::VectorXd lb(L.n), ub(L.n);
  for (int i = 0; i < m; ++i) {
    const auto& cv = in.vehicles[static_cast<size_t>(i)];
    const auto& v = cv.mpc;
    const Prediction& pr = L.pred[static_cast<size_t>(i)];
    lb.segment(i * d * N, d * N) = v.u_lb;
    ub.segment(i * d * N, d * N) = v.u_ub;
    VehicleMpcInput own = v;
    own.neighbours.clear();
    own.vehicle = i;
    add_stage_rows(own, pr, B);
    add_obstacle_rows(own, pr, B);
    add_terminal_obstacle_rows(own, pr, B);
    add_spatial_horizon(own, pr, B);
    if (cv.parent < 0) {
      add_own_cost(own, pr, true, J);
    } else {
      if (cv.parent >= m || cv.parent == i)
        throw std::invalid_argument("build_centralized_mpc: vehicles[" + std::to_string(i) +
                                    "].parent = " + std::to_string(cv.parent));
      const Prediction& pj = L.pred[static_cast<size_t>(cv.parent)];
      // (15) wingman: ‖p^i_t − p^j_t − L‖²_Q + ‖u^i_t − p^j_t − L‖²_R, F(x^i_N − [p^j_N + L; 0])
      for (int t = 0; t < N; ++t) {
        Affine e = pr.position(t);
        Affine q = pj.position(t);
        e.G -= q.G;
        e.g -= q.g + cv.separation_m;
        J.add(e, v.Q);
        Affine u = pr.input(t);
        u.G -= q.G;
        u.g -= q.g + cv.separation_m;
        J.add(u, v.R);
      }
      Affine x = pr.state(N);
      Affine q = pj.position(N);
      x.G.topRows(d) -= q.G;
      x.g.head(d) -= q.g + cv.separation_m;
      J.add(x, v.P);
    }
  }
  auto margin = [&](int i, int t) {
    return at_or_zero(in.vehicles[static_cast<size_t>(i)].margin_m, t);
  };
  for (auto [i, j] : in.avoid_pairs)
    for (int t = 1; t <= N; ++t)
      add_avoidance(i, j, t, L.pred[static_cast<size_t>(i)].position(t),
                    L.pred[static_cast<size_t>(j)].position(t),
                    in.vehicles[static_cast<size_t>(i)].mpc.d_safe_m + margin(i, t) + margin(j, t),
                    d, B);
  for (auto [i, j] : in.connect_pairs)
    for (int t = 1; t <= N; ++t)
      add_connectivity(
          L.pred[static_cast<size_t>(i)].position(t), L.pred[static_cast<size_t>(j)].position(t),
          in.vehicles[static_cast<size_t>(i)].mpc.d_com_m - margin(i, t) - margin(j, t), d, B, j,
          t);
  return finish(B, J, lb, ub);
}

CentralizedSolution solve_centralized_mpc(const CentralizedInput& in, solver::MiqpSolver& solver,
                                          const solver::MiqpSettings& settings) {
  const auto t0 = Clock::now();
  solver::MiqpProblem prob = build_centralized_mpc(in);
  CentralLayout L = layout(in);
  CentralizedSolution out;
  out.build_time_s = seconds_since(t0);
  out.disjunctions = static_cast<int>(prob.disjunctions.size());
  solver::MiqpResult r = solver.solve(prob, settings);
  out.status = r.status;
  out.nodes = r.nodes;
  out.solve_time_s = r.solve_time_s;
  out.message = r.message;
  if (!solver::has_solution(r.status) || !r.z.allFinite()) {
    out.cost = kInf;
    return out;
  }
  out.cost = r.objective;
  for (size_t i = 0; i < L.pred.size(); ++i) {
    const Prediction& pr = L.pred[i];
    MpcSolution s;
    s.status = r.status;
    s.cost = r.objective;
    s.U = r.z.segment(pr.offset, pr.d * pr.N);
    for (int t = 0; t <= pr.N; ++t) {
      Affine x = pr.state(t);
      s.x.push_back(x.G * r.z + x.g);
    }
    for (int t = 0; t < pr.N; ++t) s.u.push_back(s.U.segment(t * pr.d, pr.d));
    out.vehicles.push_back(std::move(s));
  }
  return out;
}

}  // namespace skein::controller
