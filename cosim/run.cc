#include "cosim/run.h"

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

#include "cosim/monodromy.h"
#include "render/renderer.h"
#include "render/video.h"

namespace skein::cosim {

namespace {

// The files a run writes (and that --overwrite may remove).
const char* const kOutputFiles[] = {
    "trajectory.csv", "commands.csv",     "solves.csv",     "disturbances.csv", "events.jsonl",
    "summary.json",   "figure.png",       "video.mp4",      "ffmpeg.log",       "scenario.txt",
    "figure_3d.png",  "summary.json.tmp", "clearances.csv", "figure_side.png"};

// %.17g: round-trips every double exactly
void put(std::FILE* f, double v) { std::fprintf(f, "%.17g", v); }

nlohmann::json num(double v) {
  if (std::isfinite(v)) return v;
  return nullptr;  // JSON has no infinity: null means "none" (e.g. no vehicle pair)
}

const char* const kTrajectoryHeader =
    "step,time_s,vehicle,name,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,qw,qx,qy,qz,wx_B_radps,wy_B_radps,"
    "wz_B_radps\n";
void write_trajectory(const CoSimulation& sim, std::FILE* f, std::size_t from) {
  const auto& sc = sim.scenario();
  for (std::size_t r = from; r < sim.trajectory().size(); ++r) {
    const auto& s = sim.trajectory()[r];
    for (std::size_t i = 0; i < s.states.size(); ++i) {
      const auto& x = s.states[i];
      std::fprintf(f, "%" PRId64 ",", s.physics_step);
      put(f, static_cast<double>(s.physics_step) * sc.physics_step_s);
      std::fprintf(f, ",%zu,%s", i, sc.vehicles[i].name.c_str());
      for (double v : {x.position_W_m.x(), x.position_W_m.y(), x.position_W_m.z(),
                       x.velocity_W_mps.x(), x.velocity_W_mps.y(), x.velocity_W_mps.z(), x.q_WB.w(),
                       x.q_WB.x(), x.q_WB.y(), x.q_WB.z(), x.angular_velocity_B_radps.x(),
                       x.angular_velocity_B_radps.y(), x.angular_velocity_B_radps.z()}) {
        std::fputc(',', f);
        put(f, v);
      }
      std::fputc('\n', f);
    }
  }
}

const char* const kCommandsHeader = "tick,time_s,vehicle,name,ux_m,uy_m,uz_m\n";
void write_commands(const CoSimulation& sim, std::FILE* f, std::size_t from) {
  const auto& sc = sim.scenario();
  for (std::size_t r = from; r < sim.commands().size(); ++r) {
    const auto& c = sim.commands()[r];
    std::fprintf(f, "%" PRId64 ",", c.tick);
    put(f, static_cast<double>(c.tick) * sc.controller.tick_s);
    std::fprintf(f, ",%d,%s", c.vehicle, sc.vehicles[c.vehicle].name.c_str());
    for (int a = 0; a < 3; ++a) {
      std::fputc(',', f);
      put(f, c.command_m(a));
    }
    std::fputc('\n', f);
  }
}

const char* const kSolvesHeader =
    "vehicle,name,tick,time_s,status,nodes,solve_time_s,build_time_s,cost,disjunctions\n";
void write_solves(const CoSimulation& sim, std::FILE* f, std::size_t from) {
  const auto& sc = sim.scenario();
  for (std::size_t r = from; r < sim.solves().size(); ++r) {
    const auto& s = sim.solves()[r];
    const std::string name = s.vehicle >= 0 ? sc.vehicles[s.vehicle].name : std::string("fleet");
    std::fprintf(f, "%d,%s,%" PRId64 ",", s.vehicle, name.c_str(), s.tick);
    put(f, static_cast<double>(s.tick) * sc.controller.tick_s);
    std::fprintf(f, ",%s,%" PRId64 ",", solver::to_string(s.status), s.nodes);
    put(f, s.solve_time_s);
    std::fputc(',', f);
    put(f, s.build_time_s);
    std::fputc(',', f);
    if (std::isfinite(s.cost))
      put(f, s.cost);
    else
      std::fprintf(f, "inf");
    std::fprintf(f, ",%d\n", s.disjunctions);
  }
}

const char* const kKicksHeader = "tick,time_s,vehicle,name,wx_m,wy_m,wz_m\n";
void write_kicks(const CoSimulation& sim, std::FILE* f, std::size_t from) {
  const auto& sc = sim.scenario();
  for (std::size_t r = from; r < sim.kicks().size(); ++r) {
    const auto& k = sim.kicks()[r];
    std::fprintf(f, "%" PRId64 ",", k.tick);
    put(f, static_cast<double>(k.tick) * sc.controller.tick_s);
    std::fprintf(f, ",%d,%s", k.vehicle, sc.vehicles[k.vehicle].name.c_str());
    for (int a = 0; a < 3; ++a) {
      std::fputc(',', f);
      put(f, k.kick_m(a));
    }
    std::fputc('\n', f);
  }
}

// clearances.csv: one column per obstacle, named by its index (the names are summary.json's
// "obstacles", in the same order: a name may hold a comma)
std::string clearances_header(const Scenario& sc) {
  std::string h =
      "step,time_s,vehicle,name,formation_error_m,nearest_vehicle,"
      "nearest_vehicle_clearance_m";
  for (std::size_t o = 0; o < sc.obstacles.size(); ++o)
    h += ",obstacle" + std::to_string(o) + "_clearance_m";
  return h + "\n";
}
void write_clearances(const CoSimulation& sim, std::FILE* f, std::size_t from) {
  const auto& sc = sim.scenario();
  for (std::size_t r = from; r < sim.clearance_log().size(); ++r) {
    const auto& c = sim.clearance_log()[r];
    std::fprintf(f, "%" PRId64 ",", c.physics_step);
    put(f, static_cast<double>(c.physics_step) * sc.physics_step_s);
    std::fprintf(f, ",%d,%s,", c.vehicle,
                 sc.vehicles[static_cast<std::size_t>(c.vehicle)].name.c_str());
    put(f, c.formation_error_m);
    std::fprintf(f, ",%d,", c.nearest_vehicle);
    put(f, c.nearest_vehicle_clearance_m);
    for (double v : c.obstacle_clearance_m) {
      std::fputc(',', f);
      put(f, v);
    }
    std::fputc('\n', f);
  }
}

// what a crash or a collision was with, by name ("ground" for the ground)
std::string body_name(const Scenario& sc, CollisionWith kind, int index) {
  if (kind == CollisionWith::obstacle && index >= 0 &&
      index < static_cast<int>(sc.obstacles.size()))
    return sc.obstacles[static_cast<std::size_t>(index)].name;
  if (kind == CollisionWith::vehicle && index >= 0 && index < static_cast<int>(sc.vehicles.size()))
    return sc.vehicles[static_cast<std::size_t>(index)].name;
  return kind == CollisionWith::ground ? "ground" : "";
}

void write_events(const CoSimulation& sim, std::FILE* f, std::size_t from) {
  for (std::size_t r = from; r < sim.events().size(); ++r) {
    const std::string line = event_json(sim.scenario(), sim.events()[r]) + "\n";
    std::fputs(line.c_str(), f);
  }
}

// The logs, streamed: each file gets the rows that appeared since the last flush, and is flushed,
// so a run that is killed keeps everything up to its last flush. A file that fails (e.g. the disk
// is full) stops being written and is named in the summary; the run goes on.
class OutputStreams {
 public:
  using Writer = void (*)(const CoSimulation&, std::FILE*, std::size_t);
  OutputStreams(const std::filesystem::path& dir, const CoSimulation& sim) {
    add(dir, "trajectory.csv", kTrajectoryHeader, write_trajectory,
        [](const CoSimulation& s) { return s.trajectory().size(); });
    add(dir, "commands.csv", kCommandsHeader, write_commands,
        [](const CoSimulation& s) { return s.commands().size(); });
    add(dir, "solves.csv", kSolvesHeader, write_solves,
        [](const CoSimulation& s) { return s.solves().size(); });
    add(dir, "disturbances.csv", kKicksHeader, write_kicks,
        [](const CoSimulation& s) { return s.kicks().size(); });
    add(dir, "events.jsonl", "", write_events,
        [](const CoSimulation& s) { return s.events().size(); });
    add(dir, "clearances.csv", clearances_header(sim.scenario()), write_clearances,
        [](const CoSimulation& s) { return s.clearance_log().size(); });
  }
  ~OutputStreams() { close(); }
  OutputStreams(const OutputStreams&) = delete;
  OutputStreams& operator=(const OutputStreams&) = delete;

  void flush(const CoSimulation& sim) {
    for (auto& s : streams_) {
      if (!s.f) continue;
      const std::size_t n = s.count(sim);
      if (n > s.written) s.write(sim, s.f, s.written);
      s.written = n;
      if (std::fflush(s.f) != 0 || std::ferror(s.f)) fail(s, std::strerror(errno));
    }
  }
  void close() {
    for (auto& s : streams_)
      if (s.f) {
        if (std::fclose(s.f) != 0)
          s.error = s.error.empty() ? std::string(std::strerror(errno)) : s.error;
        s.f = nullptr;
      }
  }
  // one line per file that was not written completely
  std::vector<std::string> problems() const {
    std::vector<std::string> out;
    for (const auto& s : streams_)
      if (!s.error.empty())
        out.push_back(s.path.string() + " incomplete (written up to row " +
                      std::to_string(s.written) + "): " + s.error);
    return out;
  }

 private:
  struct Stream {
    std::filesystem::path path;
    std::FILE* f = nullptr;
    Writer write = nullptr;
    std::size_t (*count)(const CoSimulation&) = nullptr;
    std::size_t written = 0;
    std::string error;
  };
  std::vector<Stream> streams_;

  void add(const std::filesystem::path& dir, const char* name, const std::string& header, Writer w,
           std::size_t (*count)(const CoSimulation&)) {
    Stream s;
    s.path = dir / name;
    s.write = w;
    s.count = count;
    s.f = std::fopen(s.path.c_str(), "w");
    if (!s.f) {
      s.error = std::string("cannot open: ") + std::strerror(errno);
    } else if (!header.empty() && std::fputs(header.c_str(), s.f) < 0) {
      fail(s, std::strerror(errno));
    }
    streams_.push_back(std::move(s));
  }
  static void fail(Stream& s, const std::string& why) {
    if (s.error.empty()) s.error = why;
    if (s.f) std::fclose(s.f);
    s.f = nullptr;
  }
};

// summary.json, atomically: the text goes to summary.json.tmp, which is then renamed. The tmp file
// is reserved before the run (ReserveSummary) so that a disk that fills during the run still has
// room for the summary.
class SummaryFile {
 public:
  explicit SummaryFile(std::filesystem::path dir) : dir_(std::move(dir)) {
    // 1 MiB holds the summary of a 100-vehicle fleet with every pair's minimum clearance
    std::FILE* f = std::fopen(tmp().c_str(), "w");
    if (!f) return;
    static const std::string block(64 * 1024, ' ');
    for (int i = 0; i < 16 && std::fwrite(block.data(), 1, block.size(), f) == block.size(); ++i) {
    }
    reserved_ = std::fflush(f) == 0 && !std::ferror(f);
    std::fclose(f);
  }
  // Returns an empty string when written, else what went wrong.
  std::string write(const std::string& text) const {
    // truncating the reservation frees its blocks for the text that follows at once
    std::FILE* f = std::fopen(tmp().c_str(), "w");
    if (!f) return std::string("cannot open ") + tmp().string() + ": " + std::strerror(errno);
    const bool ok =
        std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0;
    const std::string err = ok ? "" : std::strerror(errno);
    std::fclose(f);
    if (!ok) return "cannot write " + tmp().string() + ": " + err;
    std::error_code ec;
    std::filesystem::rename(tmp(), dir_ / "summary.json", ec);
    if (ec) return "cannot rename " + tmp().string() + ": " + ec.message();
    return "";
  }
  bool reserved() const { return reserved_; }

 private:
  std::filesystem::path dir_;
  bool reserved_ = false;
  std::filesystem::path tmp() const { return dir_ / "summary.json.tmp"; }
};

// figure.png of a finished simulation and, for 3D scenarios, figure_3d.png (the perspective still
// of the final scene with the whole trails, since the top-down figure hides what happened in z:
// flying over or under an obstacle) and figure_side.png (the figure seen from the side, z with a
// scale). The renderer is the video's when there is one, made here
// when the 3D still needs it. Failures become notes; returns whether figure.png was written.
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

}  // namespace

std::string event_json(const Scenario& sc, const RunEvent& e) {
  nlohmann::json j;
  j["time_s"] = e.time_s;
  j["step"] = e.physics_step;
  j["kind"] = to_string(e.kind);
  if (e.vehicle >= 0 && e.vehicle < static_cast<int>(sc.vehicles.size()))
    j["vehicle"] = sc.vehicles[static_cast<std::size_t>(e.vehicle)].name;
  if (e.kind == RunEventKind::collision) {
    j["with"] = body_name(sc, e.other_kind, e.other);
    j["with_kind"] = to_string(e.other_kind);
    j["depth_m"] = e.depth_m;
  }
  if (e.kind == RunEventKind::crash) {
    j["with"] = body_name(sc, e.other_kind, e.other);
    j["with_kind"] = to_string(e.other_kind);
    j["relative_speed_mps"] = e.relative_speed_mps;
    j["fcl_depth_m"] = e.depth_m;
    j["fcl_clearance_m"] = e.fcl_clearance_m;
  }
  if (!e.detail.empty()) j["detail"] = e.detail;
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string summary_json(const Scenario& sc, const RunMetrics& m,
                         const std::vector<std::string>& notes) {
  nlohmann::json j;
  j["scenario"] = sc.name;
  j["variant"] = sc.variant;
  j["interrupted"] = m.interrupted;
  j["file"] = sc.file.string();
  j["seed"] = sc.disturbances.seed;
  j["scheme"] = controller::to_string(sc.controller.scheme);
  j["robust"] = sc.controller.robust;
  if (sc.controller.robust) j["disturbance_set"] = sc.controller.w_description;
  j["success"] = m.success;
  j["failures"] = m.failures;
  j["physics_obstacles"] = to_string(sc.obstacle_mode);
  nlohmann::json crash_list = nlohmann::json::array();
  for (const auto& c : m.crashes)
    crash_list.push_back({{"vehicle", sc.vehicles[static_cast<std::size_t>(c.vehicle)].name},
                          {"time_s", c.time_s},
                          {"step", c.physics_step},
                          {"with", body_name(sc, c.with_kind, c.with)},
                          {"with_kind", to_string(c.with_kind)},
                          {"relative_speed_mps", c.relative_speed_mps},
                          {"fcl_depth_m", std::max(0.0, -c.fcl_clearance_m)},
                          {"fcl_clearance_m", c.fcl_clearance_m},
                          {"bullet_distance_m", c.bullet_distance_m},
                          {"impulse_Ns", c.impulse_Ns}});
  j["crashes"] = {{"count", m.crashes.size()}, {"list", crash_list}};
  if (!sc.faults.empty()) {
    const FaultMetrics& f = m.faults;
    nlohmann::json rotors = nlohmann::json::array();
    for (const auto& r : f.rotor_failures)
      rotors.push_back({{"vehicle", sc.vehicles[static_cast<std::size_t>(r.vehicle)].name},
                        {"rotor", r.rotor},
                        {"factor", r.factor},
                        {"time_s", r.time_s}});
    j["faults"] = {{"count", sc.faults.size()},
                   {"rotor_failures", rotors},
                   {"noisy_measurements", f.noisy_measurements},
                   {"radio",
                    {{"broadcasts", f.broadcasts},
                     {"link_sends", f.link_sends},
                     {"lost", f.lost},
                     {"out_of_range", f.out_of_range},
                     {"delayed", f.delayed},
                     {"stale_views", f.stale_views},
                     {"max_stale_ticks", f.max_stale_ticks}}}};
  }
  j["collisions"] = {{"total", m.collisions},
                     {"vehicle_obstacle", m.vehicle_obstacle_collisions},
                     {"vehicle_vehicle", m.vehicle_vehicle_collisions},
                     {"max_penetration_m", m.max_penetration_m}};
  nlohmann::json pairs = nlohmann::json::array();
  for (const auto& p : m.pair_minima)
    pairs.push_back({{"a", p.a},
                     {"b", p.b},
                     {"min_clearance_m", num(p.min_clearance_m)},
                     {"exact", p.exact},
                     {"time_s", p.time_s}});
  j["min_clearance"] = {{"vehicle_vehicle_m", num(m.min_clearance_vehicle_vehicle_m)},
                        {"vehicle_obstacle_m", num(m.min_clearance_vehicle_obstacle_m)},
                        {"vehicle_vehicle_exact", m.min_clearance_vehicle_vehicle_exact},
                        {"vehicle_obstacle_exact", m.min_clearance_vehicle_obstacle_exact},
                        {"pairs", pairs},
                        {"note",
                         "FCL signed clearance; pairs with exact=false never came within the "
                         "broadphase cutoff and carry a lower bound"}};
  j["formation_error_m"] = {{"mean", m.formation_error_mean_m},
                            {"rms", m.formation_error_rms_m},
                            {"max", m.formation_error_max_m},
                            {"final_mean", m.formation_error_final_m}};
  nlohmann::json targets = nlohmann::json::array();
  for (const auto& t : m.targets) {
    std::vector<double> p(t.position_m.data(), t.position_m.data() + t.position_m.size());
    targets.push_back(
        {{"vehicle", t.vehicle},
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
  // the same as numbers, and what the time-series plots (skein plot) draw their limits from
  nlohmann::json tight = nlohmann::json::array();
  for (const auto& t : m.tightening)
    tight.push_back({{"vehicle", t.vehicle},
                     {"step_s", t.step_s},
                     {"position_margin_m", t.position_margin_m},
                     {"d_safe_tightened_m", t.d_safe_tightened_m}});
  j["tightening"] = tight;
  j["dims"] = sc.dims;
  j["tick_s"] = sc.controller.tick_s;
  j["duration_s"] = sc.duration_s;
  j["limits"] = {{"v_max_mps", num(sc.controller.limits.v_max_mps)},
                 {"a_max_mps2", num(sc.controller.limits.a_max_mps2)},
                 {"d_safe_m", sc.controller.d_safe_m},
                 {"note", "per axis (infinity norm), as the MPC bounds them; null: no bound"}};
  nlohmann::json vehicles = nlohmann::json::array();
  for (const auto& v : sc.vehicles)
    vehicles.push_back({{"name", v.name},
                        {"radius_m", v.radius_m},
                        {"margin_m", v.margin_m},
                        {"kp_per_s2", v.controller.model.kp_per_s2},
                        {"kd_per_s", v.controller.model.kd_per_s}});
  j["vehicles"] = vehicles;
  nlohmann::json obstacles = nlohmann::json::array();
  for (const auto& o : sc.obstacles)
    obstacles.push_back({{"name", o.name}, {"known_in_advance", o.known_in_advance}});
  j["obstacles"] = obstacles;
  j["notes"] = notes;
  // names are validated UTF-8 at load; replace anything else rather than lose the summary
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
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
        throw std::invalid_argument(
            "--out " + dir.string() +
            ": output folder exists and is not empty (pass --overwrite to replace a "
            "previous run's files)");
      for (const char* name : kOutputFiles) fs::remove(dir / name, ec);
      fs::remove_all(dir / "frames", ec);
      fs::remove_all(dir / "plots", ec);  // skein plot's default folder: of the old run
    }
  } else {
    fs::create_directories(dir, ec);
    if (ec)
      throw std::invalid_argument("--out " + dir.string() +
                                  ": cannot create the folder: " + ec.message());
  }
  // the folder must be writable before an hour of physics finds out otherwise
  const fs::path probe = dir / ".skein_write_probe";
  {
    std::ofstream f(probe);
    if (!f) throw std::invalid_argument("--out " + dir.string() + ": folder is not writable");
  }
  fs::remove(probe, ec);
}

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

RunResult run_scenario(const Scenario& sc, const RunOptions& opt) {
  namespace fs = std::filesystem;
  RunResult res;
  res.out_dir = opt.out_dir;
  const bool files = opt.write_files;
  bool video = files && opt.render && opt.video.value_or(sc.outputs.video);

  // everything that can fail is checked before the physics starts
  if (files) prepare_output_dir(opt.out_dir, opt.overwrite);
  // what `skein check` warns of, a run says too (and keeps in the summary)
  for (const auto& note : sc.notes) {
    res.notes.push_back(note);
    if (!opt.quiet) std::cerr << "[skein] note: " << note << "\n";
  }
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
    // a video that cannot be recorded costs the video, not the run (nothing else is lost)
    if (!vc.ok()) {
      res.notes.push_back("video not recorded: " + vc.message());
      if (!opt.quiet) std::cerr << "[skein] warning: video not recorded: " << vc.message() << "\n";
      video = false;
    }
    for (const auto& n : vc.notices) res.notes.push_back("video: " + n);
  }
  CoSimulation sim(sc);

  std::unique_ptr<render::Renderer> renderer;
  std::unique_ptr<render::VideoWriter> writer;
  render::Image image;
  render::CameraSpec cam;
  cam.mode = sc.outputs.camera == CameraKind::top ? render::CameraMode::top_down
                                                  : render::CameraMode::perspective;
  if (video) {
    render::RendererOptions ro;
    ro.width_px = sc.outputs.width_px;
    ro.height_px = sc.outputs.height_px;
    try {
      renderer = std::make_unique<render::Renderer>(ro);
      writer = std::make_unique<render::VideoWriter>(vo);
    } catch (const std::exception& e) {
      res.notes.push_back(std::string("video not recorded: ") + e.what());
      if (!opt.quiet) std::cerr << "[skein] warning: video not recorded: " << e.what() << "\n";
      writer.reset();
    }
    if (writer && !writer->notice().empty()) res.notes.push_back("video: " + writer->notice());
  }
  if (writer) {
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
  std::vector<TighteningFigures> tightening = sim.tightening();
  // the physics, with the logs streamed to disk as it goes (every simulated second) and a stop
  // request (SIGINT/SIGTERM in the CLI) honoured at the next step
  std::optional<SummaryFile> summary;
  std::optional<OutputStreams> streams;
  if (files) {
    summary.emplace(opt.out_dir);
    if (!summary->reserved())
      res.notes.push_back("summary.json: could not reserve its space before the run");
    streams.emplace(opt.out_dir, sim);
  }
  const int64_t flush_every =
      std::max<int64_t>(1, static_cast<int64_t>(std::llround(1.0 / sc.physics_step_s)));
  bool interrupted = false;
  while (sim.step()) {
    if (opt.stop_requested && opt.stop_requested->load()) {
      interrupted = true;
      break;
    }
    if (streams && sim.physics_step() % flush_every == 0) streams->flush(sim);
  }
  if (interrupted) sim.stop();
  if (streams) {
    streams->flush(sim);
    streams->close();
  }
  res.metrics = sim.metrics();
  res.metrics.robustness = robustness;
  res.metrics.tightening = tightening;
  res.metrics.interrupted = interrupted;
  if (interrupted)
    res.notes.push_back("interrupted at t = " + std::to_string(sim.time_s()) +
                        " s: outputs hold everything up to then");
  for (const auto& e : sim.events())
    if (e.kind == RunEventKind::notice) res.notes.push_back(e.detail);
  if (streams)
    for (const auto& pbl : streams->problems()) res.notes.push_back(pbl);
  // provenance: the validated scenario as run (variant and --set overrides applied)
  if (files) {
    std::ofstream f(opt.out_dir / "scenario.txt");
    f << describe(sc);
    if (!f) res.notes.push_back("could not write " + (opt.out_dir / "scenario.txt").string());
  }
  // the summary first, then the late stages (video, figures, analysis): a late stage that fails
  // or never ends costs a note, not the run
  auto write_summary = [&] {
    if (!summary) return;
    const std::string err = summary->write(summary_json(sc, res.metrics, res.notes));
    if (!err.empty()) {
      res.notes.push_back("summary.json: " + err);
      if (!opt.quiet) std::cerr << "[skein] summary.json not written: " << err << "\n";
    }
  };
  write_summary();
  auto late = [&](const char* what, auto&& stage) {
    try {
      stage();
    } catch (const std::exception& e) {
      res.notes.push_back(std::string(what) + " failed: " + e.what());
    }
  };
  late("video", [&] {
    if (!writer) return;
    render::VideoResult vr = writer->close();
    res.video_written = vr.ok;
    if (!vr.ok || !vr.mp4) res.notes.push_back("video: " + vr.message);
  });
  late("figure", [&] {
    res.figure = figure_spec(sim);
    if (!opt.render || !files) return;
    res.figure_written = write_figures(sim, res.figure, opt.out_dir, renderer, image, res.notes);
  });
  late("monodromy", [&] {
    // per vehicle (the formation system is block diagonal): linear in the fleet, 100 vehicles ~0.1
    // s
    MonodromySummary mono = monodromy_report(sc);
    res.metrics.monodromy_spectral_radius = mono.spectral_radius;
  });
  write_summary();
  if (opt.on_finished) opt.on_finished(sim);
  return res;
}

std::string check_scenario(const std::filesystem::path& file, const LoadOptions& lo) {
  Scenario sc = load_scenario(file, lo);
  // what `run` would refuse at start-up (the controller's checks of the initial state, e.g.
  // hover boxes that W makes too large for the spacing) is refused here first, per variant
  std::vector<std::string> to_build{lo.variant};
  if (lo.variant.empty())
    for (const auto& v : sc.variant_names) to_build.push_back(v);
  for (const auto& v : to_build) {
    LoadOptions lv = lo;
    lv.variant = v;
    Scenario sv = v == lo.variant ? sc : load_scenario(file, lv);
    try {
      CoSimulation probe(sv);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string(e.what()) +
                                  (v.empty() ? "" : " (variant '" + v + "')"));
    }
  }
  std::string text = describe(sc);
  for (const auto& note : sc.notes) text += "note: " + note + "\n";
  text += "OK: " + file.string() + " and its " + std::to_string(sc.variant_names.size()) +
          " variant(s) are valid\n";
  return text;
}

std::vector<std::string> write_outputs(const CoSimulation& sim, const RunMetrics& metrics,
                                       std::vector<std::string> notes,
                                       const std::filesystem::path& dir, bool overwrite,
                                       bool render) {
  prepare_output_dir(dir, overwrite);
  SummaryFile summary(dir);
  {
    OutputStreams streams(dir, sim);
    streams.flush(sim);
    streams.close();
    for (const auto& pbl : streams.problems()) notes.push_back(pbl);
  }
  {
    std::ofstream f(dir / "scenario.txt");
    f << describe(sim.scenario());
    if (!f) notes.push_back("could not write " + (dir / "scenario.txt").string());
  }
  if (render) {
    std::unique_ptr<render::Renderer> renderer;
    render::Image image;
    write_figures(sim, figure_spec(sim), dir, renderer, image, notes);
  }
  const std::string err = summary.write(summary_json(sim.scenario(), metrics, notes));
  if (!err.empty()) notes.push_back("summary.json: " + err);
  return notes;
}

}  // namespace skein::cosim
