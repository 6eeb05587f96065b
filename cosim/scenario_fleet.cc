// The fleet's sections of a scenario: vehicles (preset, quadrotor, autopilot, model) and obstacles
// (mesh, pose, hull, planar footprint). Part of the loader (scenario_loader.h).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <string>

#include "cosim/scenario_loader.h"
#include "geometry/decompose.h"
#include "geometry/mesh.h"
#include "sim/quadrotor.h"

namespace skein::cosim::detail {

// --- helpers -------------------------------------------------------------------------
namespace {
// The concavity threshold in the file's units: a distance in the mesh frame grows by at most the
// largest scale factor once placed, so this keeps the placed pockets within concavity_m
double mesh_concavity(const ObstacleConfig& o) {
  return o.concavity_m / o.scale.cwiseAbs().maxCoeff();
}
}  // namespace

Eigen::VectorXd Loader::read_point(const Reader& r) const {
  return r.as_vector(static_cast<std::size_t>(sc.dims));
}

void Loader::check_in_workspace(const Reader& r, const Eigen::VectorXd& p,
                                const std::string& what) const {
  for (int a = 0; a < sc.dims; ++a) {
    if (p(a) < sc.workspace_min_m(a) || p(a) > sc.workspace_max_m(a))
      r.fail(what + " is outside the workspace [" + fmt_vec(sc.workspace_min_m.head(sc.dims)) +
             ", " + fmt_vec(sc.workspace_max_m.head(sc.dims)) + "]");
  }
}

int Loader::vehicle_or_fail(const Reader& r, const std::string& name) const {
  int i = sc.vehicle_index(name);
  if (i < 0) {
    std::string list;
    for (const auto& v : sc.vehicles) list += (list.empty() ? "" : ", ") + v.name;
    r.fail("names no vehicle (vehicles: " + list + ")");
  }
  return i;
}

// --- sections ------------------------------------------------------------------------
void Loader::read_vehicle_fields(Reader& r, VehicleConfig& v, bool is_default,
                                 const RobotStart* robot) {
  if (!is_default) {
    v.name = r.child("name").as_string();
    if (robot != nullptr) {
      if (r.has("position_m"))
        r.child("position_m")
            .fail("vehicles_from gives this vehicle's start (robot '" + robot->name +
                  "'): give one or the other");
      const Eigen::Vector3d& q = robot->position_m;
      // a planar scenario flies at altitude_m: a robot elsewhere is a mismatch, not a rounding
      if (sc.dims == 2 && std::abs(q.z() - sc.altitude_m) > 1e-6)
        robot->at.fail("robot '" + robot->name + "' (vehicle '" + v.name + "') starts at z = " +
                       fmt(q.z()) + " m (initial_position + takeoff_height_m), the planar " +
                       "scenario flies at altitude_m = " + fmt(sc.altitude_m));
      v.position_m = Eigen::Vector3d(q.x(), q.y(), sc.dims == 3 ? q.z() : sc.altitude_m);
      check_in_workspace(robot->at, q.head(sc.dims),
                         "robot '" + robot->name + "' (vehicle '" + v.name + "') start position");
      v.robot = robot->name;
    } else {
      Reader p = r.child("position_m");
      Eigen::VectorXd pos = read_point(p);
      v.position_m = Eigen::Vector3d(pos(0), pos(1), sc.dims == 3 ? pos(2) : sc.altitude_m);
      check_in_workspace(p, pos, "start position");
    }
    v.yaw_rad = r.get_double("yaw_rad", 0.0);
  }
  if (r.has("preset")) {
    Reader pr = r.child("preset");
    std::vector<std::string> names = sim::quadrotor_preset_names();
    v.preset = pr.as_choice(names);
    v.quadrotor = sim::quadrotor_preset(v.preset);
  }
  if (r.has("quadrotor")) {
    Reader q = r.child("quadrotor");
    q.require_map();
    auto& Q = v.quadrotor;
    Q.mass_kg = q.get_double("mass_kg", Q.mass_kg, detail::positive());
    Q.arm_length_m = q.get_double("arm_length_m", Q.arm_length_m, detail::positive());
    Q.rotor_radius_m = q.get_double("rotor_radius_m", Q.rotor_radius_m, detail::positive());
    Q.thrust_coeff_N_per_radps2 =
        q.get_double("thrust_coeff_N_per_radps2", Q.thrust_coeff_N_per_radps2, detail::positive());
    Q.drag_torque_coeff_Nm_per_radps2 = q.get_double(
        "drag_torque_coeff_Nm_per_radps2", Q.drag_torque_coeff_Nm_per_radps2, detail::positive());
    Q.motor_time_constant_s =
        q.get_double("motor_time_constant_s", Q.motor_time_constant_s, detail::positive());
    Q.rotor_speed_min_radps =
        q.get_double("rotor_speed_min_radps", Q.rotor_speed_min_radps, detail::non_negative());
    Q.rotor_speed_max_radps =
        q.get_double("rotor_speed_max_radps", Q.rotor_speed_max_radps, detail::positive());
    if (q.has("inertia_diag_B_kgm2")) {
      Eigen::VectorXd d = q.child("inertia_diag_B_kgm2").as_vector(3);
      Q.inertia_B_kgm2 = d.asDiagonal();
    }
    if (q.has("linear_drag_B_Nspmps"))
      Q.linear_drag_B_Nspmps = q.child("linear_drag_B_Nspmps").as_vector(3);
    q.finish();
    try {
      sim::validate(Q);
    } catch (const std::invalid_argument& e) {
      q.fail_plain(e.what());
    }
    // a vehicle that cannot lift itself cannot fly the scenario (a 1e9 kg mass once passed check)
    const double max_thrust_N =
        4.0 * Q.thrust_coeff_N_per_radps2 * Q.rotor_speed_max_radps * Q.rotor_speed_max_radps;
    const double weight_N = Q.mass_kg * 9.81;
    if (!(max_thrust_N > 1.2 * weight_N))
      q.fail_plain("the rotors lift at most " + fmt(max_thrust_N) + " N, the weight is " +
                   fmt(weight_N) + " N (mass_kg = " + fmt(Q.mass_kg) +
                   "): thrust-to-weight must exceed 1.2");
  }
  if (r.has("autopilot")) {
    Reader a = r.child("autopilot");
    a.require_map();
    auto& A = v.autopilot;
    auto vec3 = [&](const std::string& key, Eigen::Vector3d& out) {
      if (!a.has(key)) return;
      Reader k = a.child(key);
      if (k.is_scalar()) {
        double x = k.as_double();
        if (!(x > 0)) k.fail("must be > 0");
        out = Eigen::Vector3d::Constant(x);
      } else {
        out = k.as_vector(3);
        if ((out.array() <= 0).any()) k.fail("every entry must be > 0");
      }
    };
    vec3("k_p_per_s2", A.k_p_per_s2);
    vec3("k_d_per_s", A.k_d_per_s);
    vec3("k_R_per_s2", A.k_R_per_s2);
    vec3("k_omega_per_s", A.k_omega_per_s);
    A.max_accel_mps2 = a.get_double("max_accel_mps2", A.max_accel_mps2, detail::positive());
    A.max_tilt_rad = a.get_double("max_tilt_rad", A.max_tilt_rad, [](double x) {
      return (x > 0 && x < M_PI / 2) ? std::string() : std::string("must be in (0, pi/2)");
    });
    A.compensate_drag = a.get_bool("compensate_drag", A.compensate_drag);
    a.finish();
    v.controller.model.kp_per_s2 = A.k_p_per_s2(0);
    v.controller.model.kd_per_s = A.k_d_per_s(0);
  }
  if (r.has("radius_m")) v.radius_m = r.get_double("radius_m", 0.0, detail::positive());
  v.margin_m = r.get_double("margin_m", v.margin_m, detail::non_negative());
  v.controller.detection_range_m =
      r.get_double("detection_range_m", v.controller.detection_range_m, detail::positive());
  if (r.has("model")) {
    Reader m = r.child("model");
    m.require_map();
    v.controller.model.kp_per_s2 =
        m.get_double("kp_per_s2", v.controller.model.kp_per_s2, detail::positive());
    v.controller.model.kd_per_s =
        m.get_double("kd_per_s", v.controller.model.kd_per_s, detail::non_negative());
    // the lag state (robust_design.md §9.2): at most a second, a lag longer than the update gap
    // is a typo of milliseconds
    v.controller.model.lag_s = m.get_double("lag_s", v.controller.model.lag_s, [](double x) {
      return (x >= 0.0 && x <= 1.0) ? std::string() : std::string("must be in [0, 1] s");
    });
    m.finish();
  }
  r.finish();
}

void Loader::read_vehicles(Reader& root) {
  VehicleConfig def;
  def.quadrotor = sim::quadrotor_preset(def.preset);
  if (root.has("vehicle_defaults")) {
    Reader d = root.child("vehicle_defaults");
    d.require_map();
    read_vehicle_fields(d, def, true);
  }
  std::vector<RobotStart> robots;
  if (root.has("vehicles_from")) robots = read_vehicles_from(root);
  Reader vs = root.child("vehicles");
  vs.require_sequence();
  if (vs.size() == 0) vs.fail("must list at least one vehicle");
  // vehicles_from: the enabled robots in the file's order, one per vehicle in the list's order
  if (!robots.empty() && robots.size() != vs.size()) {
    std::string list;
    for (const auto& rb : robots) list += (list.empty() ? "" : ", ") + rb.name;
    root.child("vehicles_from")
        .fail_plain(sc.vehicles_from.string() + " has " + std::to_string(robots.size()) +
                    " enabled robot(s) (" + list + "), the scenario lists " +
                    std::to_string(vs.size()) +
                    " vehicles: they are matched in order, one enabled robot per vehicle");
  }
  // where a start's error points: the vehicle's position_m, or its robot's initial_position
  auto start_of = [&](std::size_t i) {
    return robots.empty() ? vs.at(i).child("position_m") : robots[i].at;
  };
  const std::size_t max_vehicles = allow_long ? kMaxVehiclesLong : kMaxVehicles;
  if (vs.size() > max_vehicles)
    vs.fail_plain("lists " + std::to_string(vs.size()) + " vehicles; at most " +
                  std::to_string(max_vehicles) + (allow_long ? "" : " without --allow-long"));
  for (std::size_t i = 0; i < vs.size(); ++i) {
    Reader r = vs.at(i);
    r.require_map();
    VehicleConfig v = def;
    read_vehicle_fields(r, v, false, robots.empty() ? nullptr : &robots[i]);
    if (sc.vehicle_index(v.name) >= 0) r.child("name").fail("duplicate vehicle name");
    if (v.radius_m <= 0) v.radius_m = sim::bounding_radius_m(v.quadrotor);
    v.controller.name = v.name;
    v.controller.model.dims = sc.dims;
    v.controller.radius_m = v.radius_m + v.margin_m;
    sc.vehicles.push_back(v);
  }
  // solid world: the ground is a body, and a vehicle touching it at the start would crash before
  // the first tick. Every scenario starts in the air (there is no take-off phase), so that is the
  // rule: the start must clear the ground by more than the vehicle's radius (docs/sim.md).
  if (sc.obstacle_mode == ObstacleMode::solid)
    for (std::size_t i = 0; i < sc.vehicles.size(); ++i) {
      const auto& v = sc.vehicles[i];
      const double clearance = v.position_m.z() - kGroundZ_m - v.radius_m;
      if (clearance > 0) continue;
      const std::string why =
          "vehicle '" + v.name + "' starts touching the ground (z = " + fmt(v.position_m.z()) +
          " m, radius " + fmt(v.radius_m) + " m: clearance " + fmt(clearance) +
          " m); with physics.obstacles: solid the ground z = " + fmt(kGroundZ_m) +
          " is a body, start above it (or use ghost)";
      if (sc.dims == 3)
        start_of(i).fail(why);
      else
        detail::fail(origin, "altitude_m", why + ", got " + fmt(sc.altitude_m));
    }
  // vehicles must not start overlapping each other
  for (std::size_t i = 0; i < sc.vehicles.size(); ++i)
    for (std::size_t j = i + 1; j < sc.vehicles.size(); ++j) {
      const double d = (sc.vehicles[i].position_m - sc.vehicles[j].position_m).norm();
      if (d <= sc.vehicles[i].radius_m + sc.vehicles[j].radius_m)
        start_of(j).fail("starts overlapping vehicle '" + sc.vehicles[i].name + "' (centres " +
                         fmt(d) + " m apart)");
    }
}

// Crazyswarm2's robots file (crazyflie/config/crazyflies.yaml: `robots: <name>: {enabled, uri,
// initial_position: [x, y, z], type, …}`). Only `enabled` and `initial_position` are read, and
// only those are validated: the other keys are Crazyswarm2's. Disabled robots are skipped, as
// Crazyswarm2 skips them (it starts only the enabled ones).
std::vector<Loader::RobotStart> Loader::read_vehicles_from(Reader& root) {
  Reader vf = root.child("vehicles_from");
  double takeoff_m = 0.0;
  // (no Reader is assigned to another: YAML::Node's operator= writes through to the node)
  Reader file_r = vf.is_scalar() ? vf : (vf.require_map(), vf.child("file"));
  const std::string written = file_r.as_string();
  if (!vf.is_scalar()) {
    // the robots sit on the ground; the scenario starts in the air, after a take-off
    takeoff_m = vf.get_double("takeoff_height_m", 0.0, detail::non_negative());
    vf.finish();
  }
  // relative to the scenario file, as meshes are
  std::filesystem::path p(written);
  if (p.is_relative()) p = file.parent_path() / p;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec))
    file_r.fail("crazyflies file not found (looked for " + p.string() + ")");
  if (std::filesystem::file_size(p, ec) > (1u << 20))
    file_r.fail("more than 1 MiB: not a crazyflies.yaml");
  sc.vehicles_from = std::filesystem::weakly_canonical(p, ec);
  if (ec) sc.vehicles_from = p;
  const std::string cf_origin = origin + ": vehicles_from " + p.string();
  YAML::Node doc;
  try {
    doc = YAML::LoadFile(p.string());
  } catch (const YAML::Exception& e) {
    detail::fail(cf_origin, "", std::string("not valid YAML: ") + e.what());
  }
  detail::check_no_duplicate_keys(doc, cf_origin, "");
  Reader top(doc, cf_origin, "");
  if (!top.is_map()) detail::fail(cf_origin, "", "must be a YAML mapping with a 'robots' mapping");
  Reader robots = top.child("robots");
  robots.require_map();
  std::vector<RobotStart> out;
  for (auto it = robots.node().begin(); it != robots.node().end(); ++it) {
    const std::string name = it->first.Scalar();
    Reader r = robots.child(name);
    r.require_map();
    if (!r.child("enabled").as_bool()) continue;
    Reader ip = r.child("initial_position");
    const Eigen::VectorXd q = ip.as_vector(3);
    out.push_back(RobotStart{name, Eigen::Vector3d(q(0), q(1), q(2) + takeoff_m), ip});
  }
  if (out.empty()) robots.fail_plain("no robot is enabled: none to take a start from");
  return out;
}

std::filesystem::path Loader::resolve_mesh(const Reader& r, const std::string& mesh) const {
  std::filesystem::path p(mesh);
  std::vector<std::filesystem::path> tried;
  if (p.is_absolute()) {
    tried.push_back(p);
  } else {
    tried.push_back(file.parent_path() / p);
    tried.push_back(assets_dir / p);
  }
  for (const auto& t : tried)
    if (std::filesystem::is_regular_file(t)) return std::filesystem::weakly_canonical(t);
  std::string list;
  for (const auto& t : tried) list += (list.empty() ? "" : ", ") + t.string();
  r.fail("mesh file not found (looked for " + list + ")");
}

void Loader::read_obstacles(Reader& root) {
  if (!root.has("obstacles")) return;
  Reader os = root.child("obstacles");
  os.require_sequence();
  if (os.size() > kMaxObstacles)
    os.fail_plain("lists " + std::to_string(os.size()) + " obstacles; at most " +
                  std::to_string(kMaxObstacles));
  for (std::size_t i = 0; i < os.size(); ++i) {
    Reader r = os.at(i);
    r.require_map();
    ObstacleConfig o;
    o.name = r.get_string("name", "obstacle_" + std::to_string(i + 1));
    for (const auto& other : sc.obstacles)
      if (other.name == o.name) r.child("name").fail("duplicate obstacle name");
    Reader mr = r.child("mesh");
    o.mesh = mr.as_string();
    o.mesh_path = resolve_mesh(mr, o.mesh);
    o.position_m = r.child("position_m").as_vector(3);
    if (r.has("rpy_rad")) o.rpy_rad = r.child("rpy_rad").as_vector(3);
    if (r.has("yaw_rad")) {
      if (r.has("rpy_rad")) r.child("yaw_rad").fail("give either yaw_rad or rpy_rad, not both");
      o.rpy_rad(2) = r.child("yaw_rad").as_double();
    }
    if (r.has("scale")) {
      Reader s = r.child("scale");
      if (s.is_scalar()) {
        o.scale = Eigen::Vector3d::Constant(s.as_double());
      } else {
        o.scale = s.as_vector(3);
      }
      if ((o.scale.array() <= 0).any()) s.fail("must be > 0");
    }
    if (r.has("known")) {
      Reader k = r.child("known");
      std::string v = k.is_scalar() ? k.node().Scalar() : "";
      if (v == "popup" || v == "pop-up") {
        o.known_in_advance = false;
      } else {
        o.known_in_advance = k.as_bool();
      }
    }
    if (r.has("pieces")) {
      Reader p = r.child("pieces");
      const std::string v = p.as_string();
      o.decompose_if_exact = false;  // asked for by name: a body that cannot be cut is refused
      if (v == "approximate") {
        // the default, named: exact pieces where the cuts get there, else pieces that contain it
        o.split_bodies = true;
        o.decompose = true;
        o.decompose_if_exact = true;
      } else if (v == "decompose") {
        o.split_bodies = true;
        o.decompose = true;
      } else if (v == "bodies") {
        o.split_bodies = true;
        o.decompose = false;
      } else if (v == "hull") {
        o.split_bodies = false;
        o.decompose = false;
      } else {
        p.fail(
            "must be 'approximate' (the default: a non-convex body cut into exact convex pieces, "
            "or else into at most max_pieces convex pieces that contain it), 'decompose' (each "
            "closed body of the file a convex piece, a non-convex body cut into exact convex "
            "pieces or refused), 'bodies' (each closed body a convex piece, a non-convex body its "
            "hull) or 'hull' (the whole file one convex hull), got '" +
            v + "'");
      }
    }
    if (r.has("max_pieces")) {
      Reader mp = r.child("max_pieces");
      const int64_t n = mp.as_int();
      if (n < 1 || n > static_cast<int64_t>(kMaxObstacles))
        mp.fail("must be an integer in [1, " + std::to_string(kMaxObstacles) +
                "] (pieces of one body, each an obstacle)");
      o.max_pieces = static_cast<std::size_t>(n);
    }
    // the approximation's concavity threshold (0, the default: cut to max_pieces)
    o.concavity_m = r.get_double("concavity_m", 0.0, detail::non_negative());
    r.finish();
    if (!check_meshes) {
      sc.obstacles.push_back(o);
      continue;
    }
    for (ObstacleConfig& piece : load_obstacle_pieces(r, o)) {
      for (const auto& other : sc.obstacles)
        if (other.name == piece.name)
          r.child("name").fail("obstacle '" + piece.name +
                               "' (a body of this file) has the name of "
                               "an obstacle before it");
      sc.obstacles.push_back(std::move(piece));
    }
    if (sc.obstacles.size() > kMaxObstacles)
      os.fail_plain("has " + std::to_string(sc.obstacles.size()) +
                    " obstacles once the files' bodies are counted; at most " +
                    std::to_string(kMaxObstacles));
  }
}

double Loader::planar_band_half_height_m() const { return sc.planar_band_half_height_m(); }

std::vector<ObstacleConfig> Loader::load_obstacle_pieces(const Reader& r,
                                                         const ObstacleConfig& o) const {
  Reader mr(r.node()["mesh"], r.origin(), detail::join_path(r.path(), "mesh"));
  // the same file with the same piece options, loaded before in this process (MeshCache)
  MeshCache::Key key;
  if (mesh_cache) {
    std::error_code ec;
    key.path = o.mesh_path.string();
    key.size = std::filesystem::file_size(o.mesh_path, ec);
    if (!ec)
      key.mtime_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                         std::filesystem::last_write_time(o.mesh_path, ec).time_since_epoch())
                         .count();
    key.split_bodies = o.split_bodies;
    key.decompose = o.decompose;
    key.decompose_if_exact = o.decompose_if_exact;
    key.max_pieces = o.max_pieces;
    // (only the approximation reads it: under the other piece options one entry serves all)
    key.concavity = o.decompose && o.decompose_if_exact ? mesh_concavity(o) : 0.0;
    if (ec) key.path.clear();  // no size or time: not cached
  }
  // the pieces are read from the cache's entry, or from this load's own (nothing copied)
  std::vector<geometry::MeshPiece> loaded;
  const std::vector<geometry::MeshPiece>* found =
      mesh_cache && !key.path.empty() ? mesh_cache->find(key) : nullptr;
  if (!found) {
    try {
      geometry::MeshLoadOptions mo;
      mo.stop = stop;
      if (o.split_bodies) {
        loaded = geometry::load_mesh_pieces(o.mesh_path.string(), mo, o.decompose, o.max_pieces,
                                            o.decompose_if_exact, mesh_concavity(o));
      } else {
        loaded.emplace_back();
        loaded.back().load = geometry::load_mesh(o.mesh_path.string(), mo);
      }
    } catch (const std::invalid_argument& e) {
      mr.fail(std::string("cannot be used: ") + e.what());
    }
    if (mesh_cache && !key.path.empty()) {
      mesh_cache->insert(key, std::move(loaded));
      found = mesh_cache->find(key);
    } else {
      found = &loaded;
    }
  }
  const std::vector<geometry::MeshPiece>& bodies = *found;
  std::vector<ObstacleConfig> out;
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    ObstacleConfig piece = o;
    if (bodies.size() > 1) {
      piece.name = o.name + "#" + std::to_string(k + 1);
      piece.piece_of = o.name;
    }
    const geometry::MeshPiece& b = bodies[k];
    // a piece of an approximate decomposition: pieces that are not exact, and why
    const bool approximate_body = b.pieces > 0 && !b.not_decomposed_because.empty();
    const double det = std::abs(o.scale.x() * o.scale.y() * o.scale.z());
    const std::string who = b.body_label.empty() ? std::string("the body") : b.body_label;
    if (b.pieces > 0 && b.piece == 1) {
      // what check prints once per decomposed body: the pieces, exactness, the volume given away
      const double body = b.body_volume_m3 * det, sum = b.body_pieces_volume_m3 * det;
      piece.decomposition =
          who + " is not convex: cut by " + std::to_string(b.body_cuts) +
          (b.body_cuts == 1 ? " plane" : " planes") + " into " + std::to_string(b.pieces) +
          (approximate_body ? " convex pieces that contain it, not all exact ("
                            : " exact convex pieces (") +
          piece.name + " on): volume " + fmt(body) + " m³, pieces " + fmt(sum) + " m³ (" +
          fmt(sum - body) + " m³ given away" +
          (approximate_body ? "; its convex hull: " + fmt(b.body_hull_volume_m3 * det) + " m³"
                            : "") +
          ")";
    }
    place_obstacle_mesh(r, piece, b.load);
    piece.bevel_faces = approximate_body;
    if (b.approximate) {
      // the exact part, placed as the piece is: what the ground truth checks and the figures draw
      geometry::TriangleMesh part = b.load.source_mesh;
      part.vertices_m = piece.to_world(part.vertices_m);
      piece.exact_part_W = std::make_shared<geometry::TriangleMesh>(std::move(part));
      piece.mesh_B = std::make_shared<geometry::TriangleMesh>(b.load.source_mesh);
    }
    if (approximate_body && b.piece == 1) {
      const double body = b.body_volume_m3 * det, sum = b.body_pieces_volume_m3 * det,
                   hull = b.body_hull_volume_m3 * det;
      const std::string filled =
          b.body_filled == 0
              ? std::string()
              : "; " + std::to_string(b.body_filled) +
                    (b.body_filled == 1 ? " part is its hull, pockets"
                                        : " parts are their hulls, "
                                          "pockets") +
                    " at most ~" + fmt(b.body_filled_depth * o.scale.cwiseAbs().maxCoeff()) +
                    " m deep (concavity_m " + fmt(o.concavity_m) + " m)";
      piece.mesh_warnings.push_back(
          "obstacle '" + o.name + "' (file " + o.mesh + "): " + who + " is " +
          b.not_decomposed_because + "; flown as " + std::to_string(b.pieces) +
          " convex pieces that contain it (the controller avoids them; the ground truth checks "
          "the exact surface): volume " +
          fmt(body) + " m³ → " + fmt(sum) + " m³ (+" + fmt(100 * (sum - body) / body) +
          " %; its convex hull would be +" + fmt(100 * (hull - body) / body) + " %" + filled +
          "; raise max_pieces or lower concavity_m to give away less, pieces: decompose refuses "
          "such a body)");
    }
    if (!b.not_decomposed_because.empty() && b.load.hulled && !piece.mesh_warnings.empty())
      piece.mesh_warnings.back() +=
          "; it was not cut into exact convex pieces: " +
          (b.body_label.empty() ? std::string("the body is ") : b.body_label + " is ") +
          b.not_decomposed_because + " (pieces: decompose written refuses such a body instead)";
    out.push_back(std::move(piece));
  }
  if (out.size() > 1) {
    std::vector<const geometry::ConvexPolytope*> pieces;
    pieces.reserve(out.size());
    for (const auto& q : out) pieces.push_back(q.polytope_W.get());
    check_reaches_band(r, pieces);
  }
  return out;
}

void Loader::check_reaches_band(const Reader& r,
                                const std::vector<const geometry::ConvexPolytope*>& pieces) const {
  if (sc.dims != 2) return;
  // any convex shape: the planar controller avoids its footprint over the vehicles' altitude
  // band (controller/obstacle.h); an obstacle none of whose pieces reaches the band is refused as
  // a likely mistake
  const double h = planar_band_half_height_m();
  Eigen::AlignedBox3d box;
  for (const auto* P : pieces) {
    if (P->footprint_xy(sc.altitude_m - h, sc.altitude_m + h)) return;
    box.extend(P->bounding_box());
  }
  r.fail_plain("obstacle spans z in [" + fmt(box.min().z()) + ", " + fmt(box.max().z()) +
               "] m and does not reach the vehicles' altitude band [" + fmt(sc.altitude_m - h) +
               ", " + fmt(sc.altitude_m + h) + "] m");
}

void Loader::place_obstacle_mesh(const Reader& r, ObstacleConfig& o,
                                 const geometry::MeshLoadResult& res) const {
  Reader mr(r.node()["mesh"], r.origin(), detail::join_path(r.path(), "mesh"));
  o.mesh_warnings = res.warnings;
  if (res.hulled) {
    // load_mesh's hull warning speaks of the file's unscaled volumes: say it as flown
    o.mesh_warnings.pop_back();
    const geometry::PlacedVolumes pv = geometry::placed_volumes(res, o.scale);
    o.mesh_warnings.push_back("obstacle '" + o.name + "' (file " + o.mesh +
                              "): not convex, replaced by its convex hull: volume " +
                              fmt(pv.source_volume_m3) + " m³ → " + fmt(pv.hull_volume_m3) +
                              " m³ (+" + fmt(100 * pv.volume_growth_fraction) + " %)");
  }
  o.mesh_B = std::make_shared<geometry::TriangleMesh>(res.mesh);
  try {
    if (res.hull &&
        static_cast<std::size_t>(res.hull->num_faces()) > geometry::ConvexPolytope::kScanFacets) {
      // a large hull is placed, not hulled again (qhull takes seconds at 10⁶ points)
      o.polytope_W = std::make_shared<geometry::ConvexPolytope>(
          res.hull->affine_image(o.rotation() * o.scale.asDiagonal(), o.position_m));
    } else {
      o.polytope_W = std::make_shared<geometry::ConvexPolytope>(
          geometry::ConvexPolytope::from_points(o.to_world(res.mesh.vertices_m)));
    }
  } catch (const std::invalid_argument& e) {
    mr.fail(std::string("no convex polytope: ") + e.what());
  }
  const auto& P = *o.polytope_W;
  // the ground truth builds an FCL Convex from these faces; one that does not close would stop
  // the run with an internal error (exit 3), so it is refused here as the bad mesh it is
  if (!geometry::faces_close(P))
    mr.fail("obstacle '" + o.name +
            "': its convex hull as placed is degenerate (its faces do not close up: a nearly "
            "flat piece), which the FCL ground truth cannot check; take the whole hull (pieces: "
            "hull) or fix the mesh");
  // a piece of a body may miss the band (a gate's beam above it): the controller leaves it out,
  // and the body as a whole is checked (load_obstacle_pieces)
  if (o.piece_of.empty()) check_reaches_band(r, {o.polytope_W.get()});
  for (const auto& v : sc.vehicles) {
    const double c = P.signed_distance(v.position_m);
    if (c <= v.radius_m)
      r.fail_plain("obstacle '" + o.name + "' overlaps vehicle '" + v.name + "' at its start " +
                   fmt_vec(v.position_m) + " (clearance " + fmt(c) + " m <= radius " +
                   fmt(v.radius_m) + " m)");
  }
}

}  // namespace skein::cosim::detail
