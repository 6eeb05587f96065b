// The extension module skein._skein (docs/python.md): a thin layer over cosim/ with the same
// load_scenario, check_scenario and run_scenario as the `skein` command, and CoSimulation's step
// API. The pure-Python package (python/skein/) is the face users see; this file only converts.
//
// Why it is shaped like this:
// - Errors: skein::InputError (bad input: what the CLI prints after "skein: error: " and exits 2
//   for) and any other std::invalid_argument become skein.InputError, a ValueError with the same
//   message; the step API's
//   std::logic_error (a call the run's state does not allow: after the end, inside a tick) becomes
//   skein.SimulationEnded, a RuntimeError. Anything else stays pybind11's RuntimeError.
// - The GIL is released over everything long (loading meshes, a whole run, one tick). A whole run
//   goes on in a worker thread while the calling thread polls Python's signal handlers, so Ctrl-C
//   stops it at the next physics step like the CLI's SIGINT (outputs written, "interrupted").
// - Arrays: the logs are copied once, from the simulation's structs into flat buffers (without
//   the GIL), and those buffers become the numpy arrays' own memory (no second copy).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <typeinfo>
#include <utility>
#include <vector>

#include "cosim/cosim.h"
#include "cosim/monodromy.h"
#include "cosim/run.h"
#include "cosim/scenario.h"
#include "skein_version.h"

namespace py = pybind11;
using namespace skein::cosim;

namespace {

// --- arrays -------------------------------------------------------------------------------------

// A numpy array that owns `v` (moved to the heap, freed with the array): no copy.
template <class T>
py::array_t<T> owned_array(std::vector<T>&& v, std::vector<py::ssize_t> shape) {
  auto* heap = new std::vector<T>(std::move(v));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(std::move(shape), heap->data(), owner);
}

// The in-memory logs of a simulation as flat buffers, filled without the GIL.
struct Logs {
  py::ssize_t samples = 0, vehicles = 0;
  std::vector<int64_t> traj_step;
  std::vector<double> traj_time, traj_state;  // samples x vehicles x 13, trajectory.csv's columns
  std::vector<int64_t> cmd_tick;
  std::vector<int32_t> cmd_vehicle;
  std::vector<double> cmd_time, cmd_m;
  std::vector<int32_t> solve_vehicle, solve_disjunctions;
  std::vector<int64_t> solve_tick, solve_nodes;
  std::vector<double> solve_time, solve_solve_s, solve_build_s, solve_cost;
  std::vector<std::string> solve_status;
  std::vector<int64_t> kick_tick;
  std::vector<int32_t> kick_vehicle;
  std::vector<double> kick_time, kick_m;
  std::vector<std::string> events;  // events.jsonl's lines
  std::vector<std::string> vehicle_names, obstacle_names;
};

Logs collect(const CoSimulation& sim) {
  const Scenario& sc = sim.scenario();
  Logs L;
  L.vehicles = static_cast<py::ssize_t>(sc.vehicles.size());
  L.samples = static_cast<py::ssize_t>(sim.trajectory().size());
  for (const auto& v : sc.vehicles) L.vehicle_names.push_back(v.name);
  for (const auto& o : sc.obstacles) L.obstacle_names.push_back(o.name);
  L.traj_state.reserve(static_cast<std::size_t>(L.samples * L.vehicles * 13));
  for (const auto& s : sim.trajectory()) {
    L.traj_step.push_back(s.physics_step);
    L.traj_time.push_back(static_cast<double>(s.physics_step) * sc.physics_step_s);
    for (const auto& x : s.states)
      for (double v : {x.position_W_m.x(), x.position_W_m.y(), x.position_W_m.z(),
                       x.velocity_W_mps.x(), x.velocity_W_mps.y(), x.velocity_W_mps.z(), x.q_WB.w(),
                       x.q_WB.x(), x.q_WB.y(), x.q_WB.z(), x.angular_velocity_B_radps.x(),
                       x.angular_velocity_B_radps.y(), x.angular_velocity_B_radps.z()})
        L.traj_state.push_back(v);
  }
  for (const auto& c : sim.commands()) {
    L.cmd_tick.push_back(c.tick);
    L.cmd_vehicle.push_back(c.vehicle);
    L.cmd_time.push_back(static_cast<double>(c.tick) * sc.controller.tick_s);
    for (int a = 0; a < 3; ++a) L.cmd_m.push_back(c.command_m(a));
  }
  for (const auto& s : sim.solves()) {
    L.solve_vehicle.push_back(s.vehicle);
    L.solve_tick.push_back(s.tick);
    L.solve_time.push_back(static_cast<double>(s.tick) * sc.controller.tick_s);
    L.solve_status.push_back(skein::solver::to_string(s.status));
    L.solve_nodes.push_back(s.nodes);
    L.solve_solve_s.push_back(s.solve_time_s);
    L.solve_build_s.push_back(s.build_time_s);
    L.solve_cost.push_back(s.cost);
    L.solve_disjunctions.push_back(s.disjunctions);
  }
  for (const auto& k : sim.kicks()) {
    L.kick_tick.push_back(k.tick);
    L.kick_vehicle.push_back(k.vehicle);
    L.kick_time.push_back(static_cast<double>(k.tick) * sc.controller.tick_s);
    for (int a = 0; a < 3; ++a) L.kick_m.push_back(k.kick_m(a));
  }
  for (const auto& e : sim.events()) L.events.push_back(event_json(sc, e));
  return L;
}

// Events as events.jsonl has them: the same JSON text (cosim::event_json), parsed by Python's json
// module, so the keys and values cannot drift apart. The text is made without the GIL.
py::list events_list(const std::vector<std::string>& lines) {
  py::object loads = py::module_::import("json").attr("loads");
  py::list out;
  for (const auto& l : lines) out.append(loads(l));
  return out;
}

py::dict to_python(Logs&& L) {
  using S = py::ssize_t;
  py::dict traj, cmd, solves, kicks;
  const S m = L.samples, n = L.vehicles;
  traj["step"] = owned_array(std::move(L.traj_step), {m});
  traj["time_s"] = owned_array(std::move(L.traj_time), {m});
  traj["state"] = owned_array(std::move(L.traj_state), {m, n, S{13}});
  const S c = static_cast<S>(L.cmd_tick.size());
  cmd["tick"] = owned_array(std::move(L.cmd_tick), {c});
  cmd["vehicle"] = owned_array(std::move(L.cmd_vehicle), {c});
  cmd["time_s"] = owned_array(std::move(L.cmd_time), {c});
  cmd["command_m"] = owned_array(std::move(L.cmd_m), {c, S{3}});
  const S s = static_cast<S>(L.solve_tick.size());
  solves["vehicle"] = owned_array(std::move(L.solve_vehicle), {s});
  solves["tick"] = owned_array(std::move(L.solve_tick), {s});
  solves["time_s"] = owned_array(std::move(L.solve_time), {s});
  solves["status"] = L.solve_status;
  solves["nodes"] = owned_array(std::move(L.solve_nodes), {s});
  solves["solve_time_s"] = owned_array(std::move(L.solve_solve_s), {s});
  solves["build_time_s"] = owned_array(std::move(L.solve_build_s), {s});
  solves["cost"] = owned_array(std::move(L.solve_cost), {s});
  solves["disjunctions"] = owned_array(std::move(L.solve_disjunctions), {s});
  const S k = static_cast<S>(L.kick_tick.size());
  kicks["tick"] = owned_array(std::move(L.kick_tick), {k});
  kicks["vehicle"] = owned_array(std::move(L.kick_vehicle), {k});
  kicks["time_s"] = owned_array(std::move(L.kick_time), {k});
  kicks["kick_m"] = owned_array(std::move(L.kick_m), {k, S{3}});
  py::list events = events_list(L.events);
  py::dict out;
  out["trajectory"] = traj;
  out["commands"] = cmd;
  out["solves"] = solves;
  out["kicks"] = kicks;
  out["events"] = events;
  out["vehicles"] = L.vehicle_names;
  out["obstacles"] = L.obstacle_names;
  return out;
}

// --- scenarios ----------------------------------------------------------------------------------

// A loaded, validated scenario and how it was loaded (check() reloads the file with the same
// options, as `skein check` does).
struct PyScenario {
  std::shared_ptr<const Scenario> sc;
  LoadOptions options;
  std::filesystem::path file;
};

// Runs `work` on a worker thread with the GIL released while the calling (main) thread runs
// Python's signal handlers every 0.1 s: Ctrl-C sets `stop` (the work polls it: a load, a run)
// and the KeyboardInterrupt is raised once the work has ended; an exception of the work is
// re-raised here (skein::Interrupted, the stop's own, gives way to the KeyboardInterrupt).
template <class Work>
void with_keyboard_interrupt(std::atomic<bool>& stop, Work&& work) {
  std::exception_ptr failure;
  std::mutex mu;
  std::condition_variable cv;
  bool finished = false;
  std::optional<py::error_already_set> interrupt;
  {
    py::gil_scoped_release release;
    std::thread worker([&] {
      try {
        work();
      } catch (...) {
        failure = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(mu);
      finished = true;
      cv.notify_all();
    });
    std::unique_lock<std::mutex> lock(mu);
    // NOLINTNEXTLINE(bugprone-infinite-loop): `finished` is set by the worker, under mu
    while (!finished) {
      cv.wait_for(lock, std::chrono::milliseconds(100));
      if (finished || interrupt) continue;
      lock.unlock();
      {
        py::gil_scoped_acquire gil;
        // runs Python's signal handlers (main thread only): Ctrl-C raises KeyboardInterrupt here
        if (PyErr_CheckSignals() != 0) {
          interrupt.emplace();  // fetches the pending exception, re-raised after the work stops
          stop.store(true);
        }
      }
      lock.lock();
    }
    lock.unlock();
    worker.join();
  }
  if (interrupt) throw *interrupt;
  if (failure) std::rethrow_exception(failure);
}

PyScenario load(const std::filesystem::path& file, const std::string& variant,
                std::optional<uint64_t> seed, const std::vector<std::string>& overrides,
                const std::filesystem::path& assets_dir, bool allow_long) {
  PyScenario s;
  s.file = file;
  s.options.variant = variant;
  s.options.seed = seed;
  s.options.overrides = overrides;
  s.options.assets_dir = assets_dir;
  s.options.allow_long = allow_long;
  // meshes, hulls, the controller's validation: seconds for a large mesh, so Ctrl-C is honoured
  std::atomic<bool> stop{false};
  LoadOptions lo = s.options;
  lo.stop = skein::StopToken{&stop};
  with_keyboard_interrupt(
      stop, [&] { s.sc = std::make_shared<const Scenario>(load_scenario(file, lo)); });
  return s;
}

py::list targets_of(const Scenario& sc) {
  py::list out;
  for (const auto& t : sc.success.targets) {
    py::dict d;
    d["vehicle"] = t.vehicle;
    d["position_m"] =
        std::vector<double>(t.position_m.data(), t.position_m.data() + t.position_m.size());
    d["tolerance_m"] = t.tolerance_m;
    d["deadline_s"] = t.deadline_s;
    out.append(d);
  }
  return out;
}

// --- a whole run --------------------------------------------------------------------------------

py::dict run(const PyScenario& s, const std::optional<std::filesystem::path>& out, bool overwrite,
             bool render, std::optional<bool> video, bool quiet, int threads) {
  Scenario sc = *s.sc;
  sc.controller.threads = threads;
  RunOptions ro;
  ro.write_files = out.has_value();
  if (out) ro.out_dir = *out;
  ro.overwrite = overwrite;
  ro.render = render;
  ro.video = video;
  ro.quiet = quiet;
  std::atomic<bool> stop{false};
  ro.stop_requested = &stop;
  Logs logs;
  ro.on_finished = [&logs](const CoSimulation& sim) { logs = collect(sim); };

  RunResult res;
  with_keyboard_interrupt(stop, [&] { res = run_scenario(sc, ro); });
  py::dict d = to_python(std::move(logs));
  d["summary_json"] = summary_json(sc, res.metrics, res.notes);
  d["notes"] = res.notes;
  d["out_dir"] = out ? py::cast(res.out_dir) : py::none();
  d["figure_written"] = res.figure_written;
  d["video_written"] = res.video_written;
  return d;
}

// --- the step API -------------------------------------------------------------------------------

// One call at a time on a Simulation: the long ones release the GIL, so without this a second
// Python thread could step the same simulation concurrently (a data race, not an exception).
class BusyGuard {
 public:
  explicit BusyGuard(std::atomic<bool>& busy) : busy_(busy) {
    if (busy_.exchange(true))
      throw std::runtime_error(
          "skein.Simulation: busy with a call from another thread (one call at a time)");
  }
  ~BusyGuard() { busy_.store(false); }
  BusyGuard(const BusyGuard&) = delete;
  BusyGuard& operator=(const BusyGuard&) = delete;

 private:
  std::atomic<bool>& busy_;
};

class PySimulation {
 public:
  PySimulation(const PyScenario& s, int threads) : base_(*s.sc) {
    base_.controller.threads = threads;
    build(std::nullopt);
  }

  void reset(std::optional<uint64_t> seed) {
    BusyGuard guard(busy_);
    build(seed);
  }

  bool step() {
    BusyGuard guard(busy_);
    py::gil_scoped_release release;
    return sim_->step_tick();
  }
  void stop() {
    BusyGuard guard(busy_);
    sim_->stop();
  }

  py::dict state() const {
    BusyGuard guard(busy_);
    const std::vector<skein::sim::VehicleState> st = sim_->states();
    const py::ssize_t n = static_cast<py::ssize_t>(st.size());
    std::vector<double> p, v, q, w;
    for (const auto& x : st) {
      p.insert(p.end(), {x.position_W_m.x(), x.position_W_m.y(), x.position_W_m.z()});
      v.insert(v.end(), {x.velocity_W_mps.x(), x.velocity_W_mps.y(), x.velocity_W_mps.z()});
      q.insert(q.end(), {x.q_WB.w(), x.q_WB.x(), x.q_WB.y(), x.q_WB.z()});
      w.insert(w.end(), {x.angular_velocity_B_radps.x(), x.angular_velocity_B_radps.y(),
                         x.angular_velocity_B_radps.z()});
    }
    py::dict d;
    d["position_m"] = owned_array(std::move(p), {n, 3});
    d["velocity_mps"] = owned_array(std::move(v), {n, 3});
    d["attitude_wxyz"] = owned_array(std::move(q), {n, 4});
    d["angular_velocity_radps"] = owned_array(std::move(w), {n, 3});
    d["time_s"] = sim_->time_s();
    d["tick"] = sim_->tick();
    d["physics_step"] = sim_->physics_step();
    return d;
  }

  py::dict clearances() const {
    BusyGuard guard(busy_);
    Clearances c;
    {
      py::gil_scoped_release release;
      c = sim_->clearances();
    }
    auto mat = [](const Eigen::MatrixXd& m) {
      std::vector<double> buf(static_cast<std::size_t>(m.size()));
      for (Eigen::Index i = 0; i < m.rows(); ++i)
        for (Eigen::Index j = 0; j < m.cols(); ++j)
          buf[static_cast<std::size_t>(i * m.cols() + j)] = m(i, j);
      return owned_array(std::move(buf), {m.rows(), m.cols()});
    };
    py::dict d;
    d["vehicle_obstacle_m"] = mat(c.vehicle_obstacle_m);
    d["vehicle_vehicle_m"] = mat(c.vehicle_vehicle_m);
    return d;
  }

  // rows of a C-contiguous float64 array already checked for shape by the Python layer
  void set_commands(const py::array_t<double, py::array::c_style | py::array::forcecast>& u) {
    BusyGuard guard(busy_);
    if (u.ndim() != 2)
      throw std::invalid_argument("set_commands: commands must be a 2-D array (vehicles x dims)");
    std::vector<Eigen::VectorXd> cmds;
    auto r = u.unchecked<2>();
    for (py::ssize_t i = 0; i < r.shape(0); ++i) {
      Eigen::VectorXd c(r.shape(1));
      for (py::ssize_t a = 0; a < r.shape(1); ++a) c(a) = r(i, a);
      cmds.push_back(c);
    }
    sim_->set_external_commands(cmds);
  }

  py::array_t<double> mpc_commands() {
    BusyGuard guard(busy_);
    std::vector<Eigen::VectorXd> u;
    {
      py::gil_scoped_release release;  // the MPC solves
      u = sim_->controller_commands();
    }
    const py::ssize_t n = static_cast<py::ssize_t>(u.size());
    const py::ssize_t d = base_.dims;
    std::vector<double> buf;
    for (const auto& c : u) buf.insert(buf.end(), c.data(), c.data() + c.size());
    return owned_array(std::move(buf), {n, d});
  }

  // The logs so far and the summary (the run is ended first if it has not ended: as stop()); with
  // `out`, also the folder a run writes (write_outputs: the same files, no video).
  py::dict result(const std::optional<std::filesystem::path>& out, bool overwrite, bool render) {
    BusyGuard guard(busy_);
    sim_->stop();
    RunMetrics m = sim_->metrics();
    m.robustness = robustness_;
    m.tightening = tightening_;
    m.interrupted = sim_->physics_step() < sim_->scenario().total_steps;
    std::vector<std::string> notes;
    const Scenario& sc = sim_->scenario();
    for (const auto& note : sc.notes) notes.push_back(note);
    for (const auto& o : sc.obstacles)
      for (const auto& w : o.mesh_warnings) notes.push_back("mesh: " + w);
    if (m.interrupted)
      notes.push_back("stopped at t = " + std::to_string(sim_->time_s()) +
                      " s: the logs hold everything up to then");
    for (const auto& e : sim_->events())
      if (e.kind == RunEventKind::notice) notes.push_back(e.detail);
    if (sim_->external_command_ticks() > 0)
      notes.push_back("step API: " + std::to_string(sim_->external_command_ticks()) + " of " +
                      std::to_string(sim_->tick()) +
                      " ticks flown on set_commands, not on the controller's commands");
    Logs logs;
    {
      py::gil_scoped_release release;
      try {
        m.monodromy_spectral_radius = monodromy_report(sc).spectral_radius;
      } catch (const std::exception& e) {
        notes.push_back(std::string("monodromy failed: ") + e.what());
      }
      if (out) notes = write_outputs(*sim_, m, notes, *out, overwrite, render);
      logs = collect(*sim_);
    }
    py::dict d = to_python(std::move(logs));
    d["summary_json"] = summary_json(sc, m, notes);
    d["notes"] = notes;
    d["out_dir"] = out ? py::cast(*out) : py::none();
    d["figure_written"] = out && render && std::filesystem::exists(*out / "figure.png");
    d["video_written"] = false;
    return d;
  }

  double time_s() const { return sim_->time_s(); }
  int64_t tick() const { return sim_->tick(); }
  int64_t physics_step() const { return sim_->physics_step(); }
  bool done() const { return sim_->done(); }
  int64_t external_ticks() const { return sim_->external_command_ticks(); }
  std::string trajectory_hash() const { return sim_->trajectory_hash(); }
  int64_t collisions() const {
    int64_t c = 0;
    for (const auto& e : sim_->events()) c += e.kind == RunEventKind::collision;
    return c;
  }
  int64_t crashes() const {
    int64_t c = 0;
    for (const auto& e : sim_->events()) c += e.kind == RunEventKind::crash;
    return c;
  }
  // events from index `from` on (the Gymnasium wrapper reads each tick's new ones)
  py::list events_since(std::size_t from) const {
    BusyGuard guard(busy_);
    std::vector<std::string> lines;
    const auto& ev = sim_->events();
    for (std::size_t i = from; i < ev.size(); ++i)
      lines.push_back(event_json(sim_->scenario(), ev[i]));
    return events_list(lines);
  }
  std::size_t event_count() const { return sim_->events().size(); }

 private:
  Scenario base_;
  std::unique_ptr<CoSimulation> sim_;
  mutable std::atomic<bool> busy_{false};
  std::vector<std::string> robustness_;
  std::vector<TighteningFigures> tightening_;

  void build(std::optional<uint64_t> seed) {
    Scenario sc = base_;
    if (seed) sc.disturbances.seed = *seed;
    py::gil_scoped_release release;
    auto sim = std::make_unique<CoSimulation>(sc);
    // as run_scenario does, before the first step
    robustness_ = sim->robustness_lines();
    tightening_ = sim->tightening();
    sim->prepare_tick();
    sim_ = std::move(sim);
  }
};

}  // namespace

PYBIND11_MODULE(_skein, m) {
  m.doc() = "Skein's C++ core (cosim/): scenarios, runs and the step API. Use the skein package.";
  m.attr("__version__") = SKEIN_VERSION_STRING;

  static py::exception<std::invalid_argument> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<std::logic_error> ended(m, "SimulationEnded", PyExc_RuntimeError);
  // pybind11's translator type is void(*)(std::exception_ptr): the parameter is by value
  py::register_exception_translator(
      [](std::exception_ptr p) {  // NOLINT(performance-unnecessary-value-param)
        try {
          if (p) std::rethrow_exception(p);
        } catch (const std::invalid_argument& e) {
          input_error(e.what());
        } catch (const std::logic_error& e) {
          // only the step API's own refusals (exactly std::logic_error): out_of_range, length_error
          // and the like are bugs and keep pybind11's translation
          if (typeid(e) != typeid(std::logic_error)) throw;
          ended(e.what());
        }
      });

  py::class_<PyScenario>(m, "_Scenario")
      .def_property_readonly("name", [](const PyScenario& s) { return s.sc->name; })
      .def_property_readonly("description", [](const PyScenario& s) { return s.sc->description; })
      .def_property_readonly("variant", [](const PyScenario& s) { return s.sc->variant; })
      .def_property_readonly("variants", [](const PyScenario& s) { return s.sc->variant_names; })
      .def_property_readonly("overrides", [](const PyScenario& s) { return s.sc->overrides; })
      .def_property_readonly("file", [](const PyScenario& s) { return s.file; })
      .def_property_readonly("dims", [](const PyScenario& s) { return s.sc->dims; })
      .def_property_readonly("altitude_m", [](const PyScenario& s) { return s.sc->altitude_m; })
      .def_property_readonly("seed", [](const PyScenario& s) { return s.sc->disturbances.seed; })
      .def_property_readonly("tick_s", [](const PyScenario& s) { return s.sc->tick_s(); })
      .def_property_readonly("physics_step_s",
                             [](const PyScenario& s) { return s.sc->physics_step_s; })
      .def_property_readonly("steps_per_tick",
                             [](const PyScenario& s) { return s.sc->steps_per_tick; })
      .def_property_readonly("duration_s", [](const PyScenario& s) { return s.sc->duration_s; })
      .def_property_readonly("total_steps", [](const PyScenario& s) { return s.sc->total_steps; })
      .def_property_readonly("vehicles", [](const PyScenario& s) { return s.sc->vehicle_names(); })
      .def_property_readonly(
          "start_positions_m",
          [](const PyScenario& s) {
            std::vector<std::vector<double>> p;
            for (const auto& v : s.sc->vehicles)
              p.push_back({v.position_m.x(), v.position_m.y(), v.position_m.z()});
            return p;
          })
      .def_property_readonly("obstacles",
                             [](const PyScenario& s) {
                               std::vector<std::string> names;
                               for (const auto& o : s.sc->obstacles) names.push_back(o.name);
                               return names;
                             })
      .def_property_readonly("workspace_m",
                             [](const PyScenario& s) {
                               const auto& a = s.sc->workspace_min_m;
                               const auto& b = s.sc->workspace_max_m;
                               return std::make_pair(std::vector<double>{a.x(), a.y(), a.z()},
                                                     std::vector<double>{b.x(), b.y(), b.z()});
                             })
      .def_property_readonly("targets", [](const PyScenario& s) { return targets_of(*s.sc); })
      .def("describe", [](const PyScenario& s) { return describe(*s.sc); })
      .def("check", [](const PyScenario& s) {
        py::gil_scoped_release release;
        return check_scenario(s.file, s.options);
      });

  m.def("_load", &load, py::arg("file"), py::arg("variant"), py::arg("seed"), py::arg("overrides"),
        py::arg("assets_dir"), py::arg("allow_long"));
  m.def("_list_variants", [](const std::filesystem::path& file) { return list_variants(file); });
  m.def("_run", &run, py::arg("scenario"), py::arg("out"), py::arg("overwrite"), py::arg("render"),
        py::arg("video"), py::arg("quiet"), py::arg("threads"));

  py::class_<PySimulation>(m, "_Simulation")
      .def(py::init<const PyScenario&, int>(), py::arg("scenario"), py::arg("threads"))
      .def("reset", &PySimulation::reset, py::arg("seed"))
      .def("step", &PySimulation::step)
      .def("stop", &PySimulation::stop)
      .def("state", &PySimulation::state)
      .def("clearances", &PySimulation::clearances)
      .def("set_commands", &PySimulation::set_commands, py::arg("commands"))
      .def("mpc_commands", &PySimulation::mpc_commands)
      .def("result", &PySimulation::result, py::arg("out"), py::arg("overwrite"), py::arg("render"))
      .def("events_since", &PySimulation::events_since, py::arg("start"))
      .def_property_readonly("event_count", &PySimulation::event_count)
      .def_property_readonly("time_s", &PySimulation::time_s)
      .def_property_readonly("tick", &PySimulation::tick)
      .def_property_readonly("physics_step", &PySimulation::physics_step)
      .def_property_readonly("done", &PySimulation::done)
      .def_property_readonly("external_ticks", &PySimulation::external_ticks)
      .def_property_readonly("collisions", &PySimulation::collisions)
      .def_property_readonly("crashes", &PySimulation::crashes)
      .def_property_readonly("trajectory_hash", &PySimulation::trajectory_hash);
}
