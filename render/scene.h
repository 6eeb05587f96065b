// The abstract scene: plain data that says WHAT to draw, built by the co-simulation loop from
// the state of one instant, then handed to a Renderer that says HOW (two steps, like MuJoCo's
// mjv_updateScene → mjr_render). Nothing here knows OpenGL, Bullet or the controller, so a
// snapshot can be built, copied, logged or compared in any thread without a GL context.
//
// Frames and units: world frame W is right-handed, z up, metres; the paper's figures are the
// x-y plane seen from above (x right, y up). Colours are linear RGBA in [0, 1].
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/mesh.h"

namespace skein::render {

// --- colours -------------------------------------------------------------------------------
struct Rgba {
  float r = 0.0f, g = 0.0f, b = 0.0f, a = 1.0f;  // each in [0, 1]
  friend bool operator==(const Rgba&, const Rgba&) = default;
};

// "#rrggbb", "#rrggbbaa" or one of the names below (black, white, red, green, blue, cyan,
// magenta, yellow, orange, grey/gray, purple, brown). Throws std::invalid_argument naming the text.
Rgba parse_color(std::string_view text);

// The paper's vehicle colours (Figs. 7-8): leader black, wingman1 blue, wingman2 green,
// wingman3 cyan, wingman4 magenta; then a colour-blind-safe cycle for larger fleets.
Rgba vehicle_color(int vehicle_index);
// The paper draws obstacles red (Figs. 7-10); pop-up obstacles get a darker orange-red.
inline constexpr Rgba kObstacleRed{0.85f, 0.16f, 0.13f, 1.0f};
inline constexpr Rgba kTargetGreen{0.10f, 0.65f, 0.20f, 1.0f};

// --- poses and extents ---------------------------------------------------------------------
// X_WB: where body B sits in the world. A mesh vertex v (body frame, metres) is drawn at
// p_WB_m + R_WB * (scale .* v). R_WB must be a rotation; scale components must be > 0.
struct Pose {
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_WB_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
};

// An axis-aligned box in the world frame, metres. Used for camera framing.
struct Box3 {
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_m = Eigen::Vector3d::Zero();
};

// --- things to draw ------------------------------------------------------------------------
// An obstacle (or any static mesh). Drawn lit with flat per-face normals.
// The mesh is shared and immutable so that a snapshot per frame copies a pointer, not vertices;
// the renderer caches its GPU buffers per mesh object.
struct MeshInstance {
  std::string name;                                    // e.g. "obstacle_1"; may be empty
  std::shared_ptr<const geometry::TriangleMesh> mesh;  // must not be null
  Pose pose;
  Rgba color = kObstacleRed;
  bool popup =
      false;  // a pop-up / not-known-in-advance obstacle (drawn with a dashed outline top-down)
};

// A vehicle. mesh == nullptr draws the built-in quadrotor (0.5 m across, arms along body x/y).
struct VehicleVisual {
  std::string name;  // "leader", "wingman1", ... shown next to the vehicle when labels are on
  std::shared_ptr<const geometry::TriangleMesh> mesh;
  Pose pose;  // R_WB: body x forward, z up
  Rgba color = {0.0f, 0.0f, 0.0f, 1.0f};
};

enum class LineStyle : std::uint8_t { solid, dashed, dotted, dash_dot };

// A polyline in the world (trail of past positions, planned trajectory, formation shape...).
struct Polyline {
  std::vector<Eigen::Vector3d> points_m;
  Rgba color = {0.0f, 0.0f, 0.0f, 1.0f};
  double width_px = 2.0;
  LineStyle style = LineStyle::solid;
};

// A target the leader is sent to (the paper's green circles): a ring with a cross at its centre.
struct TargetMarker {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Rgba color = kTargetGreen;
  double radius_px = 9.0;  // screen size, so targets stay visible at any zoom
  std::string label;       // e.g. "target 1"; may be empty
};

enum class MarkerShape : std::uint8_t { disc, square, triangle, diamond, cross };

// A point marker of fixed screen size (start/end of a trajectory, a waypoint, a collision...).
struct PointMarker {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Rgba color = {0.0f, 0.0f, 0.0f, 1.0f};
  double size_px = 8.0;  // diameter / side length
  MarkerShape shape = MarkerShape::disc;
  bool outlined = true;  // a thin dark outline so light markers stay visible on white
};

// A circle of world radius in the horizontal plane z = center_m.z() (e.g. the detection range
// H_i of Sec. 5.2 around a vehicle, or the spatial horizon H_i*).
struct Circle {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();
  double radius_m = 1.0;  // > 0
  Rgba color = {0.2f, 0.2f, 0.2f, 1.0f};
  double width_px = 1.5;
  LineStyle style = LineStyle::dashed;
  bool filled = false;  // filled with color (use a low alpha), outline drawn on top
};

// Text anchored at a world point, offset in screen pixels (x right, y up on screen).
struct TextLabel {
  Eigen::Vector3d anchor_m = Eigen::Vector3d::Zero();
  std::string text;  // UTF-8; glyphs outside the font's Latin/Greek set are drawn as '?'
  Rgba color = {0.0f, 0.0f, 0.0f, 1.0f};
  double size_px = 14.0;
  Eigen::Vector2d offset_px = Eigen::Vector2d(8.0, 8.0);
};

// The heads-up line drawn at the top of every frame:
// "t = 12.30 s   case2_split   multiplexed 1,2,1,3   collisions: 0   <extra>".
struct HeadsUp {
  bool visible = true;
  double time_s = 0.0;
  std::string scenario;
  std::string scheme;
  int collisions = 0;
  std::string extra;  // free text appended at the end (e.g. "nominal: infeasible at t=4.2 s")
};

// Everything one frame shows. Vectors are drawn in order; empty is fine.
struct SceneSnapshot {
  std::vector<MeshInstance> obstacles;
  std::vector<VehicleVisual> vehicles;
  std::vector<Polyline> trails;  // past positions, one per vehicle usually (the vehicle's colour)
  std::vector<Polyline> lines;   // anything else: planned paths, the formation's V, links
  std::vector<TargetMarker> targets;
  std::vector<PointMarker> points;
  std::vector<Circle> circles;
  std::vector<TextLabel> labels;
  HeadsUp heads_up;
  bool label_vehicles = true;  // draw each vehicle's name next to it
  // The region the cameras frame. Unset: the bounding box of everything in the snapshot.
  // The co-simulation should set it once per run (the scenario's extent) so video does not zoom.
  std::optional<Box3> framing_m;
  double ground_z_m = 0.0;  // height of the ground grid
};

// Bounding box of every drawn thing (mesh vertices after their poses, vehicles, lines, markers,
// circles, label anchors). Non-finite values are skipped. Returns nullopt for an empty snapshot.
std::optional<Box3> scene_bounds(const SceneSnapshot& snapshot);

// Checks a snapshot once (e.g. the static part before a run): null meshes, triangle indices out
// of range, non-finite poses, non-positive scales or radii. Returns one message per problem,
// naming the field, e.g. "obstacles[2].mesh: triangle 5 index 17 out of range (12 vertices)".
// The renderer does not throw on these inside a run; it skips the item and counts it.
std::vector<std::string> validate_snapshot(const SceneSnapshot& snapshot);

}  // namespace skein::render
