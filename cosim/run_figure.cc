// The figure of a run (run.h, render/figure.h): its spec (trajectories, obstacles, targets, time
// marks, the formation snapshots, where crashes, task events, collisions and arrivals happened)
// and the PNGs written from it (write_figures, run_internal.h).
#include <cmath>
#include <cstdio>
#include <optional>

#include "cosim/run.h"
#include "cosim/run_internal.h"

namespace skein::cosim {

render::FigureSnapshot formation_snapshot(const CoSimulation& sim) {
  return formation_snapshot(sim.time_s(), sim.states(), sim.formation());
}

render::FigureSnapshot formation_snapshot(double time_s,
                                          const std::vector<sim::VehicleState>& states,
                                          const std::vector<controller::FormationTree>& groups) {
  render::FigureSnapshot sn;
  sn.time_s = time_s;
  for (std::size_t i = 0; i < states.size(); ++i) {
    sn.positions_m.push_back(states[i].position_W_m);
    sn.colors.push_back(render::vehicle_color(static_cast<int>(i)));
  }
  for (const auto& tree : groups)
    for (std::size_t k = 0; k < tree.members.size(); ++k)
      if (tree.parent[k] >= 0) sn.links.push_back({tree.members[k], tree.parent[k]});
  return sn;
}

std::vector<double> snapshot_times(const Scenario& sc) {
  if (sc.outputs.snapshots_s) return *sc.outputs.snapshots_s;
  return {0.25 * sc.duration_s, 0.5 * sc.duration_s, 0.75 * sc.duration_s};
}

namespace {

// A round step (1, 2 or 5 × 10^k s) giving at most 10 marks over the run.
double time_mark_step(const Scenario& sc) {
  if (sc.outputs.time_marks_s) return *sc.outputs.time_marks_s;
  for (double mag = 0.1;; mag *= 10.0)
    for (double f : {1.0, 2.0, 5.0})
      if (sc.duration_s / (f * mag) <= 10.0) return f * mag;
}

std::string seconds_text(double t) {
  char b[32];
  std::snprintf(b, sizeof(b), "%g s", std::round(t * 100.0) / 100.0);
  return b;
}

}  // namespace

render::FigureSpec figure_spec(const CoSimulation& sim) {
  const auto& sc = sim.scenario();
  render::FigureSpec spec;
  spec.title = sc.name + (sc.variant.empty() ? "" : " [" + sc.variant + "]") + "  —  " +
               controller::to_string(sc.controller.scheme) +
               (sc.controller.robust ? ", robust" : ", nominal");
  // a run flown (partly) on the step API's commands must not look like the controller's
  if (sim.external_command_ticks() > 0) spec.title += ", commands from the step API";
  const std::size_t n = sc.vehicles.size();
  for (std::size_t i = 0; i < n; ++i) {
    render::Trajectory t;
    t.name = sc.vehicles[i].name;
    t.color = render::vehicle_color(static_cast<int>(i));
    for (const auto& s : sim.trajectory()) t.positions_m.push_back(s.states[i].position_W_m);
    spec.trajectories.push_back(t);
  }
  for (const auto& o : sc.obstacles) {
    if (!o.mesh_B) continue;
    render::FigureObstacle fo;
    fo.name = o.name;
    fo.mesh = o.mesh_B;
    fo.pose.R_WB = o.rotation();
    fo.pose.p_WB_m = o.position_m;
    fo.pose.scale = o.scale;
    fo.popup = !o.known_in_advance;
    spec.obstacles.push_back(fo);
  }
  for (const auto& t : sim.all_targets_m()) {
    render::FigureTarget ft;
    ft.position_m = t;
    char buf[64];
    if (sc.dims == 3)
      std::snprintf(buf, sizeof(buf), "(%g, %g, %g)", t.x(), t.y(), t.z());
    else
      std::snprintf(buf, sizeof(buf), "(%g, %g)", t.x(), t.y());
    ft.label = buf;
    spec.targets.push_back(ft);
  }
  // where a vehicle was at a physics step (the first trajectory sample at or after it)
  auto position_at = [&](int vehicle, int64_t step) -> std::optional<Eigen::Vector3d> {
    if (vehicle < 0 || vehicle >= static_cast<int>(n)) return std::nullopt;
    for (const auto& s : sim.trajectory())
      if (s.physics_step >= step) return s.states[static_cast<std::size_t>(vehicle)].position_W_m;
    return std::nullopt;
  };
  // time marks along every trail, the time written on the first vehicle's
  if (const double dt = time_mark_step(sc); dt > 0.0 && n > 0) {
    for (int k = 1; k * dt < sim.time_s() - 1e-9; ++k) {
      const auto step = static_cast<int64_t>(std::llround(k * dt / sc.physics_step_s));
      for (std::size_t i = 0; i < n; ++i) {
        if (auto p = position_at(static_cast<int>(i), step)) {
          render::FigureMark m;
          m.position_m = *p;
          m.color = render::vehicle_color(static_cast<int>(i));
          m.size_px = 5.0;
          m.role = render::FigureMark::Role::time;
          if (i == 0) m.text = seconds_text(k * dt);
          spec.marks.push_back(m);
        }
      }
    }
  }
  // crashes (the solid world): a red triangle where Bullet found the contact, named; a mark, so
  // that compare overlays show each variant's own
  for (const auto& c : sim.metrics().crashes) {
    render::FigureMark mk;
    mk.position_m = c.position_W_m;
    mk.color = render::Rgba{0.9f, 0.0f, 0.0f, 1.0f};
    mk.shape = render::MarkerShape::triangle;
    mk.size_px = 15.0;
    mk.text = "crash: " + sc.vehicles[static_cast<std::size_t>(c.vehicle)].name + " - " +
              body_name(sc, c.with_kind, c.with) + " " + seconds_text(c.time_s);
    spec.marks.push_back(mk);
  }
  spec.snapshots = sim.figure_snapshots();
  // task events (at the fleet's first vehicle), arrivals (diamonds) and collisions (red crosses)
  for (const auto& e : sim.events()) {
    render::FigureMark m;
    if (e.kind == RunEventKind::task) {
      m.shape = render::MarkerShape::square;
      m.color = render::Rgba{0.35f, 0.2f, 0.6f, 1.0f};
      m.size_px = 10.0;
      m.role = render::FigureMark::Role::task;
      m.text = e.detail + " (" + seconds_text(e.time_s) + ")";
    } else if (e.kind == RunEventKind::target_reached) {
      m.shape = render::MarkerShape::diamond;
      m.color = render::vehicle_color(e.vehicle);
      m.size_px = 11.0;
      m.text = sc.vehicles[static_cast<std::size_t>(e.vehicle)].name + " arrives " +
               seconds_text(e.time_s);
    } else if (e.kind == RunEventKind::collision) {
      m.shape = render::MarkerShape::cross;
      m.color = render::Rgba{0.9f, 0.0f, 0.0f, 1.0f};
      m.size_px = 13.0;
      m.text = "collision " + seconds_text(e.time_s);
    } else {
      continue;
    }
    if (auto p = position_at(e.vehicle >= 0 ? e.vehicle : 0, e.physics_step)) {
      m.position_m = *p;
      spec.marks.push_back(m);
    }
  }
  return spec;
}

// figure.png, and figure_3d.png and figure_side.png in 3D (run_internal.h)
bool write_figures(const CoSimulation& sim, const render::FigureSpec& spec,
                   const std::filesystem::path& dir, std::unique_ptr<render::Renderer>& renderer,
                   render::Image& image, std::vector<std::string>& notes) {
  const Scenario& sc = sim.scenario();
  bool written = false;
  try {
    if (renderer) {
      render::write_png(render::render_figure(*renderer, spec), dir / "figure.png");
    } else {
      render::write_figure_png(spec, dir / "figure.png");
    }
    written = true;
  } catch (const std::exception& e) {
    notes.push_back(std::string("figure.png not written: ") + e.what());
  }
  if (sc.dims == 3) {
    try {
      if (!renderer) {
        render::RendererOptions ro;
        ro.width_px = sc.outputs.width_px;
        ro.height_px = sc.outputs.height_px;
        renderer = std::make_unique<render::Renderer>(ro);
      }
      render::CameraSpec perspective;
      perspective.mode = render::CameraMode::perspective;
      renderer->render(sim.snapshot(), perspective, &image);
      render::write_png(image, dir / "figure_3d.png");
    } catch (const std::exception& e) {
      notes.push_back(std::string("figure_3d.png not written: ") + e.what());
    }
    // and the same figure from the side, with the z axis and its scale
    try {
      render::write_png(render::render_figure(*renderer, render::side_view(spec)),
                        dir / "figure_side.png");
    } catch (const std::exception& e) {
      notes.push_back(std::string("figure_side.png not written: ") + e.what());
    }
  }
  return written;
}

}  // namespace skein::cosim
