// The one-screen description of a validated scenario (`skein check`, scenario.txt).
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "controller/errors.h"
#include "cosim/scenario_loader.h"

namespace skein::cosim {

using detail::fmt;
using detail::fmt_vec;

namespace {

// Name, file, --set overrides, variants, timing and the world mode.
void describe_header(std::ostringstream& o, const Scenario& s) {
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
  o << "  " << (s.dims == 2 ? "planar at z = " + fmt(s.altitude_m) + " m" : std::string("3D"))
    << ", duration " << s.duration_s << " s, physics step " << s.physics_step_s << " s ("
    << s.total_steps << " steps), tick " << s.controller.tick_s << " s (" << s.steps_per_tick
    << " steps)\n";
  o << "  world: "
    << (s.obstacle_mode == ObstacleMode::solid
            ? "solid (obstacles, ground z = 0 and vehicles collide in Bullet; a contact is a crash)"
            : "ghost (nothing collides in Bullet; FCL measures)")
    << "\n";
}

// Downwash and ground effect, or "off".
void describe_aero(std::ostringstream& o, const Scenario& s) {
  const auto& a = s.aero;
  if (a.downwash.enabled || a.ground_effect.enabled) {
    o << "  aero:";
    if (a.downwash.enabled)
      o << " downwash gym_pybullet_drones (C1 " << a.downwash.coeff_1_N << " N, C2 "
        << a.downwash.coeff_2 << ", C3 " << a.downwash.coeff_3_m
        << " m, dz >= " << a.downwash.min_vertical_m << " m, r < " << a.downwash.max_horizontal_m
        << " m)";
    if (a.downwash.enabled && a.ground_effect.enabled) o << ",";
    if (a.ground_effect.enabled)
      o << " ground effect cheeseman_bennett (z/R >= " << a.ground_effect.min_height_over_radius
        << ", ground z = " << a.ground_effect.ground_z_m << " m)";
    o << "\n";
  } else {
    o << "  aero: off (no downwash, no ground effect)\n";
  }
}

// The workspace box and one line per vehicle.
void describe_vehicles(std::ostringstream& o, const Scenario& s) {
  o << "  workspace " << fmt_vec(s.workspace_min_m) << " .. " << fmt_vec(s.workspace_max_m) << "\n";
  o << "  vehicles (" << s.vehicles.size() << ")";
  if (!s.vehicles_from.empty())
    o << ", starts from " << s.vehicles_from.string() << " (enabled robots in order)";
  o << ":\n";
  for (const auto& v : s.vehicles)
    o << "    " << v.name << (v.robot.empty() ? "" : " (robot " + v.robot + ")") << " at "
      << fmt_vec(v.position_m) << " yaw " << v.yaw_rad << ", " << v.preset << " ("
      << v.quadrotor.mass_kg << " kg), radius " << v.radius_m << " m, H "
      << v.controller.detection_range_m << " m, kp " << v.autopilot.k_p_per_s2(0) << " kd "
      << v.autopilot.k_d_per_s(0) << "\n";
}

// The controller scheme, weights, limits, switches and W box.
void describe_controller(std::ostringstream& o, const Scenario& s,
                         const std::vector<std::string>& names) {
  const auto& c = s.controller;
  o << "  controller: " << controller::to_string(c.scheme) << ", sequence ("
    << c.update_sequence.text(names) << "), N = " << c.horizon
    << ", Q_f = " << controller::target_weight(c)(0, 0)
    << " I, Q_l = " << controller::formation_weight(c)(0, 0)
    << " I, R = " << controller::input_weight(c)(0, 0) << " I\n";
  o << "    |v| <= " << c.limits.v_max_mps << " m/s, |a| <= " << c.limits.a_max_mps2
    << " m/s^2, d_safe " << c.d_safe_m << " m, d_com " << c.d_com_m << " m, "
    << (c.robust ? "robust (W below, eps " + fmt(c.model_uncertainty_eps) + ")"
                 : std::string("nominal"))
    << ", pop-up constraint " << (c.popup_constraint ? "on" : "off") << ", inter-sample "
    << (c.inter_sample ? "on" : "off") << (c.bevel_faces ? ", bevel faces" : "") << ", node limit "
    << c.solver.node_limit << "\n"
    << "    tightening feedback " << controller::to_string(c.tightening_feedback)
    << ", terminal: leader set " << (c.leader_terminal_set ? "on" : "off") << ", hold set "
    << (c.terminal_hold_set ? "on" : "off") << " (box "
    << (c.terminal_hold_radius_m > 0 ? fmt(c.terminal_hold_radius_m) + " m" : std::string("auto"))
    << "), " << c.neighbour_count << " neighbours\n";
  if (c.robust && !c.w_description.empty()) o << "    " << c.w_description << "\n";
}

// One line per obstacle, with its mesh warnings.
void describe_obstacles(std::ostringstream& o, const Scenario& s) {
  o << "  obstacles (" << s.obstacles.size() << "):\n";
  for (const auto& ob : s.obstacles) {
    o << "    " << ob.name << ": " << ob.mesh << " at " << fmt_vec(ob.position_m) << " rpy "
      << fmt_vec(ob.rpy_rad) << " rad, scale " << fmt_vec(ob.scale)
      << (ob.known_in_advance ? "" : " (pop-up)")
      << (ob.piece_of.empty() ? "" : ", a piece of '" + ob.piece_of + "'");
    if (ob.polytope_W) o << ", " << ob.polytope_W->num_faces() << " faces";
    o << "\n";
    if (!ob.decomposition.empty()) o << "      " << ob.decomposition << "\n";
    for (const auto& w : ob.mesh_warnings) o << "      warning: " << w << "\n";
  }
  // what the controller's bounded polytopes give away (the ground truth keeps the exact shapes)
  for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
    if (!s.obstacles[i].polytope_W) continue;
    const controller::ObstacleSpec spec = s.controller_obstacle(i);
    if (!spec.bounded) continue;
    const controller::FaceBound& b = *spec.bounded;
    const char* unit = s.dims == 3 ? " m³" : " m²";
    o << "    " << s.obstacles[i].name << ": the controller avoids an outer polytope of " << b.faces
      << " of its " << b.exact_faces << (s.dims == 3 ? " faces" : " footprint edges")
      << " (controller.obstacle_max_faces " << s.controller.obstacle_max_faces
      << "): " << (s.dims == 3 ? "volume " : "footprint area ") << fmt(b.exact_size) << unit
      << " → " << fmt(b.size) << unit << " (+" << fmt(100.0 * (b.size / b.exact_size - 1.0))
      << " %), at most " << fmt(b.clearance_given_m) << " m of clearance given away\n";
  }
}

// "name: leader L, members ..., shape spacing S m, target T" for one group.
std::string group_text(const controller::GroupSpec& g, const std::vector<std::string>& names) {
  std::string out = g.name + ": leader " + names[static_cast<std::size_t>(g.members[0])];
  if (g.members.size() > 1) {
    out += ", members";
    for (std::size_t k = 1; k < g.members.size(); ++k)
      out += " " + names[static_cast<std::size_t>(g.members[k])];
    out += std::string(", ") + controller::to_string(g.formation.shape) + " spacing " +
           fmt(g.formation.spacing_m) + " m";
  }
  return out + ", target " + fmt_vec(g.target_m);
}

// The initial groups and the task timeline.
void describe_groups(std::ostringstream& o, const controller::ControllerConfig& c,
                     const std::vector<std::string>& names) {
  o << "  groups:\n";
  for (const auto& g : c.groups) o << "    " << group_text(g, names) << "\n";
  if (!c.timeline.empty()) {
    o << "  timeline:\n";
    for (const auto& t : c.timeline) {
      o << "    t = " << static_cast<double>(t.tick) * c.tick_s
        << " s: " << controller::to_string(t.kind);
      if (!t.group.empty()) o << " " << t.group;
      if (t.kind == controller::TaskKind::set_target) o << " -> " << fmt_vec(t.target_m);
      if (t.kind == controller::TaskKind::set_sequence)
        o << " (" << t.update_sequence.text(names) << ")";
      for (const auto& g : t.new_groups) o << " [" << group_text(g, names) << "]";
      o << "\n";
    }
  }
}

// Seed, kicks, wind and turbulence (no trailing newline: the faults and success lines start with
// one).
void describe_disturbances(std::ostringstream& o, const Scenario& s) {
  const auto& d = s.disturbances;
  o << "  disturbances: seed " << d.seed;
  if (d.kicks.enabled)
    o << ", kicks |w|inf <= " << d.kicks.bound_m << " m every " << d.kicks.every_ticks << " ticks";
  if (d.wind.max_force_N > 0) o << ", wind |F| <= " << d.wind.max_force_N << " N";
  if (d.wind.turbulence.enabled) {
    const auto& t = d.wind.turbulence;
    o << ", Dryden turbulence: mean wind " << t.mean_wind_mps << " m/s towards " << t.direction_rad
      << " rad, sigma " << fmt_vec(t.sigma_mps) << " m/s, L " << fmt_vec(t.scale_length_m) << " m";
    if (!d.turbulence_source.empty()) o << " (" << d.turbulence_source << ")";
  }
}

// One line per injected fault.
void describe_faults(std::ostringstream& o, const Scenario& s) {
  for (const auto& f : s.faults) {
    auto names = [&s](const std::vector<int>& v) {
      if (v.empty()) return std::string("all");
      std::string t;
      for (int i : v) t += (t.empty() ? "" : ",") + s.vehicles[static_cast<std::size_t>(i)].name;
      return t;
    };
    o << "\n  fault " << f.field << ": " << to_string(f.kind) << " from tick " << f.start_tick;
    if (f.end_tick >= 0) o << " to " << f.end_tick;
    switch (f.kind) {
      case FaultKind::rotor:
        o << ", " << names(f.vehicles) << " rotor " << f.rotor << " at " << f.factor
          << " of its thrust, probability " << f.probability;
        break;
      case FaultKind::measurement_noise:
      case FaultKind::measurement_bias:
        o << ", vehicles " << names(f.vehicles) << ", position "
          << f.position_m.head(s.dims).transpose() << " m, velocity "
          << f.velocity_mps.head(s.dims).transpose() << " m/s"
          << (f.kind == FaultKind::measurement_noise ? " (uniform bounds)" : " (offset)");
        break;
      case FaultKind::radio_delay:
      case FaultKind::radio_loss:
      case FaultKind::radio_range:
        o << ", links " << names(f.vehicles) << " -> " << names(f.receivers);
        if (f.kind == FaultKind::radio_delay) o << ", delay " << f.delay_ticks << " ticks";
        if (f.kind == FaultKind::radio_loss) o << ", loss probability " << f.probability;
        if (f.kind == FaultKind::radio_range) o << ", range " << f.range_m << " m";
        break;
      case FaultKind::clock_offset:
        o << ", vehicles " << names(f.vehicles) << " date their messages and plans "
          << f.offset_ticks << " ticks off";
        break;
    }
  }
  if (std::any_of(s.faults.begin(), s.faults.end(),
                  [](const FaultConfig& f) { return is_radio(f.kind); })) {
    o << "\n  radio: ";
    if (controller::plan_commit_applies(s.controller))
      o << "the commit protocol (committed plans, checked against the neighbours' latest "
           "messages; docs/robust_design.md §8)";
    else
      o << "plans used as received, stale-plan margin "
        << (s.controller.stale_plan_margin ? "on" : "off")
        << (s.controller.plan_commit ? " (the commit protocol needs robust with the hover box)"
                                     : " (controller.plan_commit: false)");
    // a formation may stretch to d_com per axis (up to d_com √d apart): beyond the radio's
    // range an engaged pair loses its link, and the commit protocol then waits (safe, not live;
    // docs/results.md "Radio faults")
    const double reach = s.controller.d_com_m * std::sqrt(static_cast<double>(s.dims));
    for (const FaultConfig& f : s.faults)
      if (f.kind == FaultKind::radio_range && f.range_m < reach) {
        o << "\n  note: radio_range " << controller::num_text(f.range_m)
          << " m is shorter than what the connectivity limit lets a pair drift apart (d_com "
          << controller::num_text(s.controller.d_com_m) << " m per axis, up to "
          << controller::num_text(reach)
          << " m): a pair out of range waits for the other's message in its hover boxes; "
             "controller.d_com_m ≤ "
          << controller::num_text(f.range_m / std::sqrt(static_cast<double>(s.dims)))
          << " m keeps every engaged pair within range";
        break;
      }
  }
}

// The success criteria and the output settings.
void describe_success_and_outputs(std::ostringstream& o, const Scenario& s) {
  o << "\n  success: " << s.success.targets.size() << " target(s), "
    << (s.success.expect_collisions ? "collisions expected" : "zero collisions expected")
    << (s.success.expect_infeasible ? ", infeasible solves expected" : "") << "\n";
  o << "  outputs: video " << (s.outputs.video ? "on" : "off") << " (" << s.outputs.width_px << "x"
    << s.outputs.height_px << " @ " << s.outputs.fps << " fps, "
    << (s.outputs.camera == CameraKind::top ? "top" : "perspective") << "), trajectory every "
    << s.outputs.trajectory_every_steps << " steps\n";
}

}  // namespace

std::string describe(const Scenario& s) {
  std::ostringstream o;
  o << std::setprecision(6);
  describe_header(o, s);
  describe_aero(o, s);
  describe_vehicles(o, s);
  const std::vector<std::string> names = s.vehicle_names();
  describe_controller(o, s, names);
  describe_obstacles(o, s);
  describe_groups(o, s.controller, names);
  describe_disturbances(o, s);
  describe_faults(o, s);
  describe_success_and_outputs(o, s);
  return o.str();
}

}  // namespace skein::cosim
