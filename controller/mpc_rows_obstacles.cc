// The MPC's obstacle rows (mpc_internal.h): avoidance (25) of the predicted points, the
// inter-sample segments on one face, the spatial horizon (27) for pop-ups, and the hover box
// clear of every obstacle (robust_design.md §1.3-§1.4).
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "controller/mpc_internal.h"

namespace skein::controller::mpc_detail {

// obstacles (25) with r_v and the tightening of each face; inter-sample option
void add_obstacle_rows(const VehicleMpcInput& in, const Prediction& pr, Builder& B) {
  const int d = pr.d;
  if (in.obstacles.empty()) return;
  // the predicted positions once (each is a product through the horizon: making them per face
  // and step was half of the rows' cost with a body of many pieces)
  std::vector<Affine> positions;
  positions.reserve(static_cast<size_t>(pr.N) + 1);
  for (int t = 0; t <= pr.N; ++t) positions.push_back(pr.position(t));
  for (const auto& o : in.obstacles) {
    const int F = static_cast<int>(o.A.rows());
    // every face's row at every step, once: the point and the segment alternatives share them
    // (row t·F + f of rows/rhs)
    Eigen::MatrixXd rows(static_cast<Eigen::Index>(F) * (pr.N + 1), B.n);
    Eigen::VectorXd rhs_all(rows.rows());
    for (int t = 1; t <= pr.N; ++t) {
      const Affine& p = positions[static_cast<size_t>(t)];
      for (int f = 0; f < F; ++f) {
        // a_f' p_t ≥ b_f + r_v + m_t(a_f)   ⇔   −a_f' p_t ≤ −(b_f + r_v + m)
        const Eigen::VectorXd a = o.A.row(f).transpose();
        const Eigen::VectorXd row = -(p.G.transpose() * a);
        rows.row(t * F + f) = row.transpose();
        rhs_all(t * F + f) = -(o.b(f) + in.radius_m + position_margin(in, a, t)) + a.dot(p.g);
      }
    }
    // row k of an alternative: face f at step t
    auto put = [&](solver::LinearRows& alt, int k, int f, int t) {
      alt.A.row(k) = rows.row(t * F + f);
      alt.b(k) = rhs_all(t * F + f);
    };
    const Eigen::VectorXd p0 = in.x0.head(d);
    std::vector<bool> p0_clear(static_cast<size_t>(F));
    for (int f = 0; f < F; ++f)
      p0_clear[static_cast<size_t>(f)] = o.A.row(f).dot(p0) >= o.b(f) + in.radius_m - 1e-9;
    for (int t = 1; t <= pr.N; ++t) {
      // point form: one disjunction per predicted point (25)
      solver::Disjunction dj;
      std::vector<int> ids;
      dj.alternatives.reserve(static_cast<size_t>(F));
      ids.reserve(static_cast<size_t>(F));
      for (int f = 0; f < F; ++f) {
        solver::LinearRows alt;
        alt.A.resize(1, B.n);
        alt.b.resize(1);
        put(alt, 0, f, t);
        dj.alternatives.push_back(std::move(alt));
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
        put(alt, 0, f, t);
        if (k == 2) put(alt, 1, f, t - 1);
        sj.alternatives.push_back(std::move(alt));
        sids.push_back(f);
      }
      if (sj.alternatives.empty()) continue;  // p_0 inside the inflated obstacle: points only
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

}  // namespace skein::controller::mpc_detail
