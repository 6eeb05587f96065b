// The run's logs as files (run.h): trajectory.csv, commands.csv, solves.csv, disturbances.csv,
// clearances.csv and events.jsonl, streamed by OutputStreams (run_internal.h) as the run goes.
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>

#include "cosim/run.h"
#include "cosim/run_internal.h"

namespace skein::cosim {

namespace {

// One CSV row, built in memory and written with one fwrite: numbers by std::to_chars — doubles
// as printf's %.17g (round-trips every double; inf and nan as printf writes them), integers as
// %d — byte for byte what fprintf wrote, without parsing a format per field (a city's
// clearances row is 200 numbers, a fleet's trajectory 17 per vehicle and sample).
class Row {
 public:
  Row& num(double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general, 17);
    s_.append(buf, static_cast<std::size_t>(r.ptr - buf));
    return *this;
  }
  Row& integer(int64_t v) {
    char buf[24];
    const auto r = std::to_chars(buf, buf + sizeof(buf), v);
    s_.append(buf, static_cast<std::size_t>(r.ptr - buf));
    return *this;
  }
  Row& text(const std::string& t) {
    s_.append(t);
    return *this;
  }
  Row& sep() {
    s_.push_back(',');
    return *this;
  }
  // ends the row and writes it; the buffer is kept for the next one
  void write(std::FILE* f) {
    s_.push_back('\n');
    std::fwrite(s_.data(), 1, s_.size(), f);
    s_.clear();
  }

 private:
  std::string s_;
};

const char* const kTrajectoryHeader =
    "step,time_s,vehicle,name,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,qw,qx,qy,qz,wx_B_radps,wy_B_radps,"
    "wz_B_radps\n";
void write_trajectory(const CoSimulation& sim, std::FILE* f, std::size_t from) {
  const auto& sc = sim.scenario();
  Row row;
  for (std::size_t r = from; r < sim.trajectory().size(); ++r) {
    const auto& s = sim.trajectory()[r];
    for (std::size_t i = 0; i < s.states.size(); ++i) {
      const auto& x = s.states[i];
      row.integer(s.physics_step)
          .sep()
          .num(static_cast<double>(s.physics_step) * sc.physics_step_s);
      row.sep().integer(static_cast<int64_t>(i)).sep().text(sc.vehicles[i].name);
      for (double v : {x.position_W_m.x(), x.position_W_m.y(), x.position_W_m.z(),
                       x.velocity_W_mps.x(), x.velocity_W_mps.y(), x.velocity_W_mps.z(), x.q_WB.w(),
                       x.q_WB.x(), x.q_WB.y(), x.q_WB.z(), x.angular_velocity_B_radps.x(),
                       x.angular_velocity_B_radps.y(), x.angular_velocity_B_radps.z()})
        row.sep().num(v);
      row.write(f);
    }
  }
}

const char* const kCommandsHeader = "tick,time_s,vehicle,name,ux_m,uy_m,uz_m\n";
void write_commands(const CoSimulation& sim, std::FILE* f, std::size_t from) {
  const auto& sc = sim.scenario();
  Row row;
  for (std::size_t r = from; r < sim.commands().size(); ++r) {
    const auto& c = sim.commands()[r];
    row.integer(c.tick).sep().num(static_cast<double>(c.tick) * sc.controller.tick_s);
    row.sep().integer(c.vehicle).sep().text(sc.vehicles[c.vehicle].name);
    for (int a = 0; a < 3; ++a) row.sep().num(c.command_m(a));
    row.write(f);
  }
}

const char* const kSolvesHeader =
    "vehicle,name,tick,time_s,status,nodes,solve_time_s,build_time_s,cost,disjunctions\n";
void write_solves(const CoSimulation& sim, std::FILE* f, std::size_t from) {
  const auto& sc = sim.scenario();
  Row row;
  for (std::size_t r = from; r < sim.solves().size(); ++r) {
    const auto& s = sim.solves()[r];
    const std::string name = s.vehicle >= 0 ? sc.vehicles[s.vehicle].name : std::string("fleet");
    row.integer(s.vehicle).sep().text(name).sep().integer(s.tick).sep();
    row.num(static_cast<double>(s.tick) * sc.controller.tick_s).sep();
    row.text(solver::to_string(s.status)).sep().integer(s.nodes).sep();
    row.num(s.solve_time_s).sep().num(s.build_time_s).sep();
    if (std::isfinite(s.cost))
      row.num(s.cost);
    else
      row.text("inf");
    row.sep().integer(s.disjunctions).write(f);
  }
}

const char* const kKicksHeader = "tick,time_s,vehicle,name,wx_m,wy_m,wz_m\n";
void write_kicks(const CoSimulation& sim, std::FILE* f, std::size_t from) {
  const auto& sc = sim.scenario();
  Row row;
  for (std::size_t r = from; r < sim.kicks().size(); ++r) {
    const auto& k = sim.kicks()[r];
    row.integer(k.tick).sep().num(static_cast<double>(k.tick) * sc.controller.tick_s);
    row.sep().integer(k.vehicle).sep().text(sc.vehicles[k.vehicle].name);
    for (int a = 0; a < 3; ++a) row.sep().num(k.kick_m(a));
    row.write(f);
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
  Row row;
  for (std::size_t r = from; r < sim.clearance_log().size(); ++r) {
    const auto& c = sim.clearance_log()[r];
    row.integer(c.physics_step).sep().num(static_cast<double>(c.physics_step) * sc.physics_step_s);
    row.sep().integer(c.vehicle).sep().text(sc.vehicles[static_cast<std::size_t>(c.vehicle)].name);
    row.sep().num(c.formation_error_m).sep().integer(c.nearest_vehicle).sep();
    row.num(c.nearest_vehicle_clearance_m);
    for (double v : c.obstacle_clearance_m) row.sep().num(v);
    row.write(f);
  }
}

// plans.csv: one row per point of every plan (the colleague's exporter and the viewer read these
// columns by name: keep them)
const char* const kPlansHeader = "tick,time_s,vehicle,name,k,t_s,x_m,y_m,z_m,hover_box_m\n";
void write_plans(const CoSimulation& sim, std::FILE* f, std::size_t from) {
  const auto& sc = sim.scenario();
  Row row;
  for (std::size_t r = from; r < sim.plan_log().size(); ++r) {
    const PlanLogRow& p = sim.plan_log()[r];
    const std::string& name = sc.vehicles[static_cast<std::size_t>(p.vehicle)].name;
    for (std::size_t k = 0; k < p.position_m.size(); ++k) {
      row.integer(p.tick).sep().num(static_cast<double>(p.tick) * sc.controller.tick_s);
      row.sep().integer(p.vehicle).sep().text(name).sep().integer(static_cast<int64_t>(k));
      row.sep().num(p.t_s[k]);
      for (int a = 0; a < 3; ++a) row.sep().num(p.position_m[k](a));
      row.sep().num(p.hover_box_m).write(f);
    }
  }
}

void write_events(const CoSimulation& sim, std::FILE* f, std::size_t from) {
  for (std::size_t r = from; r < sim.events().size(); ++r) {
    const std::string line = event_json(sim.scenario(), sim.events()[r]) + "\n";
    std::fputs(line.c_str(), f);
  }
}

}  // namespace

// what a crash or a collision was with, by name ("ground" for the ground)
std::string body_name(const Scenario& sc, CollisionWith kind, int index) {
  if (kind == CollisionWith::obstacle && index >= 0 &&
      index < static_cast<int>(sc.obstacles.size()))
    return sc.obstacles[static_cast<std::size_t>(index)].name;
  if (kind == CollisionWith::vehicle && index >= 0 && index < static_cast<int>(sc.vehicles.size()))
    return sc.vehicles[static_cast<std::size_t>(index)].name;
  return kind == CollisionWith::ground ? "ground" : "";
}

OutputStreams::OutputStreams(const std::filesystem::path& dir, const CoSimulation& sim) {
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
  add(dir, "plans.csv", kPlansHeader, write_plans,
      [](const CoSimulation& s) { return s.plan_log().size(); });
}

void OutputStreams::flush(const CoSimulation& sim) {
  for (auto& s : streams_) {
    if (!s.f) continue;
    const std::size_t n = s.count(sim);
    if (n > s.written) s.write(sim, s.f, s.written);
    s.written = n;
    if (std::fflush(s.f) != 0 || std::ferror(s.f)) fail(s, std::strerror(errno));
  }
}

void OutputStreams::close() {
  for (auto& s : streams_)
    if (s.f) {
      if (std::fclose(s.f) != 0)
        s.error = s.error.empty() ? std::string(std::strerror(errno)) : s.error;
      s.f = nullptr;
    }
}

std::vector<std::string> OutputStreams::problems() const {
  std::vector<std::string> out;
  for (const auto& s : streams_)
    if (!s.error.empty())
      out.push_back(s.path.string() + " incomplete (written up to row " +
                    std::to_string(s.written) + "): " + s.error);
  return out;
}

void OutputStreams::add(const std::filesystem::path& dir, const char* name,
                        const std::string& header, Writer w,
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

void OutputStreams::fail(Stream& s, const std::string& why) {
  if (s.error.empty()) s.error = why;
  if (s.f) std::fclose(s.f);
  s.f = nullptr;
}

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

}  // namespace skein::cosim
