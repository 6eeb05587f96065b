// How far a convex piece reaches beyond the part of a body it stands for (decompose.h,
// pocket_depth): the one-sided Hausdorff distance from the piece to the part, on a grid.
//
// Why this measure: for every point p, d(p, hull) >= d(p, part) - h (the nearest hull point q of
// p has d(q, part) <= h, and distance is 1-Lipschitz), so h bounds the clearance the hull gives
// away anywhere, inside it or around it; and when h < r no ball of radius r (a vehicle) fits
// between the part and its hull. Sampling is the standard way to estimate it (Cignoni et al.'s
// Metro, 1998): every point of the hull lies within half a cell diagonal of a grid point, and
// distance is 1-Lipschitz, so the grid's maximum is within spacing·√3/2 of h.
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#include "geometry/decompose.h"
#include "geometry/ground_truth_internal.h"
#include "geometry/polytope.h"

namespace skein::geometry {

namespace {

using Vec3 = Eigen::Vector3d;

// Grid offsets within a cell (fractions of the spacing), irrational-looking so that a column
// does not run exactly through the vertices and edges of meshes built on round coordinates
// (where a crossing would count twice or not at all)
constexpr double kOffX = 0.5 + 0.0731;
constexpr double kOffY = 0.5 - 0.0419;
constexpr double kOffZ = 0.5 + 0.0177;
// the climb: from this many of the deepest grid points, at most this many steps each
constexpr std::size_t kClimbStarts = 4;
constexpr int kClimbSteps = 200;

// The heights at which the vertical line through (x, y) crosses triangle (a, b, c), and the
// sign of its normal's z (+1 leaving the solid upwards, -1 entering). None when it misses.
bool column_crossing(double x, double y, const Vec3& a, const Vec3& b, const Vec3& c, double& z,
                     int& sign) {
  const double d = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
  if (d == 0.0) return false;  // vertical triangle: a line parallel to it
  const double u = ((b.x() - x) * (c.y() - y) - (c.x() - x) * (b.y() - y)) / d;
  const double v = ((c.x() - x) * (a.y() - y) - (a.x() - x) * (c.y() - y)) / d;
  const double w = 1.0 - u - v;
  if (u < 0.0 || v < 0.0 || w < 0.0) return false;
  z = u * a.z() + v * b.z() + w * c.z();
  sign = d > 0.0 ? 1 : -1;
  return true;
}

// The part as the measure sees it: a BVH of its triangles (distances) and its triangles binned
// by grid column (inside test by the parity of a column's crossings).
class PocketGrid {
 public:
  PocketGrid(const TriangleMesh& part, const ConvexPolytope& hull, double spacing_m)
      : part_(part), A_(hull.A()), b_(hull.b()) {
    lo_ = hull.vertices().front();
    Vec3 hi = lo_;
    for (const auto& v : hull.vertices()) {
      lo_ = lo_.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    const Vec3 ext = hi - lo_;
    const double s_req = std::max(spacing_m, ext.maxCoeff() / static_cast<double>(kPocketMaxCells));
    for (int a = 0; a < 3; ++a) {
      n_[a] = std::max(1, static_cast<int>(std::ceil(ext[a] / s_req)));
      s_[a] = ext[a] / n_[a];
    }
    bin_triangles();
    internal::build_bvh(part, bvh_);
  }

  double spacing() const { return s_.maxCoeff(); }
  double slack(const Vec3& p) const { return (A_ * p - b_).maxCoeff(); }

  // distance from p to the part's surface, and the unit direction away from its nearest point
  // (the distance's gradient)
  double distance(const Vec3& p, Vec3* away) const {
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = p;
    fcl::DistanceResultd res;
    fcl::distance(&bvh_, fcl::Transform3d::Identity(), &point_, tf, request_, res);
    if (away) {
      const Vec3 g = p - res.nearest_points[0];
      *away = g.norm() > 0 ? Vec3(g / g.norm()) : Vec3::Zero();
    }
    return res.min_distance;
  }

  // Every grid point outside the part and within half a cell diagonal of the hull, measured;
  // the deepest inside the hull kept in `best`. False once the depth passes stop_above.
  bool scan(PocketDepth& out, std::vector<std::pair<double, Vec3>>& best, double stop_above,
            const StopToken& stop, const std::string& stage) const {
    const double reach = 0.5 * s_.norm();
    std::vector<std::pair<double, int>> hits;
    for (int i = 0; i < n_[0]; ++i) {
      stop.check(stage);
      const double x = lo_.x() + (i + kOffX) * s_.x();
      for (int j = 0; j < n_[1]; ++j) {
        const double y = lo_.y() + (j + kOffY) * s_.y();
        crossings(i, j, x, y, hits);
        std::size_t h = 0;
        int winding = 0;  // crossings below the point, signed: inside the part where nonzero
        for (int k = 0; k < n_[2]; ++k) {
          const Vec3 p(x, y, lo_.z() + (k + kOffZ) * s_.z());
          while (h < hits.size() && hits[h].first < p.z()) winding -= hits[h++].second;
          if (winding != 0 || slack(p) > reach) continue;  // inside the part, or not near the hull
          const double d = distance(p, nullptr);
          ++out.samples;
          out.depth_m = std::max(out.depth_m, d);
          if (out.depth_m > stop_above) return false;
          if (slack(p) <= 0.0) keep_best(best, {d, p});
        }
      }
    }
    return true;
  }

  // From p (inside the hull, outside the part), climb the distance within the hull: a compass
  // search along the gradient, the gradient slid along the face it meets, and the axes, with
  // steps shorter than the distance itself (a step never crosses the part's surface).
  double climb(Vec3 p, int& samples) const {
    double step = 0.5 * spacing();
    Vec3 away;
    double d = distance(p, &away);
    for (int it = 0; it < kClimbSteps && step > spacing() / 256; ++it) {
      std::vector<Vec3> dirs = {away};
      Eigen::Index f = 0;
      const double sl = (A_ * p - b_).maxCoeff(&f);
      const Vec3 a = A_.row(f).transpose();
      if (sl > -step && a.dot(away) > 0) {
        const Vec3 slid = away - a.dot(away) * a;
        if (slid.norm() > 1e-9) dirs.push_back(slid.normalized());
      }
      for (int k = 0; k < 3; ++k) {
        dirs.push_back(Vec3::Unit(k));
        dirs.push_back(-Vec3::Unit(k));
      }
      bool moved = false;
      for (const Vec3& u : dirs) {
        const Vec3 q = p + std::min(step, 0.9 * d) * u;
        if (slack(q) > 0.0) continue;
        Vec3 away_q;
        const double dq = distance(q, &away_q);
        ++samples;
        if (dq > d) {
          p = q;
          d = dq;
          away = away_q;
          moved = true;
          break;
        }
      }
      if (!moved) step *= 0.5;
    }
    return d;
  }

 private:
  static void keep_best(std::vector<std::pair<double, Vec3>>& list, std::pair<double, Vec3> c) {
    list.push_back(std::move(c));
    std::sort(list.begin(), list.end(),
              [](const auto& x, const auto& y) { return x.first > y.first; });
    if (list.size() > kClimbStarts) list.pop_back();
  }

  // the column (index along axis a) whose line lies just below x
  int column(double x, int a) const {
    return std::clamp(static_cast<int>(std::floor((x - lo_[a]) / s_[a] - (a == 0 ? kOffX : kOffY))),
                      -1, n_[a] - 1);
  }

  // the part's triangles by the columns their xy boxes cover (column i's line is at
  // lo + (i + off)·s: those with the box's lo <= line <= hi)
  void bin_triangles() {
    columns_.assign(static_cast<std::size_t>(n_[0]) * n_[1], {});
    for (std::size_t t = 0; t < part_.triangles.size(); ++t) {
      const auto& tri = part_.triangles[t];
      const Vec3& p0 = part_.vertices_m[static_cast<std::size_t>(tri[0])];
      const Vec3& p1 = part_.vertices_m[static_cast<std::size_t>(tri[1])];
      const Vec3& p2 = part_.vertices_m[static_cast<std::size_t>(tri[2])];
      const Vec3 tlo = p0.cwiseMin(p1).cwiseMin(p2), thi = p0.cwiseMax(p1).cwiseMax(p2);
      for (int i = std::max(column(tlo.x(), 0) + 1, 0); i <= column(thi.x(), 0); ++i)
        for (int j = std::max(column(tlo.y(), 1) + 1, 0); j <= column(thi.y(), 1); ++j)
          columns_[static_cast<std::size_t>(i) * n_[1] + j].push_back(static_cast<int>(t));
    }
  }

  // the heights (sorted) at which column (i, j), the vertical line through (x, y), crosses the
  // part, with the sign of each crossing
  void crossings(int i, int j, double x, double y,
                 std::vector<std::pair<double, int>>& hits) const {
    hits.clear();
    for (int t : columns_[static_cast<std::size_t>(i) * n_[1] + j]) {
      const auto& tri = part_.triangles[static_cast<std::size_t>(t)];
      double z = 0.0;
      int sign = 0;
      if (column_crossing(x, y, part_.vertices_m[static_cast<std::size_t>(tri[0])],
                          part_.vertices_m[static_cast<std::size_t>(tri[1])],
                          part_.vertices_m[static_cast<std::size_t>(tri[2])], z, sign))
        hits.emplace_back(z, sign);
    }
    std::sort(hits.begin(), hits.end());
  }

  const TriangleMesh& part_;
  const Eigen::MatrixXd& A_;
  const Eigen::VectorXd& b_;
  Vec3 lo_;
  Vec3 s_;
  int n_[3] = {1, 1, 1};
  std::vector<std::vector<int>> columns_;
  fcl::BVHModel<fcl::OBBRSSd> bvh_;
  fcl::Sphered point_{0.0};
  fcl::DistanceRequestd request_{true, false, 0.0, 0.0, 1e-10, fcl::GST_LIBCCD};
};

}  // namespace

PocketDepth pocket_depth(const TriangleMesh& part, const ConvexPolytope& hull, double spacing_m,
                         double stop_above_m, const StopToken& stop, const std::string& stage) {
  PocketDepth out;
  if (part.triangles.empty() || hull.vertices().empty()) return out;
  const PocketGrid grid(part, hull, spacing_m);
  out.spacing_m = grid.spacing();
  // the deepest grid points inside the hull, deepest first: where the climb starts
  std::vector<std::pair<double, Vec3>> best;
  if (!grid.scan(out, best, stop_above_m, stop, stage)) return out;
  // the climb only raises the estimate, and only to points of the hull, so it stays within the
  // grid's error while usually closing most of it
  for (const auto& start : best) {
    stop.check(stage);
    out.depth_m = std::max(out.depth_m, grid.climb(start.second, out.samples));
    if (out.depth_m > stop_above_m) return out;
  }
  return out;
}

}  // namespace skein::geometry
