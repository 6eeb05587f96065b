#include "cosim/run.h"

#include <nlohmann/json.hpp>

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>

#include "cosim/monodromy.h"
#include "render/renderer.h"
#include "render/video.h"

namespace skein::cosim {

namespace {

// The files a run writes (and that --overwrite may remove).
const char* const kOutputFiles[] = {"trajectory.csv", "commands.csv",  "solves.csv", "disturbances.csv",
                                    "events.jsonl",   "summary.json",  "figure.png", "video.mp4",
                                    "ffmpeg.log",     "scenario.txt", "figure_3d.png"};

// %.17g: round-trips every double exactly
void put(std::FILE* f, double v) { std::fprintf(f, "%.17g", v); }

nlohmann::json num(double v) {
  if (std::isfinite(v)) return v;
  return nullptr;  // JSON has no infinity: null means "none" (e.g. no vehicle pair)
}

bool write_trajectory(const CoSimulation& sim, const std::filesystem::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return false;
  const auto& sc = sim.scenario();
  std::fprintf(f, "step,time_s,vehicle,name,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,qw,qx,qy,qz,wx_B_radps,wy_B_radps,wz_B_radps\n");
  for (const auto& s : sim.trajectory()) {
    for (std::size_t i = 0; i < s.states.size(); ++i) {
      const auto& x = s.states[i];
      std::fprintf(f, "%" PRId64 ",", s.physics_step);
      put(f, static_cast<double>(s.physics_step) * sc.physics_step_s);
      std::fprintf(f, ",%zu,%s", i, sc.vehicles[i].name.c_str());
      for (double v : {x.position_W_m.x(), x.position_W_m.y(), x.position_W_m.z(), x.velocity_W_mps.x(),
                       x.velocity_W_mps.y(), x.velocity_W_mps.z(), x.q_WB.w(), x.q_WB.x(), x.q_WB.y(), x.q_WB.z(),
                       x.angular_velocity_B_radps.x(), x.angular_velocity_B_radps.y(), x.angular_velocity_B_radps.z()}) {
        std::fputc(',', f);
        put(f, v);
      }
      std::fputc('\n', f);
    }
  }
  return std::fclose(f) == 0;
}

bool write_commands(const CoSimulation& sim, const std::filesystem::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return false;
  const auto& sc = sim.scenario();
  std::fprintf(f, "tick,time_s,vehicle,name,ux_m,uy_m,uz_m\n");
  for (const auto& c : sim.commands()) {
    std::fprintf(f, "%" PRId64 ",", c.tick);
    put(f, static_cast<double>(c.tick) * sc.controller.tick_s);
    std::fprintf(f, ",%d,%s", c.vehicle, sc.vehicles[c.vehicle].name.c_str());
    for (int a = 0; a < 3; ++a) {
      std::fputc(',', f);
      put(f, c.command_m(a));
    }
    std::fputc('\n', f);
  }
  return std::fclose(f) == 0;
}

bool write_solves(const CoSimulation& sim, const std::filesystem::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return false;
  const auto& sc = sim.scenario();
  std::fprintf(f, "vehicle,name,tick,time_s,status,nodes,solve_time_s,build_time_s,cost,disjunctions\n");
  for (const auto& s : sim.solves()) {
    const std::string name = s.vehicle >= 0 ? sc.vehicles[s.vehicle].name : std::string("fleet");
    std::fprintf(f, "%d,%s,%" PRId64 ",", s.vehicle, name.c_str(), s.tick);
    put(f, static_cast<double>(s.tick) * sc.controller.tick_s);
    std::fprintf(f, ",%s,%" PRId64 ",", solver::to_string(s.status), s.nodes);
    put(f, s.solve_time_s);
    std::fputc(',', f);
    put(f, s.build_time_s);
    std::fputc(',', f);
    if (std::isfinite(s.cost)) put(f, s.cost);
    else std::fprintf(f, "inf");
    std::fprintf(f, ",%d\n", s.disjunctions);
  }
  return std::fclose(f) == 0;
}

bool write_kicks(const CoSimulation& sim, const std::filesystem::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return false;
  const auto& sc = sim.scenario();
  std::fprintf(f, "tick,time_s,vehicle,name,wx_m,wy_m,wz_m\n");
  for (const auto& k : sim.kicks()) {
    std::fprintf(f, "%" PRId64 ",", k.tick);
    put(f, static_cast<double>(k.tick) * sc.controller.tick_s);
    std::fprintf(f, ",%d,%s", k.vehicle, sc.vehicles[k.vehicle].name.c_str());
    for (int a = 0; a < 3; ++a) {
      std::fputc(',', f);
      put(f, k.kick_m(a));
    }
    std::fputc('\n', f);
  }
  return std::fclose(f) == 0;
}

bool write_events(const CoSimulation& sim, const std::filesystem::path& path) {
  std::ofstream f(path);
  if (!f) return false;
  const auto& sc = sim.scenario();
  for (const auto& e : sim.events()) {
    nlohmann::json j;
    j["time_s"] = e.time_s;
    j["step"] = e.physics_step;
    j["kind"] = to_string(e.kind);
    if (e.vehicle >= 0 && e.vehicle < static_cast<int>(sc.vehicles.size())) j["vehicle"] = sc.vehicles[e.vehicle].name;
    if (e.kind == RunEventKind::collision) {
      j["with"] = e.other_kind == CollisionWith::obstacle ? sc.obstacles[e.other].name : sc.vehicles[e.other].name;
      j["with_kind"] = to_string(e.other_kind);
      j["depth_m"] = e.depth_m;
    }
    if (!e.detail.empty()) j["detail"] = e.detail;
    f << j.dump() << "\n";
  }
  return static_cast<bool>(f);
}

}  // namespace

std::string summary_json(const Scenario& sc, const RunMetrics& m, const std::vector<std::string>& notes) {
  nlohmann::json j;
  j["scenario"] = sc.name;
  j["variant"] = sc.variant;
  j["file"] = sc.file.string();
  j["seed"] = sc.disturbances.seed;
  j["scheme"] = controller::to_string(sc.controller.scheme);
  j["robust"] = sc.controller.robust;
  j["success"] = m.success;
  j["failures"] = m.failures;
  j["collisions"] = {{"total", m.collisions},
                     {"vehicle_obstacle", m.vehicle_obstacle_collisions},
                     {"vehicle_vehicle", m.vehicle_vehicle_collisions},
                     {"max_penetration_m", m.max_penetration_m}};
  nlohmann::json pairs = nlohmann::json::array();
  for (const auto& p : m.pair_minima)
    pairs.push_back({{"a", p.a}, {"b", p.b}, {"min_clearance_m", num(p.min_clearance_m)}, {"exact", p.exact},
                     {"time_s", p.time_s}});
  j["min_clearance"] = {{"vehicle_vehicle_m", num(m.min_clearance_vehicle_vehicle_m)},
                        {"vehicle_obstacle_m", num(m.min_clearance_vehicle_obstacle_m)},
                        {"vehicle_vehicle_exact", m.min_clearance_vehicle_vehicle_exact},
                        {"vehicle_obstacle_exact", m.min_clearance_vehicle_obstacle_exact},
                        {"pairs", pairs},
                        {"note", "FCL signed clearance; pairs with exact=false never came within the "
                                 "broadphase cutoff and carry a lower bound"}};
  j["formation_error_m"] = {{"mean", m.formation_error_mean_m},
                            {"rms", m.formation_error_rms_m},
                            {"max", m.formation_error_max_m},
                            {"final_mean", m.formation_error_final_m}};
  nlohmann::json targets = nlohmann::json::array();
  for (const auto& t : m.targets) {
    std::vector<double> p(t.position_m.data(), t.position_m.data() + t.position_m.size());
    targets.push_back({{"vehicle", t.vehicle},
                       {"position_m", p},
                       {"tolerance_m", t.tolerance_m},
                       {"deadline_s", t.deadline_s},
                       {"reached", t.reached_in_time},
                       {"reached_s", t.reached_s ? nlohmann::json(*t.reached_s) : nlohmann::json(nullptr)},
                       {"min_distance_m", num(t.min_distance_m)},
                       {"final_distance_m", num(t.final_distance_m)}});
  }
  j["targets"] = targets;
  j["all_targets_reached"] = m.all_targets_reached;
  j["solves"] = {{"count", m.solves},
                 {"infeasible", m.infeasible_solves},
                 {"node_limit", m.node_limit_solves},
                 {"time_median_s", m.solve_time_median_s},
                 {"time_p99_s", m.solve_time_p99_s},
                 {"time_max_s", m.solve_time_max_s}};
  j["ground_truth_uncertified_steps"] = m.ground_truth_uncertified_steps;
  j["autopilot_refused_steps"] = m.autopilot_refused_steps;
  j["sim_time_s"] = m.sim_time_s;
  j["physics_steps"] = sc.total_steps;
  j["physics_step_s"] = sc.physics_step_s;
  j["wall_time_s"] = m.wall_time_s;
  j["real_time_factor"] = m.real_time_factor;
  j["cpu_time_s"] = m.cpu_time_s;
  j["real_time_factor_cpu"] = m.real_time_factor_cpu;
  j["trajectory_hash"] = m.trajectory_hash;
  j["monodromy_spectral_radius"] = num(m.monodromy_spectral_radius);
  j["robustness"] = m.robustness;
  j["notes"] = notes;
  return j.dump(2) + "\n";
}

void prepare_output_dir(const std::filesystem::path& dir, bool overwrite) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (dir.empty()) throw std::invalid_argument("--out: an output folder is required");
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec))
      throw std::invalid_argument("--out " + dir.string() + ": exists and is not a folder");
    if (!fs::is_empty(dir, ec)) {
      if (!overwrite)
        throw std::invalid_argument("--out " + dir.string() +
                                    ": output folder exists and is not empty (pass --overwrite to replace a "
                                    "previous run's files)");
      for (const char* name : kOutputFiles) fs::remove(dir / name, ec);
      fs::remove_all(dir / "frames", ec);
    }
  } else {
    fs::create_directories(dir, ec);
    if (ec) throw std::invalid_argument("--out " + dir.string() + ": cannot create the folder: " + ec.message());
  }
  // the folder must be writable before an hour of physics finds out otherwise
  const fs::path probe = dir / ".skein_write_probe";
  {
    std::ofstream f(probe);
    if (!f) throw std::invalid_argument("--out " + dir.string() + ": folder is not writable");
  }
  fs::remove(probe, ec);
}

render::FigureSpec figure_spec(const CoSimulation& sim) {
  const auto& sc = sim.scenario();
  render::FigureSpec spec;
  spec.title = sc.name + (sc.variant.empty() ? "" : " [" + sc.variant + "]") + "  —  " +
               controller::to_string(sc.controller.scheme) + (sc.controller.robust ? ", robust" : ", nominal");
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
    fo.pose.R_WB = (Eigen::AngleAxisd(o.rpy_rad(2), Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(o.rpy_rad(1), Eigen::Vector3d::UnitY()) *
                    Eigen::AngleAxisd(o.rpy_rad(0), Eigen::Vector3d::UnitX()))
                       .toRotationMatrix();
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
  // collisions as red crosses
  for (const auto& e : sim.events()) {
    if (e.kind != RunEventKind::collision) continue;
    for (const auto& s : sim.trajectory()) {
      if (s.physics_step >= e.physics_step) {
        render::TextLabel l;
        l.anchor_m = s.states[e.vehicle].position_W_m;
        l.text = "x collision";
        l.color = render::Rgba{0.9f, 0.0f, 0.0f, 1.0f};
        spec.labels.push_back(l);
        break;
      }
    }
  }
  return spec;
}

RunResult run_scenario(const Scenario& sc, const RunOptions& opt) {
  namespace fs = std::filesystem;
  RunResult res;
  res.out_dir = opt.out_dir;
  const bool video = opt.render && opt.video.value_or(sc.outputs.video);

  // everything that can fail is checked before the physics starts
  prepare_output_dir(opt.out_dir, opt.overwrite);
  // what `skein check` warns of, a run says too (and keeps in the summary)
  for (const auto& o : sc.obstacles)
    for (const auto& w : o.mesh_warnings) {
      res.notes.push_back("mesh: " + w);
      if (!opt.quiet) std::cerr << "[skein] warning: " << w << "\n";
    }
  render::VideoOptions vo;
  vo.output_dir = opt.out_dir;
  vo.width_px = sc.outputs.width_px;
  vo.height_px = sc.outputs.height_px;
  vo.fps = sc.outputs.fps;
  if (video) {
    render::VideoCheck vc = render::check_video_output(vo);
    if (!vc.ok()) throw std::invalid_argument("video output: " + vc.message());
    for (const auto& n : vc.notices) res.notes.push_back("video: " + n);
  }
  CoSimulation sim(sc);

  std::unique_ptr<render::Renderer> renderer;
  std::unique_ptr<render::VideoWriter> writer;
  render::Image image;
  render::CameraSpec cam;
  cam.mode = sc.outputs.camera == CameraKind::top ? render::CameraMode::top_down : render::CameraMode::perspective;
  if (video) {
    render::RendererOptions ro;
    ro.width_px = sc.outputs.width_px;
    ro.height_px = sc.outputs.height_px;
    try {
      renderer = std::make_unique<render::Renderer>(ro);
      writer = std::make_unique<render::VideoWriter>(vo);
    } catch (const std::exception& e) {
      throw std::invalid_argument(std::string("video output: ") + e.what());
    }
    if (!writer->notice().empty()) res.notes.push_back("video: " + writer->notice());
    render::Renderer* r = renderer.get();
    render::VideoWriter* w = writer.get();
    sim.set_frame_hook(
        [r, w, &image, &cam](const render::SceneSnapshot& s) {
          r->render(s, cam, &image);
          w->write(image);
        },
        sc.outputs.fps);
  }
  if (!opt.quiet) {
    if (opt.progress)
      sim.set_progress_hook(opt.progress);
    else
      sim.set_progress_hook([](const std::string& line) { std::cerr << line << "\n"; });
  }

  std::vector<std::string> robustness = sim.robustness_lines();
  sim.run();
  res.metrics = sim.metrics();
  res.metrics.robustness = robustness;
  for (const auto& e : sim.events())
    if (e.kind == RunEventKind::notice) res.notes.push_back(e.detail);

  if (writer) {
    render::VideoResult vr = writer->close();
    res.video_written = vr.ok;
    if (!vr.ok || !vr.mp4) res.notes.push_back("video: " + vr.message);
  }
  res.figure = figure_spec(sim);
  if (opt.render) {
    try {
      if (renderer) {
        render::write_png(render::render_figure(*renderer, res.figure), opt.out_dir / "figure.png");
      } else {
        render::write_figure_png(res.figure, opt.out_dir / "figure.png");
      }
      res.figure_written = true;
    } catch (const std::exception& e) {
      res.notes.push_back(std::string("figure.png not written: ") + e.what());
    }
    // a 3D run also gets a perspective still of the final scene with the whole trails, since
    // the top-down figure hides what happened in z (flying over or under an obstacle)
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
        render::write_png(image, opt.out_dir / "figure_3d.png");
      } catch (const std::exception& e) {
        res.notes.push_back(std::string("figure_3d.png not written: ") + e.what());
      }
    }
  }
  // after the run nothing throws: a file that cannot be written is a note in the summary
  auto check = [&](bool ok, const char* name) {
    if (!ok) res.notes.push_back(std::string("could not write ") + (opt.out_dir / name).string());
  };
  check(write_trajectory(sim, opt.out_dir / "trajectory.csv"), "trajectory.csv");
  check(write_commands(sim, opt.out_dir / "commands.csv"), "commands.csv");
  check(write_solves(sim, opt.out_dir / "solves.csv"), "solves.csv");
  check(write_kicks(sim, opt.out_dir / "disturbances.csv"), "disturbances.csv");
  check(write_events(sim, opt.out_dir / "events.jsonl"), "events.jsonl");
  // provenance: the validated scenario as run (variant and --set overrides applied)
  std::ofstream(opt.out_dir / "scenario.txt") << describe(sc);
  try {
    MonodromySummary mono = monodromy_report(sc);
    res.metrics.monodromy_spectral_radius = mono.spectral_radius;
  } catch (const std::exception& e) {
    res.notes.push_back(std::string("monodromy not computed: ") + e.what());
  }
  std::ofstream(opt.out_dir / "summary.json") << summary_json(sc, res.metrics, res.notes);
  return res;
}

}  // namespace skein::cosim
