// Scenario loading: YAML tree → (variant, --set overrides) → one validation pass → Scenario.
// Every error names the origin (file, variant or --set), the field path and the value. The loader's
// sections are in rooms by subject (scenario_loader.h); this file has the entry, timing,
// disturbances, success criteria and outputs.
#include "cosim/scenario.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>

#include "controller/errors.h"
#include "core/input_error.h"
#include "cosim/scenario_loader.h"
#include "cosim/yaml_reader.h"

namespace skein::cosim {

const std::vector<geometry::MeshPiece>* MeshCache::find(const Key& key) const {
  const auto it = entries_.find(key);
  return it == entries_.end() ? nullptr : &it->second;
}

void MeshCache::insert(const Key& key, std::vector<geometry::MeshPiece> pieces) {
  entries_[key] = std::move(pieces);
}

Eigen::Matrix3d ObstacleConfig::rotation() const {
  return (Eigen::AngleAxisd(rpy_rad(2), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy_rad(1), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy_rad(0), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

std::vector<Eigen::Vector3d> ObstacleConfig::to_world(
    const std::vector<Eigen::Vector3d>& p_B_m) const {
  const Eigen::Matrix3d R = rotation();
  std::vector<Eigen::Vector3d> out;
  out.reserve(p_B_m.size());
  for (const auto& p : p_B_m) out.push_back(position_m + R * scale.cwiseProduct(p));
  return out;
}

using detail::Reader;

const char* to_string(ObstacleMode mode) { return mode == ObstacleMode::solid ? "solid" : "ghost"; }

int Scenario::vehicle_index(const std::string& name) const {
  for (std::size_t i = 0; i < vehicles.size(); ++i)
    if (vehicles[i].name == name) return static_cast<int>(i);
  return -1;
}

std::vector<std::string> Scenario::vehicle_names() const {
  std::vector<std::string> out;
  for (const auto& v : vehicles) out.push_back(v.name);
  return out;
}

double Scenario::planar_band_half_height_m() const {
  double h = 0.0;
  for (const auto& v : vehicles) h = std::max(h, v.controller.radius_m);
  return h;
}

controller::ObstacleSpec Scenario::controller_obstacle(std::size_t i) const {
  const ObstacleConfig& o = obstacles.at(i);
  if (!o.polytope_W) throw std::logic_error("obstacle '" + o.name + "': mesh not loaded");
  return controller::obstacle_from_polytope(
      o.name, *o.polytope_W, dims, o.known_in_advance, altitude_m, planar_band_half_height_m(),
      controller.bevel_faces || o.bevel_faces, controller.obstacle_max_faces);
}

std::vector<controller::VehicleSpec> Scenario::controller_vehicles() const {
  std::vector<controller::VehicleSpec> out;
  for (const auto& v : vehicles) out.push_back(v.controller);
  return out;
}

namespace detail {

void Loader::read_physics(Reader& root) {
  if (root.has("physics")) {
    Reader p = root.child("physics");
    p.require_map();
    sc.physics_step_s = p.get_double("step_s", sc.physics_step_s, detail::in_range(1e-5, 0.05));
    if (p.has("obstacles")) {
      const std::string m = p.child("obstacles").as_choice({"solid", "ghost"});
      sc.obstacle_mode = m == "solid" ? ObstacleMode::solid : ObstacleMode::ghost;
    }
    if (p.has("aero")) read_aero(p.child("aero"));
    p.finish();
  }
}

// `physics.aero` (docs/sim.md "Aerodynamic interaction"): each block switches its effect on
// (`enabled` defaults to true once the block is written) and may set the model's parameters;
// `model` names the model (one each today), so a file says which one it relies on.
void Loader::read_aero(Reader a) {
  a.require_map();
  auto& aero = sc.aero;
  if (a.has("downwash")) {
    Reader d = a.child("downwash");
    d.require_map();
    auto& dw = aero.downwash;
    dw.enabled = d.get_bool("enabled", true);
    if (d.has("model")) d.child("model").as_choice({"gym_pybullet_drones"});
    dw.coeff_1_N = d.get_double("coeff_1_N", dw.coeff_1_N, detail::in_range(0.0, 1e6));
    dw.coeff_2 = d.get_double("coeff_2", dw.coeff_2, detail::in_range(-100.0, 100.0));
    dw.coeff_3_m = d.get_double("coeff_3_m", dw.coeff_3_m, detail::in_range(-100.0, 100.0));
    dw.min_vertical_m =
        d.get_double("min_vertical_m", dw.min_vertical_m, detail::in_range(1e-3, 100.0));
    dw.max_horizontal_m =
        d.get_double("max_horizontal_m", dw.max_horizontal_m, detail::in_range(1e-3, 1e4));
    d.finish();
  }
  if (a.has("ground_effect")) {
    Reader g = a.child("ground_effect");
    g.require_map();
    auto& ge = aero.ground_effect;
    ge.enabled = g.get_bool("enabled", true);
    if (g.has("model")) g.child("model").as_choice({"cheeseman_bennett"});
    ge.min_height_over_radius = g.get_double(
        "min_height_over_radius", ge.min_height_over_radius, [](double v) -> std::string {
          if (!(v > 0.25))
            return "must be > 0.25 (the Cheeseman-Bennett factor diverges at z = R/4)";
          if (v > 100.0) return "must be at most 100";
          return "";
        });
    ge.ground_z_m = kGroundZ_m;
    g.finish();
  }
  a.finish();
}

// `disturbances.wind.turbulence`: Dryden gusts (sim/aero.h) with either explicit intensities and
// scale lengths or MIL-F-8785C's low-altitude ones from the wind at 20 ft and a height.
void Loader::read_turbulence(Reader t) {
  t.require_map();
  auto& w = sc.disturbances.wind;
  auto& tp = w.turbulence;
  tp.enabled = t.get_bool("enabled", true);
  t.child("model").as_choice({"dryden"});
  tp.mean_wind_mps = t.req_double("mean_wind_mps", [](double v) -> std::string {
    if (!(v > 0))
      return "must be > 0 (the mean wind carries the frozen turbulence past the vehicle)";
    if (v > 50.0) return "must be at most 50 m/s";
    return "";
  });
  tp.direction_rad = t.get_double("direction_rad", 0.0, detail::in_range(-10.0, 10.0));
  const bool explicit_ = t.has("sigma_mps") || t.has("scale_length_m");
  const bool low_alt = t.has("wind_at_6m_mps") || t.has("altitude_m");
  if (explicit_ && low_alt)
    t.child(t.has("wind_at_6m_mps") ? "wind_at_6m_mps" : "altitude_m")
        .fail("give either sigma_mps and scale_length_m, or wind_at_6m_mps and altitude_m");
  if (!explicit_ && !low_alt)
    t.fail_plain("needs sigma_mps and scale_length_m, or wind_at_6m_mps and altitude_m");
  if (explicit_) {
    auto read3 = [&](const std::string& key, double lo, double hi, bool open_lo) {
      Reader r = t.child(key);
      Eigen::VectorXd v = r.as_vector(3);
      for (int a = 0; a < 3; ++a) {
        const bool ok = (open_lo ? v(a) > lo : v(a) >= lo) && v(a) <= hi;
        if (!ok)
          r.fail(std::string("component ") + "uvw"[a] + " must be in " + (open_lo ? "(" : "[") +
                 fmt(lo) + ", " + fmt(hi) + "]");
      }
      return Eigen::Vector3d(v(0), v(1), v(2));
    };
    tp.sigma_mps = read3("sigma_mps", 0.0, 20.0, false);
    tp.scale_length_m = read3("scale_length_m", 0.01, 1e4, false);
    sc.disturbances.turbulence_source.clear();
  } else {
    const double w20 = t.req_double("wind_at_6m_mps", detail::in_range(0.0, 50.0));
    const double h = t.req_double("altitude_m", [](double v) -> std::string {
      if (!(v > 0) || v > 304.8)
        return "must be in (0, 304.8] m (MIL-F-8785C's low-altitude model: below 1000 ft)";
      return "";
    });
    const sim::TurbulenceParams la = sim::dryden_low_altitude(w20, h);
    tp.sigma_mps = la.sigma_mps;
    tp.scale_length_m = la.scale_length_m;
    sc.disturbances.turbulence_source =
        "MIL-F-8785C low altitude, W20 " + fmt(w20) + " m/s at h " + fmt(h) + " m";
  }
  // what the vehicles must hold against: the drag of the mean wind plus three sigma of gust
  const double air_mps = tp.mean_wind_mps + 3.0 * tp.sigma_mps.maxCoeff();
  for (const auto& v : sc.vehicles) {
    const auto& Q = v.quadrotor;
    const double margin_N =
        4.0 * Q.thrust_coeff_N_per_radps2 * Q.rotor_speed_max_radps * Q.rotor_speed_max_radps -
        Q.mass_kg * 9.81;
    const double drag_N = Q.linear_drag_B_Nspmps.maxCoeff() * air_mps;
    if (drag_N > margin_N)
      t.child("mean_wind_mps")
          .fail("with 3 sigma of gust (" + fmt(air_mps) + " m/s) drags vehicle '" + v.name +
                "' with " + fmt(drag_N) + " N, more than its thrust margin " + fmt(margin_N) +
                " N over its weight");
  }
  t.finish();
}

void Loader::read_timing(Reader& root) {
  auto spt = whole_multiple(sc.controller.tick_s, sc.physics_step_s);
  if (!spt || *spt < 1) {
    detail::fail(origin, "controller.tick_s",
                 "must be a whole multiple of physics.step_s (" + fmt(sc.physics_step_s) +
                     " s), got " + fmt(sc.controller.tick_s));
  }
  sc.steps_per_tick = *spt;
  Reader d = root.child("duration_s");
  sc.duration_s = d.as_double();
  if (!(sc.duration_s > 0)) d.fail("must be > 0");
  // bounded before any integer conversion (1e20 s once overflowed the step count)
  const double max_s = allow_long ? kMaxDurationLongS : kMaxDurationS;
  if (sc.duration_s > max_s)
    d.fail(allow_long ? "must be at most " + fmt(kMaxDurationLongS) + " s"
                      : "must be at most " + fmt(kMaxDurationS) +
                            " s without --allow-long (which prints the estimated cost first)");
  auto steps = whole_multiple(sc.duration_s, sc.physics_step_s);
  if (!steps)
    d.fail("must be a whole multiple of physics.step_s (" + fmt(sc.physics_step_s) + " s)");
  sc.total_steps = *steps;
}

int64_t Loader::tick_of(const Reader& r, double t) const {
  if (t < 0) r.fail("must be >= 0");
  if (t > sc.duration_s)
    r.fail("is after the end of the run (duration_s = " + fmt(sc.duration_s) + ")");
  auto k = whole_multiple(t, sc.controller.tick_s);
  if (!k)
    r.fail("must be a whole multiple of controller.tick_s (" + fmt(sc.controller.tick_s) + " s)");
  return *k;
}

void Loader::read_disturbances(Reader& root, const LoadOptions& opt) {
  auto& d = sc.disturbances;
  if (root.has("disturbances")) {
    Reader r = root.child("disturbances");
    r.require_map();
    if (r.has("seed")) {
      Reader s = r.child("seed");
      int64_t v = s.as_int();
      if (v < 0) s.fail("must be >= 0");
      d.seed = static_cast<uint64_t>(v);
    }
    if (r.has("kicks")) {
      Reader k = r.child("kicks");
      k.require_map();
      d.kicks.enabled = k.get_bool("enabled", true);
      d.kicks.bound_m = k.req_double("bound_m", detail::non_negative());
      const double span = (sc.workspace_max_m - sc.workspace_min_m).head(sc.dims).minCoeff();
      if (d.kicks.bound_m > 0.25 * span)
        k.child("bound_m").fail("is more than a quarter of the workspace's smallest extent (" +
                                fmt(span) + " m)");
      if (k.has("axes")) {
        Reader a = k.child("axes");
        std::vector<std::string> names = a.as_strings();
        for (std::size_t i = 0; i < names.size(); ++i) {
          Reader ai = a.is_sequence() ? a.at(i) : a;
          std::string n = ai.as_choice(sc.dims == 3 ? std::vector<std::string>{"x", "y", "z"}
                                                    : std::vector<std::string>{"x", "y"});
          int ax = n == "x" ? 0 : n == "y" ? 1 : 2;
          if (std::find(d.kicks.axes.begin(), d.kicks.axes.end(), ax) != d.kicks.axes.end())
            ai.fail("axis listed twice");
          d.kicks.axes.push_back(ax);
        }
      } else {
        d.kicks.axes = {0, 1};
      }
      if (k.has("every_ticks") && k.has("every_s"))
        k.child("every_s").fail("give either every_ticks or every_s, not both");
      if (k.has("every_s")) {
        Reader e = k.child("every_s");
        double s = e.as_double();
        if (!(s > 0)) e.fail("must be > 0");
        d.kicks.every_ticks = tick_of(e, s);
        if (d.kicks.every_ticks < 1) e.fail("must be at least one tick");
      } else {
        d.kicks.every_ticks =
            k.get_int("every_ticks", d.kicks.every_ticks, detail::int_at_least(1));
      }
      if (k.has("start_s")) {
        Reader e = k.child("start_s");
        d.kicks.start_tick = tick_of(e, e.as_double());
      }
      if (k.has("vehicles")) {
        Reader vr = k.child("vehicles");
        d.kicks.vehicles = vr.as_strings();
        for (std::size_t i = 0; i < d.kicks.vehicles.size(); ++i)
          vehicle_or_fail(vr.is_sequence() ? vr.at(i) : vr, d.kicks.vehicles[i]);
      }
      k.finish();
    }
    if (r.has("wind")) {
      Reader w = r.child("wind");
      w.require_map();
      d.wind.max_force_N = w.get_double("max_force_N", 0.0, detail::non_negative());
      for (const auto& v : sc.vehicles) {
        const auto& Q = v.quadrotor;
        const double margin_N =
            4.0 * Q.thrust_coeff_N_per_radps2 * Q.rotor_speed_max_radps * Q.rotor_speed_max_radps -
            Q.mass_kg * 9.81;
        if (d.wind.max_force_N * std::sqrt(3.0) > margin_N)
          w.child("max_force_N")
              .fail("is more than vehicle '" + v.name + "' can hold against (thrust margin " +
                    fmt(margin_N) + " N over its weight)");
      }
      d.wind.correlation_time_s = w.get_double("correlation_time_s", 1.0, detail::positive());
      if (w.has("turbulence")) read_turbulence(w.child("turbulence"));
      w.finish();
    }
    r.finish();
  }
  if (opt.seed) d.seed = *opt.seed;
}

void Loader::read_success(Reader& root) {
  if (!root.has("success")) return;
  Reader r = root.child("success");
  r.require_map();
  if (r.has("targets")) {
    Reader ts = r.child("targets");
    ts.require_sequence();
    for (std::size_t i = 0; i < ts.size(); ++i) {
      Reader t = ts.at(i);
      t.require_map();
      TargetCriterion c;
      Reader vr = t.child("vehicle");
      c.vehicle = vr.as_string();
      vehicle_or_fail(vr, c.vehicle);
      Reader pr = t.child("position_m");
      c.position_m = read_point(pr);
      check_in_workspace(pr, c.position_m, "target");
      c.tolerance_m = t.get_double("tolerance_m", c.tolerance_m, detail::positive());
      Reader dr = t.child("deadline_s");
      c.deadline_s = dr.as_double();
      if (!(c.deadline_s > 0 && c.deadline_s <= sc.duration_s))
        dr.fail("must be in (0, duration_s = " + fmt(sc.duration_s) + "]");
      t.finish();
      sc.success.targets.push_back(c);
    }
  }
  sc.success.expect_collisions = r.get_bool("expect_collisions", false);
  sc.success.expect_crashes = r.get_bool("expect_crashes", false);
  sc.success.expect_infeasible = r.get_bool("expect_infeasible", false);
  sc.success.expect_targets_reached = r.get_bool("expect_targets_reached", true);
  r.finish();
}

void Loader::read_outputs(Reader& root) {
  if (!root.has("outputs")) return;
  Reader r = root.child("outputs");
  r.require_map();
  auto& o = sc.outputs;
  o.video = r.get_bool("video", o.video);
  o.fps = static_cast<int>(r.get_int("fps", o.fps, detail::int_in_range(1, 240)));
  if (r.has("resolution")) {
    Reader res = r.child("resolution");
    std::vector<double> wh = res.as_doubles(2, 2);
    for (double x : wh)
      if (x != std::floor(x) || x < 16 || x > 4096 || static_cast<int64_t>(x) % 2 != 0)
        res.fail("must be [width, height], even integers in [16, 4096]");
    o.width_px = static_cast<int>(wh[0]);
    o.height_px = static_cast<int>(wh[1]);
  }
  if (r.has("camera")) {
    std::string c = r.child("camera").as_choice({"top", "perspective"});
    o.camera = c == "top" ? CameraKind::top : CameraKind::perspective;
  }
  o.trajectory_every_steps = static_cast<int>(r.get_int(
      "trajectory_every_steps", o.trajectory_every_steps, detail::int_in_range(1, 100000)));
  o.trail_s = r.get_double("trail_s", o.trail_s, detail::non_negative());
  if (r.has("snapshots_s")) {
    Reader t = r.child("snapshots_s");
    std::vector<double> v = t.as_doubles(0, 20);
    for (double x : v)
      if (!(x >= 0.0 && x <= sc.duration_s)) t.fail("every time must be in [0, duration_s]");
    std::sort(v.begin(), v.end());
    o.snapshots_s = v;
  }
  if (r.has("time_marks_s"))
    o.time_marks_s = r.get_double("time_marks_s", 0.0, detail::non_negative());
  r.finish();
}

void Loader::parse(const YAML::Node& doc, const LoadOptions& opt) {
  Reader root(doc, origin, "");
  if (!doc.IsMap()) detail::fail(origin, "", "the file must be a YAML mapping at the top level");
  sc.name = root.get_string("name", file.stem().string());
  sc.description = root.get_string("description", "");
  sc.dims = static_cast<int>(root.get_int("dims", 2, [](int64_t d) {
    return (d == 2 || d == 3) ? std::string() : std::string("must be 2 (planar) or 3");
  }));
  sc.altitude_m = root.get_double("altitude_m", 1.0);
  if (root.has("workspace")) {
    Reader w = root.child("workspace");
    w.require_map();
    Reader lo = w.child("min_m"), hi = w.child("max_m");
    Eigen::VectorXd l = lo.as_vector(3), h = hi.as_vector(3);
    for (int a = 0; a < 3; ++a)
      if (!(l(a) < h(a))) hi.fail("must be above workspace.min_m on every axis");
    sc.workspace_min_m = l;
    sc.workspace_max_m = h;
    w.finish();
  }
  if (sc.dims == 2 &&
      !(sc.altitude_m > sc.workspace_min_m.z() && sc.altitude_m < sc.workspace_max_m.z()))
    root.child("altitude_m").fail("must be inside the workspace's z range");
  read_physics(root);
  read_vehicles(root);
  read_controller(root);
  check_accel_clamp(root);
  read_timing(root);
  read_obstacles(root);
  read_groups(root);
  read_timeline(root);
  read_disturbances(root, opt);
  read_faults(root);
  read_success(root);
  read_outputs(root);
  root.has("variants");  // handled before parsing
  root.finish();
  // what the controller would refuse at run time, refused here (skein check == skein run)
  try {
    controller::validate(sc.controller, sc.controller_vehicles());
  } catch (const controller::InvalidSetting& e) {
    // a setting of the table names its key in the file: "config.d_com_m" is controller.d_com_m
    std::set<std::string> paths;
    controller::visit_settings(sc.controller, [&](const char* path, const auto&, const auto&) {
      paths.insert(std::string("config.") + path);
    });
    if (paths.count(e.field()))
      detail::fail(origin, "controller." + e.field().substr(7), e.why() + ", got " + e.value());
    detail::fail(origin, "controller",
                 std::string("the controller refuses the scenario: ") + e.what());
  } catch (const std::invalid_argument& e) {
    detail::fail(origin, "controller",
                 std::string("the controller refuses the scenario: ") + e.what());
  }
}

}  // namespace detail

namespace {

using detail::Loader;

std::filesystem::path default_assets_dir() {
  if (const char* e = std::getenv("SKEIN_ASSETS_DIR"); e && *e) return e;
#ifdef SKEIN_SOURCE_DIR
  return std::filesystem::path(SKEIN_SOURCE_DIR) / "assets";
#else
  return "assets";
#endif
}

// A scenario is a page of text: a file beyond this is refused before it is parsed (a 10 MB list
// took 48 s and 4 GB to refuse after parsing).
constexpr std::uintmax_t kMaxScenarioBytes = 1u << 20;

YAML::Node read_yaml(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::error_code ec;
  const auto st = std::filesystem::status(file, ec);
  if (ec || !std::filesystem::exists(st)) throw skein::InputError(name + ": file not found");
  if (!std::filesystem::is_regular_file(st))
    throw skein::InputError(name + ": not a regular file (a scenario is one YAML file)");
  const auto bytes = std::filesystem::file_size(file, ec);
  if (ec) throw skein::InputError(name + ": cannot read its size: " + ec.message());
  if (bytes > kMaxScenarioBytes)
    throw skein::InputError(name + ": " + std::to_string(bytes) +
                            " bytes; a scenario file may have at most " +
                            std::to_string(kMaxScenarioBytes) + " bytes");
  YAML::Node doc;
  try {
    doc = YAML::LoadFile(name);
  } catch (const YAML::Exception& e) {
    throw skein::InputError(name + ": not valid YAML: " + e.what());
  }
  detail::check_no_duplicate_keys(doc, name, "");
  return doc;
}

Scenario parse_checked(const YAML::Node& doc, const std::string& origin,
                       const std::filesystem::path& file, const LoadOptions& opt) {
  Loader l;
  l.origin = origin;
  l.file = file;
  l.assets_dir = opt.assets_dir.empty() ? default_assets_dir() : opt.assets_dir;
  l.check_meshes = opt.check_meshes;
  l.stop = opt.stop;
  l.mesh_cache = opt.mesh_cache;
  l.allow_long = opt.allow_long;
  l.sc.file = file;
  l.sc.assets_dir = l.assets_dir;
  try {
    l.parse(doc, opt);
  } catch (const YAML::Exception& e) {
    throw skein::InputError(origin + ": " + e.what());
  }
  return std::move(l.sc);
}

}  // namespace

std::vector<std::string> list_variants(const std::filesystem::path& file) {
  YAML::Node doc = read_yaml(file);
  std::vector<std::string> out;
  if (doc.IsMap() && doc["variants"].IsDefined() && doc["variants"].IsMap())
    for (auto it = doc["variants"].begin(); it != doc["variants"].end(); ++it)
      out.push_back(it->first.Scalar());
  return out;
}

Scenario load_scenario(const std::filesystem::path& file, const LoadOptions& options) {
  const std::string name = file.string();
  // the base, every variant and the overrides are each parsed with their meshes (below): one
  // cache makes that one read of each mesh file per piece options (a 1 M-face file takes 11 s)
  LoadOptions opt = options;
  if (opt.check_meshes && !opt.mesh_cache) opt.mesh_cache = std::make_shared<MeshCache>();
  YAML::Node doc = read_yaml(file);
  if (!doc.IsMap())
    throw skein::InputError(name + ": the file must be a YAML mapping at the top level");

  // variants: a mapping name → overrides (keys may be dotted paths)
  YAML::Node variants = doc["variants"];
  std::vector<std::string> names;
  if (variants.IsDefined() && !variants.IsNull()) {
    if (!variants.IsMap())
      detail::fail_value(name, "variants", "must be a mapping (variant name: overrides)", variants);
    for (auto it = variants.begin(); it != variants.end(); ++it) {
      if (!it->second.IsMap())
        detail::fail_value(name, "variants." + it->first.Scalar(), "must be a mapping of overrides",
                           it->second);
      names.push_back(it->first.Scalar());
    }
  }
  YAML::Node base = YAML::Clone(doc);
  base.remove("variants");

  // 1. the base alone (errors are the file's)
  Scenario sc = parse_checked(YAML::Clone(base), name, file, opt);

  // 2. every variant (so that `check` validates them all), errors name the variant
  YAML::Node chosen = YAML::Clone(base);
  std::string chosen_origin = name;
  for (const auto& v : names) {
    YAML::Node merged = YAML::Clone(base);
    const std::string origin = name + " (variant " + v + ")";
    YAML::Node ov = variants[v];
    for (auto it = ov.begin(); it != ov.end(); ++it)
      detail::apply_override(merged, it->first.Scalar(), it->second, origin);
    Scenario vs = parse_checked(YAML::Clone(merged), origin, file, opt);
    if (v == opt.variant) {
      chosen.reset(merged);  // rebind: operator= would overwrite `base`
      chosen_origin = origin;
      sc = std::move(vs);
    }
  }
  if (!opt.variant.empty() && std::find(names.begin(), names.end(), opt.variant) == names.end()) {
    std::string list;
    for (const auto& v : names) list += (list.empty() ? "" : ", ") + v;
    throw skein::InputError(
        name + ": --variant " + opt.variant + ": no such variant (" +
        (names.empty() ? std::string("the file defines none") : "defined: " + list) + ")");
  }

  // 3. --set overrides, all applied before one validation (an intermediate state may be invalid:
  //    a new mesh with its new position); a syntax error names its own override, a validation
  //    error names the field path and every override in force
  std::string set_origin;
  for (const auto& o : opt.overrides) {
    auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      throw skein::InputError(name + ": --set " + o + ": expected key.path=value");
    const std::string key = o.substr(0, eq), text = o.substr(eq + 1);
    const std::string origin = name + " (--set " + o + ")";
    YAML::Node value;
    try {
      value = YAML::Load(text.empty() ? "\"\"" : text);
    } catch (const YAML::Exception& e) {
      throw skein::InputError(origin + ": the value is not valid YAML: " + e.what());
    }
    if (key == "variants" || key.rfind("variants.", 0) == 0)
      throw skein::InputError(origin + ": variants cannot be set; use --variant");
    detail::apply_override(chosen, key, value, origin);
    set_origin += (set_origin.empty() ? "" : ", ") + std::string("--set ") + o;
  }
  if (!opt.overrides.empty())
    sc = parse_checked(YAML::Clone(chosen), name + " (" + set_origin + ")", file, opt);
  sc.variant = opt.variant;
  sc.variant_names = names;
  sc.overrides = opt.overrides;
  const auto& dist = sc.disturbances;
  bool seeded = (dist.kicks.enabled && dist.kicks.bound_m > 0) || dist.wind.max_force_N > 0 ||
                dist.wind.turbulence.enabled;
  for (const auto& f : sc.faults)  // the faults that draw from the seed
    seeded = seeded || f.kind == FaultKind::measurement_noise ||
             (f.kind == FaultKind::radio_loss && f.probability > 0 && f.probability < 1) ||
             (f.kind == FaultKind::rotor && f.probability > 0 && f.probability < 1);
  if (opt.seed && !seeded)
    sc.notes.push_back("--seed " + std::to_string(*opt.seed) +
                       " has no effect: the scenario has no disturbances (kicks, wind or "
                       "turbulence), so every seed flies the "
                       "same trajectory");
  return sc;
}

}  // namespace skein::cosim
