// Cameras: the mode names, and where the camera sits for a snapshot — the framed box (explicit,
// the snapshot's, or its contents), then a top-down orthographic view with equal metres per
// pixel, a perspective view zoomed so the box fills the picture, or a chase view behind a
// vehicle. Pure matrix maths: no GL calls here (gl_backend.cc applies the result).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "render/draw_internal.h"

namespace skein::render {
namespace {

// --- matrices (column vectors, OpenGL clip conventions) -----------------------------------------
Eigen::Matrix4d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                        const Eigen::Vector3d& up) {
  const Eigen::Vector3d f = (target - eye).normalized();
  Eigen::Vector3d s = f.cross(up);
  if (s.norm() < 1e-9) s = f.cross(Eigen::Vector3d::UnitY());
  s.normalize();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Eigen::Matrix4d perspective(double fov_y, double aspect, double near, double far) {
  const double f = 1.0 / std::tan(0.5 * fov_y);
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = f / aspect;
  m(1, 1) = f;
  m(2, 2) = (far + near) / (near - far);
  m(2, 3) = 2.0 * far * near / (near - far);
  m(3, 2) = -1.0;
  return m;
}

Eigen::Matrix4d ortho(double l, double r, double b, double t, double n, double f) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = 2.0 / (r - l);
  m(1, 1) = 2.0 / (t - b);
  m(2, 2) = -2.0 / (f - n);
  m(0, 3) = -(r + l) / (r - l);
  m(1, 3) = -(t + b) / (t - b);
  m(2, 3) = -(f + n) / (f - n);
  return m;
}

Box3 framed_box(const SceneSnapshot& s, const CameraSpec& cam) {
  Box3 box;
  if (cam.framing_m) {
    box = *cam.framing_m;
  } else if (s.framing_m) {
    box = *s.framing_m;
  } else if (auto b = scene_bounds(s)) {
    box = *b;
  } else {
    box = Box3{Eigen::Vector3d(-5, -5, 0), Eigen::Vector3d(5, 5, 1)};
  }
  if (!box.min_m.allFinite() || !box.max_m.allFinite())
    box = Box3{Eigen::Vector3d(-5, -5, 0), Eigen::Vector3d(5, 5, 1)};
  box.min_m = box.min_m.cwiseMin(box.max_m);
  box.min_m.z() = std::min(box.min_m.z(), s.ground_z_m);
  box.max_m.z() = std::max(box.max_m.z(), s.ground_z_m);
  // a degenerate box (one vehicle, nothing else) still gets a few metres around it
  const Eigen::Vector3d size = box.max_m - box.min_m;
  const double span = std::max({size.x(), size.y(), 2.0});
  for (int i = 0; i < 2; ++i) {
    if (size[i] < 0.2 * span) {
      const double c = 0.5 * (box.min_m[i] + box.max_m[i]);
      box.min_m[i] = c - 0.1 * span;
      box.max_m[i] = c + 0.1 * span;
    }
  }
  const double m = std::max(cam.margin_fraction, 0.0) * std::max(size.x(), size.y());
  box.min_m.head<2>() -= Eigen::Vector2d::Constant(m);
  box.max_m.head<2>() += Eigen::Vector2d::Constant(m);
  return box;
}

}  // namespace

// --- public small pieces ------------------------------------------------------------------------
CameraMode parse_camera_mode(std::string_view name) {
  if (name == "top_down") return CameraMode::top_down;
  if (name == "perspective") return CameraMode::perspective;
  if (name == "chase") return CameraMode::chase;
  throw std::invalid_argument("camera: '" + std::string(name) +
                              "' is not one of top_down, perspective, chase");
}

std::string_view to_string(CameraMode mode) {
  switch (mode) {
    case CameraMode::top_down:
      return "top_down";
    case CameraMode::perspective:
      return "perspective";
    case CameraMode::chase:
      return "chase";
  }
  return "top_down";
}

std::optional<Eigen::Vector2d> CameraProjection::to_pixel(const Eigen::Vector3d& p) const {
  const Eigen::Vector4d c = view_projection * Eigen::Vector4d(p.x(), p.y(), p.z(), 1.0);
  if (!(c.w() > 1e-12)) return std::nullopt;
  return Eigen::Vector2d((c.x() / c.w() + 1.0) * 0.5 * width_px,
                         (1.0 - c.y() / c.w()) * 0.5 * height_px);
}

namespace detail {

CameraFrame place_camera(const SceneSnapshot& s, const CameraSpec& cam, CameraMode mode, int W,
                         int H, double hud_band) {
  const Box3 box = framed_box(s, cam);
  const Eigen::Vector3d centre = 0.5 * (box.min_m + box.max_m);
  const double aspect = static_cast<double>(W) / H;
  CameraFrame f;
  f.box = box;
  if (mode == CameraMode::top_down) {
    // equal metres per pixel on x and y; the box is fitted below the heads-up band
    const double ex = box.max_m.x() - box.min_m.x(), ey = box.max_m.y() - box.min_m.y();
    const double avail_h = std::max(1.0, H - hud_band);
    const double mpp = std::max(ex / W, ey / avail_h);
    const double row_c = hud_band + 0.5 * avail_h;  // pixel row of the box centre
    f.left = centre.x() - mpp * 0.5 * W;
    f.right = centre.x() + mpp * 0.5 * W;
    f.top = centre.y() + mpp * row_c;
    f.bottom = f.top - mpp * H;
    // the eye sits far above: a vehicle higher than an explicit framing box is still drawn
    // (24-bit depth over ~2 km still resolves 0.1 mm)
    const double ztop = box.max_m.z() + 1000.0;
    f.eye = Eigen::Vector3d(centre.x(), centre.y(), ztop);
    f.view = Eigen::Matrix4d::Identity();
    f.view(2, 3) = -ztop;
    f.projection = ortho(f.left, f.right, f.bottom, f.top, 0.5, ztop - box.min_m.z() + 1000.0);
    f.ortho = true;
  } else if (mode == CameraMode::perspective) {
    const Eigen::Vector3d dir(std::cos(cam.elevation_rad) * std::cos(cam.azimuth_rad),
                              std::cos(cam.elevation_rad) * std::sin(cam.azimuth_rad),
                              std::sin(cam.elevation_rad));
    const Eigen::Matrix4d rot = look_at(dir, Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d right = rot.block<1, 3>(0, 0).transpose(),
                          up = rot.block<1, 3>(1, 0).transpose();
    const double ty = std::tan(0.5 * cam.fov_y_rad), tx = ty * aspect;
    // the nearest eye distance along `dir` at which every corner of the box is inside the view
    double d = 1.0, dmin = 1e300, dmax = 0.0;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d corner((i & 1) ? box.max_m.x() : box.min_m.x(),
                                   (i & 2) ? box.max_m.y() : box.min_m.y(),
                                   (i & 4) ? box.max_m.z() : box.min_m.z());
      const Eigen::Vector3d q = corner - centre;
      d = std::max(
          {d, q.dot(dir) + std::abs(q.dot(right)) / tx, q.dot(dir) + std::abs(q.dot(up)) / ty});
    }
    f.eye = centre + d * dir;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d corner((i & 1) ? box.max_m.x() : box.min_m.x(),
                                   (i & 2) ? box.max_m.y() : box.min_m.y(),
                                   (i & 4) ? box.max_m.z() : box.min_m.z());
      const double depth = (f.eye - corner).dot(dir);
      dmin = std::min(dmin, depth);
      dmax = std::max(dmax, depth);
    }
    f.view = look_at(f.eye, centre, Eigen::Vector3d::UnitZ());
    f.projection = perspective(cam.fov_y_rad, aspect, std::max(0.05, 0.5 * dmin), 1.5 * dmax + 1.0);
    f.ortho = false;
    // the box's far side shrinks in perspective: re-centre and zoom its projected outline into
    // the picture below the heads-up band (a 2D affine map applied after the projection)
    Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector4d corner((i & 1) ? box.max_m.x() : box.min_m.x(),
                                   (i & 2) ? box.max_m.y() : box.min_m.y(),
                                   (i & 4) ? box.max_m.z() : box.min_m.z(), 1.0);
      const Eigen::Vector4d c = f.projection * f.view * corner;
      const Eigen::Vector2d ndc = c.head<2>() / c.w();
      lo = lo.cwiseMin(ndc);
      hi = hi.cwiseMax(ndc);
    }
    const double m = 0.03, top_ndc = 1.0 - 2.0 * hud_band / H;
    const Eigen::Vector2d tlo(-1.0 + m, -1.0 + m), thi(1.0 - m, top_ndc - m);
    const double k = std::min((thi.x() - tlo.x()) / std::max(hi.x() - lo.x(), 1e-9),
                              (thi.y() - tlo.y()) / std::max(hi.y() - lo.y(), 1e-9));
    const Eigen::Vector2d shift = 0.5 * (tlo + thi) - k * 0.5 * (lo + hi);
    Eigen::Matrix4d fit = Eigen::Matrix4d::Identity();
    fit(0, 0) = k;
    fit(1, 1) = k;
    fit(0, 3) = shift.x();
    fit(1, 3) = shift.y();
    f.projection = fit * f.projection;
  } else {
    const VehicleVisual& v = s.vehicles[static_cast<size_t>(cam.chase_vehicle)];
    Eigen::Vector3d heading = v.pose.R_WB.col(0);
    heading.z() = 0.0;
    heading = heading.norm() > 1e-6 ? heading.normalized() : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d p = v.pose.p_WB_m;
    f.eye = p - cam.chase_distance_m * heading + cam.chase_height_m * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d target = p + 0.5 * cam.chase_distance_m * heading;
    f.view = look_at(f.eye, target, Eigen::Vector3d::UnitZ());
    const double far = (box.max_m - box.min_m).norm() + (f.eye - centre).norm() + 10.0;
    f.projection = perspective(cam.fov_y_rad, aspect, 0.05, far);
    f.ortho = false;
  }
  return f;
}

}  // namespace detail
}  // namespace skein::render
