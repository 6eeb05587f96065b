// The still figures of a whole run, like the paper's Figs. 7-12: top-down x-y trajectories of
// every vehicle with start/end markers, obstacles as filled top-down silhouettes of their meshes
// (only their outline drawn, their name written at them),
// targets, a legend, metre gridlines with labelled axes. Inputs are plain data (no simulator
// types), so a figure can be redrawn from a trajectory log without rerunning anything.
// compare_figure() overlays several variants of a run (e.g. "robust" vs "nominal") in one plot.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "render/renderer.h"
#include "render/scene.h"

namespace skein::render {

// One vehicle's path over the run.
struct Trajectory {
  std::string name;  // legend entry, e.g. "Leader"
  Rgba color = {0.0f, 0.0f, 0.0f, 1.0f};
  std::vector<Eigen::Vector3d> positions_m;  // in time order
  LineStyle style = LineStyle::solid;
  double width_px = 2.5;
  bool in_legend = true;
};

// A legend row that is not a trajectory (e.g. a line style standing for a variant).
struct LegendEntry {
  enum class Kind : std::uint8_t { line, patch, marker };
  std::string text;
  Rgba color = {0.0f, 0.0f, 0.0f, 1.0f};
  Kind kind = Kind::line;
  LineStyle style = LineStyle::solid;
};

struct FigureObstacle {
  std::string name;  // written at the obstacle (centre of its outline); empty: no name. Legend row:
                     // "Obstacle"
  std::shared_ptr<const geometry::TriangleMesh> mesh;  // must not be null
  Pose pose;
  Rgba color = kObstacleRed;
  bool popup = false;  // drawn with a dashed outline
};

struct FigureTarget {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Rgba color = kTargetGreen;
  std::string label;  // drawn next to the marker, e.g. "(25, 0)"
};

// The fleet at one instant, as the paper's figures show it along the trails (Figs. 7-10): every
// vehicle a disc in its colour, the formation's links (each wingman to its parent in the group's
// tree) as lines, and the time written beside vehicle `label_at`.
struct FigureSnapshot {
  double time_s = 0.0;
  std::vector<Eigen::Vector3d> positions_m;
  std::vector<Rgba> colors;               // parallel to positions_m
  std::vector<std::array<int, 2>> links;  // indices into positions_m
  int label_at = 0;
  LineStyle link_style = LineStyle::dotted;
  std::string label;     // drawn beside the label vehicle; empty: "t = <time> s"
  bool labelled = true;  // false: no text (compare overlays label the first variant's only)
};

// A point that says something: a time mark on a trail, where a task event or a collision
// happened. `shape` in `color` (white outline), `text` beside it (empty: none).
struct FigureMark {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Rgba color = {0.0f, 0.0f, 0.0f, 1.0f};
  MarkerShape shape = MarkerShape::disc;
  double size_px = 7.0;
  std::string text;
  // what the mark is, for overlays: time marks and task events are the same in every variant
  // (compare_figure keeps the first variant's texts only); other events are per variant
  enum class Role : std::uint8_t { time, task, event };
  Role role = Role::event;
};

struct FigureSpec {
  std::string title;  // above the plot; may be empty
  std::vector<Trajectory> trajectories;
  std::vector<FigureObstacle> obstacles;
  std::vector<FigureTarget> targets;
  std::vector<Circle> circles;  // e.g. detection ranges
  std::vector<Polyline> lines;  // e.g. the commanded V formation (red dotted in Fig. 8)
  std::vector<TextLabel> labels;
  std::vector<FigureSnapshot> snapshots;
  std::vector<FigureMark> marks;
  // Plotted x-y extent; unset: everything above plus a margin, rounded out to whole ticks.
  std::optional<Box3> extent_m;
  std::string x_label = "X position (m)";
  std::string y_label = "Y position (m)";
  int width_px = 1600;  // the whole image, axes and legend included
  int height_px = 1000;
  bool start_end_markers = true;  // start: open circle, end: filled square
  // true: equal metres per pixel on both axes (a map); false: each axis spans its own range (a
  // chart, e.g. a rate against a parameter), with its own tick step
  bool equal_axes = true;
  bool legend = true;
  // Legend rows: trajectories (in_legend), then these, then "Obstacle"/"Target"/"start / end".
  std::vector<LegendEntry> extra_legend;
};

// Draws the figure with the given renderer's context (its size need not match: the figure
// uses its own offscreen buffer). Throws std::invalid_argument for bad input (null mesh,
// non-finite point, size out of range), naming the field.
Image render_figure(Renderer& renderer, const FigureSpec& spec);
// Convenience: its own Renderer, then write_png. Throws like render_figure and write_png.
void write_figure_png(const FigureSpec& spec, const std::filesystem::path& path);

// The figure of a run from its last snapshot: trails[i] become trajectories named and coloured
// after vehicles[i] (when the counts match; else "trail i" in the trail's colour), obstacles,
// targets (with their labels), circles, lines and labels are carried over, and the framing box,
// if set, becomes the extent. Keep whole trails in that snapshot.
FigureSpec figure_from_snapshot(const SceneSnapshot& snapshot);

// One variant of a run in a comparison: the same vehicles, another controller/seed/option.
struct CompareVariant {
  std::string name;                      // legend entry, e.g. "robust"
  LineStyle style = LineStyle::solid;    // every vehicle of this variant uses this line style
  std::vector<Trajectory> trajectories;  // their colours identify the vehicles
  // this variant's snapshots (drawn with its line style; only the first variant's are labelled)
  // and marks (event texts prefixed "<name>: "; time and task texts kept for the first variant)
  std::vector<FigureSnapshot> snapshots;
  std::vector<FigureMark> marks;
};

// A FigureSpec with every variant's trajectories overlaid: colour = vehicle, line style =
// variant; the legend lists the vehicles (colours) and the variants (styles) separately.
// Obstacles, targets and everything else are taken from `base` (its trajectories are kept too).
FigureSpec compare_figure(const FigureSpec& base, const std::vector<CompareVariant>& variants);

// The same figure seen from the side (along +y): x to the right, z up, with the z axis labelled —
// what a 3D run's top-down figure cannot show (flying over or under an obstacle). Every point and
// pose is rotated by (x, y, z) → (x, z, −y); the extent, if set, is dropped.
FigureSpec side_view(const FigureSpec& top);

}  // namespace skein::render
