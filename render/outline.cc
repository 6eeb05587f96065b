// Obstacle outlines. In the 3D views: the silhouette and crease edges of the mesh as the camera
// sees it. Seen from above: the boundary of the top-down projection, i.e. for a convex obstacle
// the 2D convex hull of its projected vertices — so the triangulation of a flat top face (which
// the edge test above cannot tell from a crease when every edge counts) never shows.
#include <algorithm>
#include <cmath>

#include "render/draw_internal.h"

namespace skein::render {

using detail::pose_ok;
using detail::Px;

namespace detail {

std::vector<Eigen::Vector2d> convex_hull_xy(std::vector<Eigen::Vector2d> p) {
  std::erase_if(p, [](const Eigen::Vector2d& v) { return !v.allFinite(); });
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  // the scale of the input sets what "collinear" means: a turn smaller than ~1e-12 of its area
  double scale = 0.0;
  for (const auto& v : p) scale = std::max(scale, v.cwiseAbs().maxCoeff());
  const double eps = 1e-12 * std::max(scale * scale, 1e-300);
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Eigen::Vector2d> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {  // lower chain
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= eps) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {  // upper chain
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= eps) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);  // the last point is the first again
  return h;
}

}  // namespace detail

void Renderer::Impl::mesh_outline(const std::shared_ptr<const geometry::TriangleMesh>& mesh,
                                  const Pose& pose, double width_px, const Rgba& color,
                                  LineStyle style, detail::Overlay* overlay, double crease_cos,
                                  double depth_bias) {
  std::string problem;
  if (!pose_ok(pose)) return;
  detail::MeshGpu* g = mesh_gpu(mesh, &problem);
  if (!g) return;
  const Eigen::Matrix3d N = pose.R_WB * pose.scale.cwiseInverse().asDiagonal();
  auto world = [&](int v) -> Eigen::Vector3d {
    return pose.p_WB_m +
           pose.R_WB * pose.scale.cwiseProduct(mesh->vertices_m[static_cast<size_t>(v)]);
  };
  std::vector<Eigen::Vector3d> normal_W(g->face_normals_B.size());
  std::vector<int> facing(g->face_normals_B.size());
  for (size_t f = 0; f < facing.size(); ++f) {
    normal_W[f] = (N * g->face_normals_B[f]).normalized();
    // towards the eye: along the view direction for an orthographic camera, else from the face
    const Eigen::Vector3d to_eye = orthographic
                                       ? Eigen::Vector3d(-view_dir_W)
                                       : Eigen::Vector3d(eye_W - world(mesh->triangles[f][0]));
    facing[f] = normal_W[f].dot(to_eye) > 1e-6;
  }
  // a silhouette edge separates a face turned to the camera from one turned away (or is a
  // border); a crease is a sharp edge between two visible faces
  for (size_t e = 0; e < g->edges.size(); ++e) {
    const auto [f0, f1] = g->edge_faces[e];
    const bool sil = f1 < 0 ? facing[f0] : facing[f0] != facing[f1];
    const bool crease =
        f1 >= 0 && facing[f0] && facing[f1] && normal_W[f0].dot(normal_W[f1]) < crease_cos;
    if (!sil && !crease) continue;
    auto pa = project(world(g->edges[e][0])), pb = project(world(g->edges[e][1]));
    if (!pa || !pb) continue;
    // pulled slightly towards the camera so that the faces the edge lies on do not hide it
    pa->z() -= depth_bias;
    pb->z() -= depth_bias;
    overlay->polyline({*pa, *pb}, width_px, color, style);
    if (style == LineStyle::solid && width_px > 1.2) {
      overlay->disc(*pa, 0.5 * width_px, color);
      overlay->disc(*pb, 0.5 * width_px, color);
    }
  }
}

std::vector<Eigen::Vector2d> Renderer::Impl::convex_outline_top_down(
    const geometry::TriangleMesh& mesh, const Pose& pose, double width_px, const Rgba& color,
    LineStyle style, detail::Overlay* overlay) {
  if (!pose_ok(pose) || mesh.vertices_m.empty()) return {};
  std::vector<Eigen::Vector2d> xy;
  xy.reserve(mesh.vertices_m.size());
  double z_top = -1e300;
  for (const auto& v : mesh.vertices_m) {
    const Eigen::Vector3d w = pose.p_WB_m + pose.R_WB * pose.scale.cwiseProduct(v);
    if (!w.allFinite()) continue;
    xy.push_back(w.head<2>());
    z_top = std::max(z_top, w.z());
  }
  std::vector<Eigen::Vector2d> hull = detail::convex_hull_xy(std::move(xy));
  if (hull.size() < 3) return hull;
  std::vector<Px> ring;
  ring.reserve(hull.size() + 1);
  for (const auto& v : hull) {
    if (auto p = project(Eigen::Vector3d(v.x(), v.y(), z_top))) ring.push_back(*p);
  }
  if (ring.size() < 3) return hull;
  ring.push_back(ring.front());  // closed
  overlay->polyline(ring, width_px, color, style);
  if (style == LineStyle::solid && width_px > 1.2) {
    // round corners (the polyline joins only sharp turns, and not at its closing point)
    for (size_t i = 0; i + 1 < ring.size(); ++i) overlay->disc(ring[i], 0.5 * width_px, color);
  }
  return hull;
}

}  // namespace skein::render
