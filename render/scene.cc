#include "render/scene.h"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace skein::render {
namespace {

struct NamedColor {
  std::string_view name;
  Rgba color;
};

constexpr std::array<NamedColor, 14> kNamedColors{{
    {"black", {0.0f, 0.0f, 0.0f, 1.0f}},
    {"white", {1.0f, 1.0f, 1.0f, 1.0f}},
    {"red", {0.85f, 0.16f, 0.13f, 1.0f}},
    {"green", {0.10f, 0.62f, 0.18f, 1.0f}},
    {"blue", {0.10f, 0.30f, 0.85f, 1.0f}},
    {"cyan", {0.0f, 0.70f, 0.80f, 1.0f}},
    {"magenta", {0.80f, 0.10f, 0.75f, 1.0f}},
    {"yellow", {0.95f, 0.80f, 0.05f, 1.0f}},
    {"orange", {0.95f, 0.50f, 0.05f, 1.0f}},
    {"grey", {0.50f, 0.50f, 0.50f, 1.0f}},
    {"gray", {0.50f, 0.50f, 0.50f, 1.0f}},
    {"purple", {0.45f, 0.20f, 0.65f, 1.0f}},
    {"brown", {0.55f, 0.33f, 0.15f, 1.0f}},
    {"darkgrey", {0.25f, 0.25f, 0.25f, 1.0f}},
}};

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

void grow(std::optional<Box3>* box, const Eigen::Vector3d& p) {
  if (!p.allFinite()) return;
  if (!*box) {
    *box = Box3{p, p};
    return;
  }
  (*box)->min_m = (*box)->min_m.cwiseMin(p);
  (*box)->max_m = (*box)->max_m.cwiseMax(p);
}

Eigen::Vector3d apply(const Pose& pose, const Eigen::Vector3d& v_B) {
  return pose.p_WB_m + pose.R_WB * pose.scale.cwiseProduct(v_B);
}

// The built-in quadrotor's half-span: keeps scene_bounds in step with the default vehicle mesh.
constexpr double kDefaultVehicleRadiusM = 0.3;

void pose_problems(const Pose& pose, const std::string& where, std::vector<std::string>* out) {
  if (!pose.R_WB.allFinite() || !pose.p_WB_m.allFinite() || !pose.scale.allFinite()) {
    out->push_back(where + ".pose: non-finite value");
    return;
  }
  if ((pose.R_WB.transpose() * pose.R_WB - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
      pose.R_WB.determinant() < 0.0) {
    out->push_back(where + ".pose.R_WB: not a rotation matrix");
  }
  if ((pose.scale.array() <= 0.0).any()) {
    std::ostringstream s;
    s << where << ".pose.scale: must be > 0, got (" << pose.scale.transpose() << ")";
    out->push_back(s.str());
  }
}

void mesh_problems(const std::shared_ptr<const geometry::TriangleMesh>& mesh,
                   const std::string& where, bool allow_null, std::vector<std::string>* out) {
  if (!mesh) {
    if (!allow_null) out->push_back(where + ".mesh: null");
    return;
  }
  const int n = static_cast<int>(mesh->vertices_m.size());
  for (int i = 0; i < n; ++i) {
    if (!mesh->vertices_m[i].allFinite()) {
      out->push_back(where + ".mesh: vertex " + std::to_string(i) + " is not finite");
      return;
    }
  }
  for (size_t t = 0; t < mesh->triangles.size(); ++t) {
    for (int idx : mesh->triangles[t]) {
      if (idx < 0 || idx >= n) {
        out->push_back(where + ".mesh: triangle " + std::to_string(t) + " index " +
                       std::to_string(idx) + " out of range (" + std::to_string(n) + " vertices)");
        return;
      }
    }
  }
}

}  // namespace

Rgba parse_color(std::string_view text) {
  if (!text.empty() && text[0] == '#' && (text.size() == 7 || text.size() == 9)) {
    std::array<float, 4> c{0, 0, 0, 1};
    bool ok = true;
    for (size_t i = 0; i + 1 < text.size(); i += 2) {
      const int hi = hex_digit(text[i + 1]);
      const int lo = i + 2 < text.size() ? hex_digit(text[i + 2]) : -1;
      if (hi < 0 || lo < 0) {
        ok = false;
        break;
      }
      c[i / 2] = static_cast<float>(hi * 16 + lo) / 255.0f;
    }
    if (ok) return {c[0], c[1], c[2], c[3]};
  }
  std::string lower(text);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  for (const auto& named : kNamedColors) {
    if (named.name == lower) return named.color;
  }
  throw std::invalid_argument(
      "colour: '" + std::string(text) +
      "' is neither #rrggbb, #rrggbbaa nor a known name (black, white, red, green, "
      "blue, cyan, magenta, yellow, orange, grey, purple, brown)");
}

Rgba vehicle_color(int vehicle_index) {
  // Figs. 7-8 of the paper: leader black, wingman1 blue, wingman2 green, wingman3 cyan,
  // wingman4 magenta. Beyond five, Okabe-Ito colours that stay apart from those.
  static constexpr std::array<Rgba, 5> kPaper{{{0.0f, 0.0f, 0.0f, 1.0f},
                                               {0.10f, 0.30f, 0.85f, 1.0f},
                                               {0.10f, 0.62f, 0.18f, 1.0f},
                                               {0.0f, 0.70f, 0.80f, 1.0f},
                                               {0.80f, 0.10f, 0.75f, 1.0f}}};
  static constexpr std::array<Rgba, 5> kMore{{{0.90f, 0.62f, 0.0f, 1.0f},
                                              {0.34f, 0.71f, 0.91f, 1.0f},
                                              {0.84f, 0.37f, 0.0f, 1.0f},
                                              {0.55f, 0.35f, 0.65f, 1.0f},
                                              {0.45f, 0.45f, 0.45f, 1.0f}}};
  if (vehicle_index < 0) vehicle_index = 0;
  if (vehicle_index < 5) return kPaper[static_cast<size_t>(vehicle_index)];
  return kMore[static_cast<size_t>((vehicle_index - 5) % 5)];
}

std::optional<Box3> scene_bounds(const SceneSnapshot& s) {
  std::optional<Box3> box;
  for (const auto& o : s.obstacles) {
    if (!o.mesh) continue;
    for (const auto& v : o.mesh->vertices_m) grow(&box, apply(o.pose, v));
  }
  for (const auto& v : s.vehicles) {
    if (v.mesh) {
      for (const auto& p : v.mesh->vertices_m) grow(&box, apply(v.pose, p));
    } else if (finite(v.pose.p_WB_m)) {
      const Eigen::Vector3d r =
          Eigen::Vector3d::Constant(kDefaultVehicleRadiusM * v.pose.scale.maxCoeff());
      grow(&box, v.pose.p_WB_m - r);
      grow(&box, v.pose.p_WB_m + r);
    }
  }
  for (const auto* lines : {&s.trails, &s.lines}) {
    for (const auto& l : *lines) {
      for (const auto& p : l.points_m) grow(&box, p);
    }
  }
  for (const auto& t : s.targets) grow(&box, t.position_m);
  for (const auto& p : s.points) grow(&box, p.position_m);
  for (const auto& c : s.circles) {
    if (!std::isfinite(c.radius_m)) continue;
    grow(&box, c.center_m - Eigen::Vector3d(c.radius_m, c.radius_m, 0.0));
    grow(&box, c.center_m + Eigen::Vector3d(c.radius_m, c.radius_m, 0.0));
  }
  for (const auto& l : s.labels) grow(&box, l.anchor_m);
  return box;
}

std::vector<std::string> validate_snapshot(const SceneSnapshot& s) {
  std::vector<std::string> out;
  for (size_t i = 0; i < s.obstacles.size(); ++i) {
    const std::string where = "obstacles[" + std::to_string(i) + "]";
    mesh_problems(s.obstacles[i].mesh, where, false, &out);
    pose_problems(s.obstacles[i].pose, where, &out);
  }
  for (size_t i = 0; i < s.vehicles.size(); ++i) {
    const std::string where = "vehicles[" + std::to_string(i) + "]";
    mesh_problems(s.vehicles[i].mesh, where, true, &out);
    pose_problems(s.vehicles[i].pose, where, &out);
  }
  auto line_problems = [&out](const std::vector<Polyline>& lines, const std::string& field) {
    for (size_t i = 0; i < lines.size(); ++i) {
      if (!(lines[i].width_px > 0.0) || !std::isfinite(lines[i].width_px)) {
        out.push_back(field + "[" + std::to_string(i) + "].width_px: must be > 0, got " +
                      std::to_string(lines[i].width_px));
      }
    }
  };
  line_problems(s.trails, "trails");
  line_problems(s.lines, "lines");
  for (size_t i = 0; i < s.circles.size(); ++i) {
    if (!(s.circles[i].radius_m > 0.0) || !std::isfinite(s.circles[i].radius_m)) {
      out.push_back("circles[" + std::to_string(i) + "].radius_m: must be > 0, got " +
                    std::to_string(s.circles[i].radius_m));
    }
    if (!finite(s.circles[i].center_m))
      out.push_back("circles[" + std::to_string(i) + "].center_m: non-finite");
  }
  for (size_t i = 0; i < s.targets.size(); ++i) {
    if (!finite(s.targets[i].position_m))
      out.push_back("targets[" + std::to_string(i) + "].position_m: non-finite");
  }
  for (size_t i = 0; i < s.points.size(); ++i) {
    if (!finite(s.points[i].position_m))
      out.push_back("points[" + std::to_string(i) + "].position_m: non-finite");
  }
  if (s.framing_m) {
    const Box3& b = *s.framing_m;
    if (!b.min_m.allFinite() || !b.max_m.allFinite() || (b.max_m.array() < b.min_m.array()).any()) {
      out.push_back("framing_m: min must be <= max and finite");
    }
  }
  return out;
}

}  // namespace skein::render
