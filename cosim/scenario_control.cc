// The controller's sections of a scenario: the controller block (filled straight into
// controller::ControllerConfig), update sequences, groups and formations, the timeline. Part of the
// loader (scenario_loader.h).
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>

#include "cosim/scenario_loader.h"

namespace skein::cosim::detail {

controller::UpdateSequence Loader::read_sequence(const Reader& r) const {
  r.require_sequence();
  if (r.size() == 0) r.fail("must not be empty");
  std::vector<std::vector<std::string>> names;
  for (std::size_t i = 0; i < r.size(); ++i) {
    Reader e = r.at(i);
    std::vector<std::string> group = e.as_strings();
    if (group.empty()) e.fail("must name at least one vehicle");
    for (std::size_t k = 0; k < group.size(); ++k)
      vehicle_or_fail(e.is_sequence() ? e.at(k) : e, group[k]);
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
controller::FormationSpec Loader::read_shape(Reader& r, const std::vector<int>& members) const {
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
controller::GroupSpec Loader::read_group(Reader r, std::set<std::string>* used) {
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
      if (used && !used->insert(names[k]).second)
        mk.fail("vehicle already belongs to another group");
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

void Loader::note_target(const Eigen::VectorXd& t) {
  const Eigen::Vector3d p(t(0), t(1), sc.dims == 3 ? t(2) : sc.altitude_m);
  for (const auto& q : sc.targets_m)
    if ((q - p).norm() < 1e-9) return;
  sc.targets_m.push_back(p);
}

// The controller section fills the controller's own configuration (controller_config.h): its
// defaults are the struct's, its scalar settings and their bounds the struct's table
// (controller::visit_settings), read here by one visitor.
namespace {

// Reads the file's `controller` mapping through visit_settings: "a.b" is key b of section a; a
// switch section (first entry "a.enabled") may be a bare true/false, and as a mapping its
// `enabled` defaults to true. Each value is checked against the table's bound as written (an
// integer in int64, before it is narrowed). Sections are kept, so that the loader's own code
// reads their other keys, and finished (unknown keys refused) by finish().
class SettingsReader {
 public:
  explicit SettingsReader(Reader& controller) : r_(controller) {}

  // the section `name`, or nullptr when the file has none
  Reader* section(const std::string& name, bool is_switch = false) {
    if (auto it = sections_.find(name); it != sections_.end()) return &it->second;
    if (!r_.has(name)) return nullptr;
    Reader s = r_.child(name);
    if (!(is_switch && s.is_scalar())) s.require_map();
    return &sections_.emplace(name, s).first->second;
  }

  template <class T>
  void operator()(const char* path, T& x, const controller::Bound& bound) {
    const std::string p = path;
    const auto dot = p.find('.');
    if (dot == std::string::npos) {
      if (r_.has(p)) read(r_.child(p), x, bound);
      return;
    }
    const std::string key = p.substr(dot + 1);
    Reader* s = section(p.substr(0, dot), key == "enabled");
    if (s == nullptr) return;
    if (s->is_scalar()) {  // a switch written as `a: true|false`: only its `enabled`
      if constexpr (std::is_same_v<T, bool>)
        if (key == "enabled") x = s->as_bool();
      return;
    }
    if (s->has(key)) {
      read(s->child(key), x, bound);
    } else if constexpr (std::is_same_v<T, bool>) {
      if (key == "enabled") x = true;  // a switch's mapping switches it on
    }
  }

  void finish() {
    for (auto& [name, s] : sections_)
      if (s.is_map()) s.finish();
  }

 private:
  static void check(const Reader& r, double x, const controller::Bound& bound) {
    const std::string why = bound.why_not(x);
    if (!why.empty()) r.fail(why);
  }
  static void read(const Reader& r, bool& x, const controller::Bound&) { x = r.as_bool(); }
  static void read(const Reader& r, double& x, const controller::Bound& bound) {
    const double v = r.as_double();
    check(r, v, bound);
    x = v;
  }
  template <class Int>
  static void read(const Reader& r, Int& x, const controller::Bound& bound) {
    const int64_t v = r.as_int();
    check(r, static_cast<double>(v), bound);
    if (v < std::numeric_limits<Int>::min() || v > std::numeric_limits<Int>::max())
      r.fail("is out of range");
    x = static_cast<Int>(v);
  }

  Reader& r_;
  std::map<std::string, Reader> sections_;
};

}  // namespace

// The plan's |a| bound is what the autopilot is asked to deliver (controller.md §2 (6)): above a
// vehicle's own clamp the model promises accelerations the autopilot cuts off, and the robust
// margins no longer bound the error. Unset, it is the smallest clamp of the fleet (the
// autopilot's default 6 m/s^2); set above a vehicle's clamp, it is refused.
void Loader::check_accel_clamp(Reader& root) {
  auto& a_max = sc.controller.limits.a_max_mps2;
  const bool given = root.has("controller") && root.child("controller").has("limits") &&
                     root.child("controller").child("limits").has("a_max_mps2");
  if (!given) {
    if (!sc.vehicles.empty()) {
      a_max = sc.vehicles.front().autopilot.max_accel_mps2;
      for (const auto& v : sc.vehicles) a_max = std::min(a_max, v.autopilot.max_accel_mps2);
    }
    return;
  }
  for (const auto& v : sc.vehicles) {
    if (a_max <= v.autopilot.max_accel_mps2) continue;
    root.child("controller")
        .child("limits")
        .child("a_max_mps2")
        .fail("exceeds vehicle '" + v.name + "''s autopilot.max_accel_mps2 (" +
              fmt(v.autopilot.max_accel_mps2) +
              " m/s^2): raise the autopilot's clamp or lower the plan's bound");
  }
}

// W = {|w_a| ≤ w̄ on every position axis} (controller.md §6), with its velocity part
// (robust_design.md §1.1) when kicks may land kick_lag_ticks before an update or the identified
// model residual (skein identify) is given: the controller's BoxDisturbance, built here once.
void Loader::read_disturbance_set(Reader& b) {
  auto& c = sc.controller;
  const int d = sc.dims;
  const double w_bar = b.get_double("w_bar_m", 0.0, detail::non_negative());
  // a bound beyond the workspace is a typo, not a disturbance: every solve would be infeasible
  const double span = (sc.workspace_max_m - sc.workspace_min_m).head(d).minCoeff();
  if (w_bar > 0.25 * span)
    b.child("w_bar_m").fail("is more than a quarter of the workspace's smallest extent (" +
                            fmt(span) +
                            " m): the tightened constraints would leave nothing to fly in");
  const int lag = static_cast<int>(b.get_int("kick_lag_ticks", 0, detail::int_in_range(0, 16)));
  const double r_p = b.get_double("residual_p_m", 0.0, detail::non_negative());
  const double r_v = b.get_double("residual_v_mps", 0.0, detail::non_negative());
  const double r_a = b.get_double("residual_a_mps2", 0.0, detail::non_negative());
  sc.robust_w = {w_bar, r_p, r_v, r_a, lag};
  if (r_p > 0.25 * span)
    b.child("residual_p_m")
        .fail("is more than a quarter of the workspace's smallest extent (" + fmt(span) + " m)");
  if (r_v > 0.5 * c.limits.v_max_mps)
    b.child("residual_v_mps")
        .fail("is more than half of v_max_mps (" + fmt(c.limits.v_max_mps) +
              " m/s): no velocity constraint would be left");
  const auto specs = sc.controller_vehicles();
  const bool lag_state = !specs.empty() && specs.front().model.has_lag();
  if (r_a > 0.0 && !lag_state)
    b.child("residual_a_mps2")
        .fail(
            "needs the lag state (vehicles' model.lag_s > 0): without it the controller's state "
            "has no acceleration");
  if (r_a > 2.0 * c.limits.a_max_mps2)
    b.child("residual_a_mps2")
        .fail("is more than twice a_max_mps2 (" + fmt(c.limits.a_max_mps2) +
              " m/s^2): a typo, not a residual");
  if (lag > 0 || r_p > 0.0 || r_v > 0.0 || r_a > 0.0 || lag_state) {
    for (const auto& v : specs)
      if (v.model.kp_per_s2 != specs.front().model.kp_per_s2 ||
          v.model.kd_per_s != specs.front().model.kd_per_s ||
          v.model.lag_s != specs.front().model.lag_s)
        b.child("kick_lag_ticks")
            .fail("needs one autopilot model for the fleet (vehicle '" + v.name +
                  "' differs from '" + specs.front().name + "'): W is one set");
    c.disturbance = controller::kick_residual_disturbance(specs.front().model, c.tick_s, w_bar, lag,
                                                          r_p, r_v, r_a);
  } else {
    c.disturbance = controller::position_disturbance(d, w_bar);
  }
  std::ostringstream wd;
  wd << "W: kicks |w|inf <= " << fmt(w_bar) << " m"
     << (lag > 0 ? " landing up to " + std::to_string(lag) + " tick(s) before an update" : "")
     << (r_p > 0 || r_v > 0 ? " + model residual box " + fmt(r_p) + " m, " + fmt(r_v) + " m/s" +
                                  (r_a > 0 ? ", " + fmt(r_a) + " m/s^2" : "") + " per axis"
                            : "")
     << (lag_state ? " (the lag state [p; v; a])" : "")
     << " (controller.robust in the scenario file)";
  c.w_description = wd.str();
}

// The tube's feedback (robust_design.md §9.3) goes into every vehicle's model: the controller's
// prediction, W's kick response, the hover set and the cosim's measurement all use that model.
// Refused here, by the setting: an acceleration gain without the lag state, the centralized
// scheme, and a gain whose closed loop is not Schur at the tick.
void Loader::read_tube(Reader& r) {
  auto& c = sc.controller;
  if (c.tube_gain_p == 0.0 && c.tube_gain_v == 0.0 && c.tube_gain_a == 0.0) return;
  auto fail = [&](const std::string& why) { (r.has("tube") ? r.child("tube") : r).fail(why); };
  if (c.scheme == controller::Scheme::centralized || c.scheme == controller::Scheme::direct)
    fail("the tube's feedback is built for the decentralized schemes (multiplexed, simultaneous)");
  for (auto& v : sc.vehicles) {
    auto& m = v.controller.model;
    if (c.tube_gain_a != 0.0 && !m.has_lag())
      r.child("tube").child("gain_a").fail(
          "needs the lag state (vehicles' model.lag_s > 0): without it there is no acceleration "
          "to feed back");
    m.feedback_p = c.tube_gain_p;
    m.feedback_v = c.tube_gain_v;
    m.feedback_a = c.tube_gain_a;
    m.feedback_tick_s = c.tick_s;
    const controller::TickLoop l = controller::tick_loop(m);
    const double rho = l.Phi.eigenvalues().cwiseAbs().maxCoeff();
    if (!(rho < 1.0))
      fail("gains (" + fmt(c.tube_gain_p) + ", " + fmt(c.tube_gain_v) + ", " + fmt(c.tube_gain_a) +
           ") make vehicle '" + v.name + "''s loop unstable at the tick: spectral radius " +
           fmt(rho) + " ≥ 1");
  }
}

void Loader::read_controller(Reader& root) {
  auto& c = sc.controller;
  const int d = sc.dims;
  c.dims = d;
  c.planar_altitude_m = sc.altitude_m;
  c.limits.workspace_lo_m = sc.workspace_min_m.head(d);
  c.limits.workspace_hi_m = sc.workspace_max_m.head(d);
  std::vector<std::vector<int>> each_alone;
  for (std::size_t i = 0; i < sc.vehicles.size(); ++i) each_alone.push_back({static_cast<int>(i)});
  if (!root.has("controller")) {
    c.update_sequence =
        controller::UpdateSequence(each_alone, static_cast<int>(sc.vehicles.size()));
    return;
  }
  Reader r = root.child("controller");
  r.require_map();
  using controller::Scheme;
  if (r.has("scheme")) {
    std::string s =
        r.child("scheme").as_choice({"multiplexed", "simultaneous", "centralized", "direct"});
    c.scheme = s == "multiplexed"    ? Scheme::multiplexed
               : s == "simultaneous" ? Scheme::simultaneous
               : s == "centralized"  ? Scheme::centralized
                                     : Scheme::direct;
  }
  c.update_sequence =
      r.has("update_sequence")
          ? read_sequence(r.child("update_sequence"))
          : controller::UpdateSequence(each_alone, static_cast<int>(sc.vehicles.size()));
  SettingsReader settings(r);
  controller::visit_settings(c, settings);
  // Q_f = q I, Q_l = q I, R = r I (15); a weight the file leaves out keeps the config's default
  if (Reader* w = settings.section("weights")) {
    const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(d, d);
    if (w->has("q_target")) c.Q_target = w->req_double("q_target", detail::non_negative()) * I;
    if (w->has("q_formation"))
      c.Q_formation = w->req_double("q_formation", detail::non_negative()) * I;
    if (w->has("r")) c.R = w->req_double("r", detail::positive()) * I;
  }
  read_tube(r);
  if (Reader* b = settings.section("robust", true); b != nullptr && b->is_map())
    read_disturbance_set(*b);
  if (r.has("tightening_feedback"))
    c.tightening_feedback = r.child("tightening_feedback").as_choice({"hold", "lq"}) == "hold"
                                ? controller::TighteningFeedback::hold
                                : controller::TighteningFeedback::lq;
  settings.finish();
  r.finish();
}

void Loader::read_groups(Reader& root) {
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

std::set<std::string> Loader::member_names(const controller::GroupSpec& g) const {
  std::set<std::string> out;
  for (int i : g.members) out.insert(sc.vehicles[static_cast<std::size_t>(i)].name);
  return out;
}

namespace {

// The group `gr` names among the groups as they are at the event's time.
controller::GroupSpec& group_named(std::vector<controller::GroupSpec>& groups, const Reader& gr) {
  std::string name = gr.as_string();
  for (auto& g : groups)
    if (g.name == name) return g;
  std::string list;
  for (const auto& g : groups) list += (list.empty() ? "" : ", ") + g.name;
  gr.fail("names no group at this time (groups: " + list + ")");
}

// The groups after the event, as the controller's task manager makes them at its tick; a refusal
// names the event's field `at`.
void apply_at(std::vector<controller::GroupSpec>& groups, const controller::TaskEvent& t, int dims,
              const Reader& at) {
  try {
    controller::apply_task_event(groups, t, dims, at.path());
  } catch (const std::invalid_argument& ex) {
    detail::fail(at.origin(), "", ex.what());
  }
}

}  // namespace

// `split: {group, into: [groups...]}`: the new groups must partition the group's vehicles.
void Loader::read_split(Reader s, controller::TaskEvent& t,
                        std::vector<controller::GroupSpec>& groups) {
  s.require_map();
  t.kind = controller::TaskKind::split;
  controller::GroupSpec& g = group_named(groups, s.child("group"));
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
  apply_at(groups, t, sc.dims, into);
  s.finish();
}

// `merge: {groups: [names...], into: group}`: the new group holds exactly the merged vehicles.
void Loader::read_merge(Reader s, controller::TaskEvent& t,
                        std::vector<controller::GroupSpec>& groups) {
  s.require_map();
  t.kind = controller::TaskKind::merge;
  Reader gr = s.child("groups");
  gr.require_sequence();
  if (gr.size() < 2) gr.fail("a merge needs at least two groups");
  std::set<std::string> all;
  for (std::size_t k = 0; k < gr.size(); ++k) {
    controller::GroupSpec& g = group_named(groups, gr.at(k));
    t.merge_groups.push_back(g.name);
    for (const auto& n : member_names(g)) all.insert(n);
  }
  std::set<std::string> used;
  controller::GroupSpec ng = read_group(s.child("into"), &used);
  if (used != all)
    s.child("into").fail_plain(
        "the merged group must hold exactly the vehicles of the merged groups");
  t.new_groups.push_back(ng);
  apply_at(groups, t, sc.dims, s.child("into"));
  s.finish();
}

// The timeline (P12), checked event by event against the groups as they are at its time (so an
// error names the event's own field); the controller's task manager applies the same events.
void Loader::read_timeline(Reader& root) {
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
    if (r.has("set_target")) {
      ++kinds;
      Reader s = r.child("set_target");
      s.require_map();
      t.kind = TaskKind::set_target;
      t.group = group_named(groups, s.child("group")).name;
      Reader tr = s.child("target_m");
      t.target_m = read_point(tr);
      check_in_workspace(tr, t.target_m, "target");
      note_target(t.target_m);
      apply_at(groups, t, sc.dims, s);
      s.finish();
    }
    if (r.has("set_formation")) {
      ++kinds;
      Reader s = r.child("set_formation");
      s.require_map();
      t.kind = TaskKind::set_formation;
      controller::GroupSpec& g = group_named(groups, s.child("group"));
      t.group = g.name;
      t.formation = read_shape(s, g.members);
      apply_at(groups, t, sc.dims, s);
      s.finish();
    }
    if (r.has("split")) {
      ++kinds;
      read_split(r.child("split"), t, groups);
    }
    if (r.has("merge")) {
      ++kinds;
      read_merge(r.child("merge"), t, groups);
    }
    if (r.has("set_sequence")) {
      ++kinds;
      t.kind = TaskKind::set_sequence;
      t.update_sequence = read_sequence(r.child("set_sequence"));
    }
    if (kinds != 1)
      r.fail_plain(
          "each event needs at_s and exactly one of set_target, set_formation, split, merge, "
          "set_sequence");
    r.finish();
    events.push_back(t);
  }
  sc.controller.timeline = events;
}

}  // namespace skein::cosim::detail
