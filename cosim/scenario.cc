// Scenario loading: YAML tree → (variant, --set overrides) → one validation pass → Scenario.
// Every error names the origin (file, variant or --set), the field path and the value.
#include "cosim/scenario.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>

#include "cosim/yaml_reader.h"
#include "sim/quadrotor.h"

namespace skein::cosim {

using detail::Reader;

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

std::vector<controller::VehicleSpec> Scenario::controller_vehicles() const {
  std::vector<controller::VehicleSpec> out;
  for (const auto& v : vehicles) out.push_back(v.controller);
  return out;
}

namespace {

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string fmt_vec(const Eigen::VectorXd& v) {
  std::string out = "(";
  for (Eigen::Index i = 0; i < v.size(); ++i) out += (i ? ", " : "") + fmt(v(i));
  return out + ")";
}

// n = value / unit as an exact integer (to 1e-9 relative), else nullopt.
std::optional<int64_t> exact_ratio(double value, double unit) {
  const double r = value / unit;
  const double n = std::round(r);
  if (std::abs(r - n) > 1e-9 * std::max(1.0, std::abs(r))) return std::nullopt;
  return static_cast<int64_t>(n);
}

// Practical bounds (hostile-input table in docs/hostile_input.md). A run longer than an hour of
// simulated time, or a fleet above 200, needs --allow-long (LoadOptions::allow_long).
constexpr double kMaxDurationS = 3600.0;
constexpr double kMaxDurationLongS = 30.0 * 86400.0;
constexpr std::size_t kMaxVehicles = 200;
constexpr std::size_t kMaxVehiclesLong = 2000;
constexpr std::size_t kMaxObstacles = 1000;

struct Loader {
  std::string origin;
  bool allow_long = false;
  std::filesystem::path file;
  std::filesystem::path assets_dir;
  bool check_meshes = true;
  Scenario sc;

  // --- helpers -------------------------------------------------------------------------
  Eigen::VectorXd read_point(Reader r) const { return r.as_vector(static_cast<std::size_t>(sc.dims)); }

  void check_in_workspace(const Reader& r, const Eigen::VectorXd& p, const std::string& what) const {
    for (int a = 0; a < sc.dims; ++a) {
      if (p(a) < sc.workspace_min_m(a) || p(a) > sc.workspace_max_m(a))
        r.fail(what + " is outside the workspace [" + fmt_vec(sc.workspace_min_m.head(sc.dims)) +
               ", " + fmt_vec(sc.workspace_max_m.head(sc.dims)) + "]");
    }
  }

  int vehicle_or_fail(const Reader& r, const std::string& name) const {
    int i = sc.vehicle_index(name);
    if (i < 0) {
      std::string list;
      for (const auto& v : sc.vehicles) list += (list.empty() ? "" : ", ") + v.name;
      r.fail("names no vehicle (vehicles: " + list + ")");
    }
    return i;
  }

  controller::UpdateSequence read_sequence(Reader r) const {
    r.require_sequence();
    if (r.size() == 0) r.fail("must not be empty");
    std::vector<std::vector<std::string>> names;
    for (std::size_t i = 0; i < r.size(); ++i) {
      Reader e = r.at(i);
      std::vector<std::string> group = e.as_strings();
      if (group.empty()) e.fail("must name at least one vehicle");
      for (std::size_t k = 0; k < group.size(); ++k) vehicle_or_fail(e.is_sequence() ? e.at(k) : e, group[k]);
      names.push_back(group);
    }
    try {
      return controller::UpdateSequence::from_names(names, sc.vehicle_names());
    } catch (const std::invalid_argument& ex) {
      r.fail_plain(ex.what());
    }
  }

  // A formation for `members` (vehicle indices, leader first). The file's custom shape gives each
  // wingman's offset from the leader: parent = leader, L = offset (formation_tree.h).
  controller::FormationSpec read_shape(Reader& r, const std::vector<int>& members) const {
    controller::FormationSpec sh;
    using controller::FormationShape;
    if (r.has("shape")) {
      std::string k = r.child("shape").as_choice({"line", "column", "v", "wedge", "custom"});
      sh.shape = k == "line"     ? FormationShape::line
                 : k == "column" ? FormationShape::column
                 : k == "v"      ? FormationShape::v
                 : k == "wedge"  ? FormationShape::wedge
                                 : FormationShape::custom;
    }
    sh.spacing_m = r.get_double("spacing_m", 1.0, detail::positive());
    sh.heading_rad = r.get_double("heading_rad", 0.0);
    if (r.has("separations_m")) {
      if (!r.has("shape")) sh.shape = FormationShape::custom;
      Reader s = r.child("separations_m");
      if (sh.shape != FormationShape::custom) s.fail_plain("only allowed with shape: custom");
      s.require_map();
      for (std::size_t k = 1; k < members.size(); ++k) {
        const std::string& m = sc.vehicles[static_cast<std::size_t>(members[k])].name;
        if (!s.has(m)) s.fail_plain("missing the separation of member '" + m + "'");
        sh.parents.push_back(members[0]);
        sh.separations_m.push_back(read_point(s.child(m)));
      }
      s.finish();
    } else if (sh.shape == FormationShape::custom) {
      r.fail_plain("shape: custom needs separations_m (member: [dx, dy...] from the leader)");
    }
    return sh;
  }

  // A group: members[0] is the leader; without target_m it holds at its leader's start position.
  controller::GroupSpec read_group(Reader r, std::set<std::string>* used) {
    r.require_map();
    controller::GroupSpec g;
    g.name = r.child("name").as_string();
    Reader lr = r.child("leader");
    const std::string leader = lr.as_string();
    g.members.push_back(vehicle_or_fail(lr, leader));
    if (used && !used->insert(leader).second) lr.fail("vehicle already belongs to another group");
    if (r.has("members")) {
      Reader mr = r.child("members");
      std::vector<std::string> names = mr.as_strings();
      for (std::size_t k = 0; k < names.size(); ++k) {
        Reader mk = mr.is_sequence() ? mr.at(k) : mr;
        const int i = vehicle_or_fail(mk, names[k]);
        if (names[k] == leader) mk.fail("the leader is not a member (list wingmen only)");
        if (used && !used->insert(names[k]).second) mk.fail("vehicle already belongs to another group");
        if (std::count(names.begin(), names.end(), names[k]) > 1) mk.fail("member listed twice");
        g.members.push_back(i);
      }
    }
    g.formation = read_shape(r, g.members);
    if (r.has("target_m")) {
      Reader t = r.child("target_m");
      g.target_m = read_point(t);
      check_in_workspace(t, g.target_m, "target");
      note_target(g.target_m);
    } else {
      g.target_m = sc.vehicles[static_cast<std::size_t>(g.members[0])].position_m.head(sc.dims);
    }
    r.finish();
    return g;
  }

  void note_target(const Eigen::VectorXd& t) {
    const Eigen::Vector3d p(t(0), t(1), sc.dims == 3 ? t(2) : sc.altitude_m);
    for (const auto& q : sc.targets_m)
      if ((q - p).norm() < 1e-9) return;
    sc.targets_m.push_back(p);
  }

  // --- sections ------------------------------------------------------------------------
  void read_vehicle_fields(Reader& r, VehicleConfig& v, bool is_default) {
    if (!is_default) {
      v.name = r.child("name").as_string();
      Reader p = r.child("position_m");
      Eigen::VectorXd pos = read_point(p);
      v.position_m = Eigen::Vector3d(pos(0), pos(1), sc.dims == 3 ? pos(2) : sc.altitude_m);
      check_in_workspace(p, pos, "start position");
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
      const double max_thrust_N = 4.0 * Q.thrust_coeff_N_per_radps2 * Q.rotor_speed_max_radps * Q.rotor_speed_max_radps;
      const double weight_N = Q.mass_kg * 9.81;
      if (!(max_thrust_N > 1.2 * weight_N))
        q.fail_plain("the rotors lift at most " + fmt(max_thrust_N) + " N, the weight is " + fmt(weight_N) +
                     " N (mass_kg = " + fmt(Q.mass_kg) + "): thrust-to-weight must exceed 1.2");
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
      v.controller.model.kp_per_s2 = m.get_double("kp_per_s2", v.controller.model.kp_per_s2, detail::positive());
      v.controller.model.kd_per_s = m.get_double("kd_per_s", v.controller.model.kd_per_s, detail::non_negative());
      m.finish();
    }
    r.finish();
  }

  void read_vehicles(Reader& root) {
    VehicleConfig def;
    def.quadrotor = sim::quadrotor_preset(def.preset);
    if (root.has("vehicle_defaults")) {
      Reader d = root.child("vehicle_defaults");
      d.require_map();
      read_vehicle_fields(d, def, true);
    }
    Reader vs = root.child("vehicles");
    vs.require_sequence();
    if (vs.size() == 0) vs.fail("must list at least one vehicle");
    const std::size_t max_vehicles = allow_long ? kMaxVehiclesLong : kMaxVehicles;
    if (vs.size() > max_vehicles)
      vs.fail_plain("lists " + std::to_string(vs.size()) + " vehicles; at most " + std::to_string(max_vehicles) +
                    (allow_long ? "" : " without --allow-long"));
    for (std::size_t i = 0; i < vs.size(); ++i) {
      Reader r = vs.at(i);
      r.require_map();
      VehicleConfig v = def;
      read_vehicle_fields(r, v, false);
      if (sc.vehicle_index(v.name) >= 0)
        r.child("name").fail("duplicate vehicle name");
      if (v.radius_m <= 0) v.radius_m = sim::bounding_radius_m(v.quadrotor);
      v.controller.name = v.name;
      v.controller.model.dims = sc.dims;
      v.controller.radius_m = v.radius_m + v.margin_m;
      sc.vehicles.push_back(v);
    }
    // vehicles must not start overlapping each other
    for (std::size_t i = 0; i < sc.vehicles.size(); ++i)
      for (std::size_t j = i + 1; j < sc.vehicles.size(); ++j) {
        const double d = (sc.vehicles[i].position_m - sc.vehicles[j].position_m).norm();
        if (d <= sc.vehicles[i].radius_m + sc.vehicles[j].radius_m)
          vs.at(j).child("position_m").fail("starts overlapping vehicle '" + sc.vehicles[i].name +
                                            "' (centres " + fmt(d) + " m apart)");
      }
  }

  std::filesystem::path resolve_mesh(const Reader& r, const std::string& mesh) const {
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

  void read_obstacles(Reader& root) {
    if (!root.has("obstacles")) return;
    Reader os = root.child("obstacles");
    os.require_sequence();
    if (os.size() > kMaxObstacles)
      os.fail_plain("lists " + std::to_string(os.size()) + " obstacles; at most " + std::to_string(kMaxObstacles));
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
      r.finish();
      if (check_meshes) load_obstacle_mesh(r, o);
      sc.obstacles.push_back(o);
    }
  }

  double planar_band_half_height_m() const { return sc.planar_band_half_height_m(); }

  void load_obstacle_mesh(const Reader& r, ObstacleConfig& o) const {
    Reader mr(r.node()["mesh"], r.origin(), detail::join_path(r.path(), "mesh"));
    geometry::MeshLoadResult res;
    try {
      res = geometry::load_mesh(o.mesh_path.string());
    } catch (const std::invalid_argument& e) {
      mr.fail(std::string("cannot be used: ") + e.what());
    }
    o.mesh_warnings = res.warnings;
    if (res.hulled) {
      // load_mesh's hull warning speaks of the file's unscaled volumes: say it as flown
      o.mesh_warnings.pop_back();
      const geometry::PlacedVolumes pv = geometry::placed_volumes(res, o.scale);
      o.mesh_warnings.push_back("obstacle '" + o.name + "' (file " + o.mesh +
                                "): not convex, replaced by its convex hull: volume " + fmt(pv.source_volume_m3) +
                                " m³ → " + fmt(pv.hull_volume_m3) + " m³ (+" +
                                fmt(100 * pv.volume_growth_fraction) + " %)");
    }
    o.mesh_B = std::make_shared<geometry::TriangleMesh>(res.mesh);
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(o.rpy_rad(2), Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(o.rpy_rad(1), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(o.rpy_rad(0), Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    std::vector<Eigen::Vector3d> pts;
    for (const auto& v : res.mesh.vertices_m) pts.push_back(o.position_m + R * o.scale.cwiseProduct(v));
    try {
      o.polytope_W = std::make_shared<geometry::ConvexPolytope>(geometry::ConvexPolytope::from_points(pts));
    } catch (const std::invalid_argument& e) {
      mr.fail(std::string("no convex polytope: ") + e.what());
    }
    const auto& P = *o.polytope_W;
    if (sc.dims == 2) {
      // any convex shape: the planar controller avoids its footprint over the vehicles' altitude
      // band (controller/obstacle.h); one that misses the band is refused as a likely mistake
      const double h = planar_band_half_height_m();
      if (!P.footprint_xy(sc.altitude_m - h, sc.altitude_m + h)) {
        const auto box = P.bounding_box();
        r.fail_plain("obstacle spans z in [" + fmt(box.min().z()) + ", " + fmt(box.max().z()) +
                     "] m and does not reach the vehicles' altitude band [" + fmt(sc.altitude_m - h) + ", " +
                     fmt(sc.altitude_m + h) + "] m");
      }
    }
    for (const auto& v : sc.vehicles) {
      const double c = P.signed_distance(v.position_m);
      if (c <= v.radius_m)
        r.fail_plain("obstacle '" + o.name + "' overlaps vehicle '" + v.name + "' at its start " +
                     fmt_vec(v.position_m) + " (clearance " + fmt(c) + " m <= radius " +
                     fmt(v.radius_m) + " m)");
    }
  }

  // The controller section fills the controller's own configuration (controller_config.h): its
  // defaults are the schema's defaults.
  void read_controller(Reader& root) {
    auto& c = sc.controller;
    const int d = sc.dims;
    c.dims = d;
    c.planar_altitude_m = sc.altitude_m;
    c.limits.workspace_lo_m = sc.workspace_min_m.head(d);
    c.limits.workspace_hi_m = sc.workspace_max_m.head(d);
    std::vector<std::vector<int>> each_alone;
    for (std::size_t i = 0; i < sc.vehicles.size(); ++i) each_alone.push_back({static_cast<int>(i)});
    if (!root.has("controller")) {
      c.update_sequence = controller::UpdateSequence(each_alone, static_cast<int>(sc.vehicles.size()));
      return;
    }
    Reader r = root.child("controller");
    r.require_map();
    using controller::Scheme;
    if (r.has("scheme")) {
      std::string s = r.child("scheme").as_choice({"multiplexed", "simultaneous", "centralized", "direct"});
      c.scheme = s == "multiplexed"    ? Scheme::multiplexed
                 : s == "simultaneous" ? Scheme::simultaneous
                 : s == "centralized"  ? Scheme::centralized
                                       : Scheme::direct;
    }
    c.update_sequence = r.has("update_sequence")
                            ? read_sequence(r.child("update_sequence"))
                            : controller::UpdateSequence(each_alone, static_cast<int>(sc.vehicles.size()));
    c.tick_s = r.get_double("tick_s", c.tick_s, detail::positive());
    c.horizon = static_cast<int>(r.get_int("horizon", c.horizon, detail::int_at_least(1)));
    if (c.horizon > 50) r.child("horizon").fail("must be ≤ 50");
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(d, d);
    double q_target = 1.0, q_formation = 1.0, r_input = 0.1;  // Q_f = q I, Q_l = q I, R = r I (15)
    if (r.has("weights")) {
      Reader w = r.child("weights");
      w.require_map();
      q_target = w.get_double("q_target", q_target, detail::non_negative());
      q_formation = w.get_double("q_formation", q_formation, detail::non_negative());
      r_input = w.get_double("r", r_input, detail::positive());
      w.finish();
    }
    c.Q_target = q_target * I;
    c.Q_formation = q_formation * I;
    c.R = r_input * I;
    if (r.has("limits")) {
      Reader l = r.child("limits");
      l.require_map();
      c.limits.v_max_mps = l.get_double("v_max_mps", c.limits.v_max_mps, detail::positive());
      c.limits.a_max_mps2 = l.get_double("a_max_mps2", c.limits.a_max_mps2, detail::positive());
      l.finish();
    }
    c.d_safe_m = r.get_double("d_safe_m", c.d_safe_m, detail::positive());
    c.d_com_m = r.get_double("d_com_m", c.d_com_m, detail::positive());
    if (c.d_com_m <= c.d_safe_m) r.child("d_com_m").fail("must be > d_safe_m (" + fmt(c.d_safe_m) + ")");
    if (r.has("robust")) {
      Reader b = r.child("robust");
      b.require_map();
      c.robust = b.get_bool("enabled", true);
      // W = {|w_a| ≤ w̄ on every position axis} (controller.md §6)
      const double w_bar = b.get_double("w_bar_m", 0.0, detail::non_negative());
      // a bound beyond the workspace is a typo, not a disturbance: every solve would be infeasible
      const double span = (sc.workspace_max_m - sc.workspace_min_m).head(d).minCoeff();
      if (w_bar > 0.25 * span)
        b.child("w_bar_m").fail("is more than a quarter of the workspace's smallest extent (" + fmt(span) +
                                " m): the tightened constraints would leave nothing to fly in");
      c.w_bar_m = Eigen::VectorXd::Constant(d, w_bar);
      c.model_uncertainty_eps = b.get_double("eps", c.model_uncertainty_eps, [](double x) {
        return (x >= 0 && x < 1) ? std::string() : std::string("must be in [0, 1)");
      });
      b.finish();
    }
    if (r.has("popup_constraint")) {
      Reader p = r.child("popup_constraint");
      if (p.is_scalar()) {
        c.popup_constraint = p.as_bool();
      } else {
        p.require_map();
        c.popup_constraint = p.get_bool("enabled", true);
        c.popup_polygon_sides =
            static_cast<int>(p.get_int("polygon_sides", c.popup_polygon_sides, detail::int_in_range(3, 64)));
        p.finish();
      }
    }
    c.inter_sample = r.get_bool("inter_sample", c.inter_sample);
    c.neighbour_count =
        static_cast<int>(r.get_int("neighbour_count", c.neighbour_count, detail::int_in_range(1, 16)));
    if (r.has("terminal")) {
      Reader t = r.child("terminal");
      t.require_map();
      c.leader_terminal_set = t.get_bool("leader_set", c.leader_terminal_set);
      c.terminal_hold_set = t.get_bool("hold_set", c.terminal_hold_set);
      c.terminal_hold_radius_m = t.get_double("hold_radius_m", c.terminal_hold_radius_m, detail::positive());
      t.finish();
    }
    if (r.has("tightening_feedback"))
      c.tightening_feedback = r.child("tightening_feedback").as_choice({"hold", "lq"}) == "hold"
                                  ? controller::TighteningFeedback::hold
                                  : controller::TighteningFeedback::lq;
    if (r.has("solver")) {
      Reader s = r.child("solver");
      s.require_map();
      c.solver.node_limit = s.get_int("node_limit", c.solver.node_limit, detail::int_at_least(1));
      s.finish();
    }
    r.finish();
  }

  void read_physics(Reader& root) {
    if (root.has("physics")) {
      Reader p = root.child("physics");
      p.require_map();
      sc.physics_step_s = p.get_double("step_s", sc.physics_step_s, detail::in_range(1e-5, 0.05));
      p.finish();
    }
  }

  void read_timing(Reader& root) {
    auto spt = exact_ratio(sc.controller.tick_s, sc.physics_step_s);
    if (!spt || *spt < 1) {
      detail::fail(origin, "controller.tick_s",
                   "must be a whole multiple of physics.step_s (" + fmt(sc.physics_step_s) + " s), got " +
                       fmt(sc.controller.tick_s));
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
    auto steps = exact_ratio(sc.duration_s, sc.physics_step_s);
    if (!steps) d.fail("must be a whole multiple of physics.step_s (" + fmt(sc.physics_step_s) + " s)");
    sc.total_steps = *steps;
  }

  int64_t tick_of(const Reader& r, double t) const {
    if (t < 0) r.fail("must be >= 0");
    if (t > sc.duration_s) r.fail("is after the end of the run (duration_s = " + fmt(sc.duration_s) + ")");
    auto k = exact_ratio(t, sc.controller.tick_s);
    if (!k) r.fail("must be a whole multiple of controller.tick_s (" + fmt(sc.controller.tick_s) + " s)");
    return *k;
  }

  void read_groups(Reader& root) {
    std::set<std::string> used;
    auto& groups = sc.controller.groups;
    if (root.has("groups")) {
      Reader gs = root.child("groups");
      gs.require_sequence();
      for (std::size_t i = 0; i < gs.size(); ++i) {
        controller::GroupSpec g = read_group(gs.at(i), &used);
        for (const auto& o : groups)
          if (o.name == g.name) gs.at(i).child("name").fail("duplicate group name");
        groups.push_back(g);
      }
    }
    // a vehicle in no group flies alone: its own group (leader of itself), holding its start
    for (std::size_t i = 0; i < sc.vehicles.size(); ++i)
      if (!used.count(sc.vehicles[i].name)) {
        controller::GroupSpec g;
        g.name = sc.vehicles[i].name;
        g.members = {static_cast<int>(i)};
        g.target_m = sc.vehicles[i].position_m.head(sc.dims);
        groups.push_back(g);
      }
  }

  std::set<std::string> member_names(const controller::GroupSpec& g) const {
    std::set<std::string> out;
    for (int i : g.members) out.insert(sc.vehicles[static_cast<std::size_t>(i)].name);
    return out;
  }

  // The timeline (P12), checked event by event against the groups as they are at its time (so an
  // error names the event's own field); the controller's task manager applies the same events.
  void read_timeline(Reader& root) {
    if (!root.has("timeline")) return;
    Reader tl = root.child("timeline");
    tl.require_sequence();
    using controller::TaskKind;
    std::vector<controller::GroupSpec> groups = sc.controller.groups;
    std::vector<controller::TaskEvent> events;
    for (std::size_t i = 0; i < tl.size(); ++i) {
      Reader r = tl.at(i);
      r.require_map();
      controller::TaskEvent t;
      Reader at = r.child("at_s");
      const double at_s = at.as_double();
      t.tick = tick_of(at, at_s);
      if (!events.empty() && t.tick < events.back().tick)
        at.fail("events must be in time order (previous at " +
                fmt(static_cast<double>(events.back().tick) * sc.controller.tick_s) + " s)");
      int kinds = 0;
      auto find_group = [&](Reader gr) -> controller::GroupSpec& {
        std::string name = gr.as_string();
        for (auto& g : groups)
          if (g.name == name) return g;
        std::string list;
        for (const auto& g : groups) list += (list.empty() ? "" : ", ") + g.name;
        gr.fail("names no group at this time (groups: " + list + ")");
      };
      auto remove_group = [&](const std::string& name) {
        groups.erase(std::remove_if(groups.begin(), groups.end(),
                                    [&](const controller::GroupSpec& x) { return x.name == name; }),
                     groups.end());
      };
      if (r.has("set_target")) {
        ++kinds;
        Reader s = r.child("set_target");
        s.require_map();
        t.kind = TaskKind::set_target;
        controller::GroupSpec& g = find_group(s.child("group"));
        t.group = g.name;
        Reader tr = s.child("target_m");
        t.target_m = read_point(tr);
        check_in_workspace(tr, t.target_m, "target");
        note_target(t.target_m);
        g.target_m = t.target_m;
        s.finish();
      }
      if (r.has("set_formation")) {
        ++kinds;
        Reader s = r.child("set_formation");
        s.require_map();
        t.kind = TaskKind::set_formation;
        controller::GroupSpec& g = find_group(s.child("group"));
        t.group = g.name;
        t.formation = read_shape(s, g.members);
        g.formation = t.formation;
        s.finish();
      }
      if (r.has("split")) {
        ++kinds;
        Reader s = r.child("split");
        s.require_map();
        t.kind = TaskKind::split;
        controller::GroupSpec& g = find_group(s.child("group"));
        t.group = g.name;
        const std::set<std::string> old_set = member_names(g);
        Reader into = s.child("into");
        into.require_sequence();
        if (into.size() < 2) into.fail("a split needs at least two new groups");
        std::set<std::string> used;
        for (std::size_t k = 0; k < into.size(); ++k) {
          controller::GroupSpec ng = read_group(into.at(k), &used);
          for (const auto& v : used)
            if (!old_set.count(v))
              into.at(k).fail_plain("vehicle '" + v + "' is not in group '" + g.name + "'");
          t.new_groups.push_back(ng);
        }
        if (used != old_set)
          into.fail_plain("the new groups must together hold exactly the vehicles of '" + g.name + "'");
        remove_group(t.group);
        for (const auto& ng : t.new_groups) {
          for (const auto& o : groups)
            if (o.name == ng.name) into.fail_plain("group name '" + ng.name + "' is already in use");
          groups.push_back(ng);
        }
        s.finish();
      }
      if (r.has("merge")) {
        ++kinds;
        Reader s = r.child("merge");
        s.require_map();
        t.kind = TaskKind::merge;
        Reader gr = s.child("groups");
        gr.require_sequence();
        if (gr.size() < 2) gr.fail("a merge needs at least two groups");
        std::set<std::string> all;
        for (std::size_t k = 0; k < gr.size(); ++k) {
          controller::GroupSpec& g = find_group(gr.at(k));
          t.merge_groups.push_back(g.name);
          for (const auto& n : member_names(g)) all.insert(n);
        }
        std::set<std::string> used;
        controller::GroupSpec ng = read_group(s.child("into"), &used);
        if (used != all)
          s.child("into").fail_plain("the merged group must hold exactly the vehicles of the merged groups");
        t.new_groups.push_back(ng);
        for (const auto& name : t.merge_groups) remove_group(name);
        for (const auto& o : groups)
          if (o.name == ng.name) s.child("into").fail_plain("group name '" + ng.name + "' is already in use");
        groups.push_back(ng);
        s.finish();
      }
      if (r.has("set_sequence")) {
        ++kinds;
        t.kind = TaskKind::set_sequence;
        t.update_sequence = read_sequence(r.child("set_sequence"));
      }
      if (kinds != 1)
        r.fail_plain("each event needs at_s and exactly one of set_target, set_formation, split, merge, set_sequence");
      r.finish();
      events.push_back(t);
    }
    sc.controller.timeline = events;
  }

  void read_disturbances(Reader& root, const LoadOptions& opt) {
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
          k.child("bound_m").fail("is more than a quarter of the workspace's smallest extent (" + fmt(span) + " m)");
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
          d.kicks.every_ticks = k.get_int("every_ticks", d.kicks.every_ticks, detail::int_at_least(1));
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
              4.0 * Q.thrust_coeff_N_per_radps2 * Q.rotor_speed_max_radps * Q.rotor_speed_max_radps - Q.mass_kg * 9.81;
          if (d.wind.max_force_N * std::sqrt(3.0) > margin_N)
            w.child("max_force_N").fail("is more than vehicle '" + v.name + "' can hold against (thrust margin " +
                                        fmt(margin_N) + " N over its weight)");
        }
        d.wind.correlation_time_s = w.get_double("correlation_time_s", 1.0, detail::positive());
        w.finish();
      }
      r.finish();
    }
    if (opt.seed) d.seed = *opt.seed;
  }

  void read_success(Reader& root) {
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
    sc.success.expect_infeasible = r.get_bool("expect_infeasible", false);
    sc.success.expect_targets_reached = r.get_bool("expect_targets_reached", true);
    r.finish();
  }

  void read_outputs(Reader& root) {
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
    o.trajectory_every_steps =
        static_cast<int>(r.get_int("trajectory_every_steps", o.trajectory_every_steps, detail::int_in_range(1, 100000)));
    o.trail_s = r.get_double("trail_s", o.trail_s, detail::non_negative());
    r.finish();
  }

  void parse(YAML::Node doc, const LoadOptions& opt) {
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
    if (sc.dims == 2 && !(sc.altitude_m > sc.workspace_min_m.z() && sc.altitude_m < sc.workspace_max_m.z()))
      root.child("altitude_m").fail("must be inside the workspace's z range");
    read_physics(root);
    read_vehicles(root);
    read_controller(root);
    read_timing(root);
    read_obstacles(root);
    read_groups(root);
    read_timeline(root);
    read_disturbances(root, opt);
    read_success(root);
    read_outputs(root);
    root.has("variants");  // handled before parsing
    root.finish();
    // what the controller would refuse at run time, refused here (skein check == skein run)
    try {
      controller::validate(sc.controller, sc.controller_vehicles());
    } catch (const std::invalid_argument& e) {
      detail::fail(origin, "controller", std::string("the controller refuses the scenario: ") + e.what());
    }
  }
};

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
  if (ec || !std::filesystem::exists(st)) throw std::invalid_argument(name + ": file not found");
  if (!std::filesystem::is_regular_file(st))
    throw std::invalid_argument(name + ": not a regular file (a scenario is one YAML file)");
  const auto bytes = std::filesystem::file_size(file, ec);
  if (ec) throw std::invalid_argument(name + ": cannot read its size: " + ec.message());
  if (bytes > kMaxScenarioBytes)
    throw std::invalid_argument(name + ": " + std::to_string(bytes) + " bytes; a scenario file may have at most " +
                                std::to_string(kMaxScenarioBytes) + " bytes");
  YAML::Node doc;
  try {
    doc = YAML::LoadFile(name);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(name + ": not valid YAML: " + e.what());
  }
  detail::check_no_duplicate_keys(doc, name, "");
  return doc;
}

Scenario parse_checked(YAML::Node doc, const std::string& origin, const std::filesystem::path& file,
                       const LoadOptions& opt) {
  Loader l;
  l.origin = origin;
  l.file = file;
  l.assets_dir = opt.assets_dir.empty() ? default_assets_dir() : opt.assets_dir;
  l.check_meshes = opt.check_meshes;
  l.allow_long = opt.allow_long;
  l.sc.file = file;
  l.sc.assets_dir = l.assets_dir;
  try {
    l.parse(doc, opt);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(origin + ": " + e.what());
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

Scenario load_scenario(const std::filesystem::path& file, const LoadOptions& opt) {
  const std::string name = file.string();
  YAML::Node doc = read_yaml(file);
  if (!doc.IsMap()) throw std::invalid_argument(name + ": the file must be a YAML mapping at the top level");

  // variants: a mapping name → overrides (keys may be dotted paths)
  YAML::Node variants = doc["variants"];
  std::vector<std::string> names;
  if (variants.IsDefined() && !variants.IsNull()) {
    if (!variants.IsMap())
      detail::fail_value(name, "variants", "must be a mapping (variant name: overrides)", variants);
    for (auto it = variants.begin(); it != variants.end(); ++it) {
      if (!it->second.IsMap())
        detail::fail_value(name, "variants." + it->first.Scalar(), "must be a mapping of overrides", it->second);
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
    throw std::invalid_argument(name + ": --variant " + opt.variant + ": no such variant (" +
                                (names.empty() ? std::string("the file defines none") : "defined: " + list) + ")");
  }

  // 3. --set overrides, all applied before one validation (an intermediate state may be invalid:
  //    a new mesh with its new position); a syntax error names its own override, a validation
  //    error names the field path and every override in force
  std::string set_origin;
  for (const auto& o : opt.overrides) {
    auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      throw std::invalid_argument(name + ": --set " + o + ": expected key.path=value");
    const std::string key = o.substr(0, eq), text = o.substr(eq + 1);
    const std::string origin = name + " (--set " + o + ")";
    YAML::Node value;
    try {
      value = YAML::Load(text.empty() ? "\"\"" : text);
    } catch (const YAML::Exception& e) {
      throw std::invalid_argument(origin + ": the value is not valid YAML: " + e.what());
    }
    if (key == "variants" || key.rfind("variants.", 0) == 0)
      throw std::invalid_argument(origin + ": variants cannot be set; use --variant");
    detail::apply_override(chosen, key, value, origin);
    set_origin += (set_origin.empty() ? "" : ", ") + std::string("--set ") + o;
  }
  if (!opt.overrides.empty()) sc = parse_checked(YAML::Clone(chosen), name + " (" + set_origin + ")", file, opt);
  sc.variant = opt.variant;
  sc.variant_names = names;
  sc.overrides = opt.overrides;
  const auto& dist = sc.disturbances;
  const bool seeded = (dist.kicks.enabled && dist.kicks.bound_m > 0) || dist.wind.max_force_N > 0;
  if (opt.seed && !seeded)
    sc.notes.push_back("--seed " + std::to_string(*opt.seed) +
                       " has no effect: the scenario has no disturbances (kicks or wind), so every seed flies the "
                       "same trajectory");
  return sc;
}

std::string describe(const Scenario& s) {
  std::ostringstream o;
  o << std::setprecision(6);
  o << "scenario " << s.name << (s.variant.empty() ? "" : " [variant " + s.variant + "]") << "  ("
    << s.file.string() << ")\n";
  if (!s.description.empty()) o << "  " << s.description << "\n";
  if (!s.overrides.empty()) {
    o << "  overrides (--set):";
    for (const auto& v : s.overrides) o << " " << v;
    o << "\n";
  }
  if (!s.variant_names.empty()) {
    o << "  variants:";
    for (const auto& v : s.variant_names) o << " " << v;
    o << "\n";
  }
  o << "  " << (s.dims == 2 ? "planar at z = " + fmt(s.altitude_m) + " m" : std::string("3D")) << ", duration "
    << s.duration_s << " s, physics step " << s.physics_step_s << " s (" << s.total_steps << " steps), tick "
    << s.controller.tick_s << " s (" << s.steps_per_tick << " steps)\n";
  o << "  workspace " << fmt_vec(s.workspace_min_m) << " .. " << fmt_vec(s.workspace_max_m) << "\n";
  o << "  vehicles (" << s.vehicles.size() << "):\n";
  for (const auto& v : s.vehicles)
    o << "    " << v.name << " at " << fmt_vec(v.position_m) << " yaw " << v.yaw_rad << ", " << v.preset
      << " (" << v.quadrotor.mass_kg << " kg), radius " << v.radius_m << " m, H " << v.controller.detection_range_m
      << " m, kp " << v.autopilot.k_p_per_s2(0) << " kd " << v.autopilot.k_d_per_s(0) << "\n";
  const auto& c = s.controller;
  const std::vector<std::string> names = s.vehicle_names();
  o << "  controller: " << controller::to_string(c.scheme) << ", sequence (" << c.update_sequence.text(names)
    << "), N = " << c.horizon << ", Q_f = " << controller::target_weight(c)(0, 0)
    << " I, Q_l = " << controller::formation_weight(c)(0, 0) << " I, R = " << controller::input_weight(c)(0, 0)
    << " I\n";
  const double w_bar = c.w_bar_m.size() ? c.w_bar_m.maxCoeff() : 0.0;
  o << "    |v| <= " << c.limits.v_max_mps << " m/s, |a| <= " << c.limits.a_max_mps2 << " m/s^2, d_safe "
    << c.d_safe_m << " m, d_com " << c.d_com_m << " m, "
    << (c.robust ? "robust (w = " + fmt(w_bar) + " m, eps " + fmt(c.model_uncertainty_eps) + ")"
                 : std::string("nominal"))
    << ", pop-up constraint " << (c.popup_constraint ? "on" : "off") << ", inter-sample "
    << (c.inter_sample ? "on" : "off") << ", node limit " << c.solver.node_limit << "\n"
    << "    tightening feedback " << controller::to_string(c.tightening_feedback) << ", terminal: leader set "
    << (c.leader_terminal_set ? "on" : "off") << ", hold set " << (c.terminal_hold_set ? "on" : "off")
    << " (radius " << c.terminal_hold_radius_m << " m), " << c.neighbour_count << " neighbours\n";
  o << "  obstacles (" << s.obstacles.size() << "):\n";
  for (const auto& ob : s.obstacles) {
    o << "    " << ob.name << ": " << ob.mesh << " at " << fmt_vec(ob.position_m) << " rpy " << fmt_vec(ob.rpy_rad)
      << " rad, scale "
      << fmt_vec(ob.scale) << (ob.known_in_advance ? "" : " (pop-up)");
    if (ob.polytope_W) o << ", " << ob.polytope_W->num_faces() << " faces";
    o << "\n";
    for (const auto& w : ob.mesh_warnings) o << "      warning: " << w << "\n";
  }
  auto group_text = [&](const controller::GroupSpec& g) {
    std::string out = g.name + ": leader " + names[static_cast<std::size_t>(g.members[0])];
    if (g.members.size() > 1) {
      out += ", members";
      for (std::size_t k = 1; k < g.members.size(); ++k) out += " " + names[static_cast<std::size_t>(g.members[k])];
      out += std::string(", ") + controller::to_string(g.formation.shape) + " spacing " + fmt(g.formation.spacing_m) + " m";
    }
    return out + ", target " + fmt_vec(g.target_m);
  };
  o << "  groups:\n";
  for (const auto& g : c.groups) o << "    " << group_text(g) << "\n";
  if (!c.timeline.empty()) {
    o << "  timeline:\n";
    for (const auto& t : c.timeline) {
      o << "    t = " << static_cast<double>(t.tick) * c.tick_s << " s: " << controller::to_string(t.kind);
      if (!t.group.empty()) o << " " << t.group;
      if (t.kind == controller::TaskKind::set_target) o << " -> " << fmt_vec(t.target_m);
      if (t.kind == controller::TaskKind::set_sequence) o << " (" << t.update_sequence.text(names) << ")";
      for (const auto& g : t.new_groups) o << " [" << group_text(g) << "]";
      o << "\n";
    }
  }
  const auto& d = s.disturbances;
  o << "  disturbances: seed " << d.seed;
  if (d.kicks.enabled)
    o << ", kicks |w|inf <= " << d.kicks.bound_m << " m every " << d.kicks.every_ticks << " ticks";
  if (d.wind.max_force_N > 0) o << ", wind |F| <= " << d.wind.max_force_N << " N";
  o << "\n  success: " << s.success.targets.size() << " target(s), "
    << (s.success.expect_collisions ? "collisions expected" : "zero collisions expected")
    << (s.success.expect_infeasible ? ", infeasible solves expected" : "") << "\n";
  o << "  outputs: video " << (s.outputs.video ? "on" : "off") << " (" << s.outputs.width_px << "x"
    << s.outputs.height_px << " @ " << s.outputs.fps << " fps, " << (s.outputs.camera == CameraKind::top ? "top" : "perspective")
    << "), trajectory every " << s.outputs.trajectory_every_steps << " steps\n";
  return o.str();
}

}  // namespace skein::cosim
