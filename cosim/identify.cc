// `skein identify`: the one-step prediction residual of the controller's model against the physics
// (identify.h; docs/identify.md).
#include "cosim/identify.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "core/input_error.h"
#include "sim/autopilot.h"
#include "sim/world.h"

namespace skein::cosim {

namespace {

const char* const kAxis[] = {"x", "y", "z"};

nlohmann::json num(double v) {
  if (std::isfinite(v)) return v;
  return nullptr;
}

// %.17g round-trips every double; NaN as an empty field
std::string csv_num(double v) {
  if (!std::isfinite(v)) return "";
  char b[32];
  std::snprintf(b, sizeof(b), "%.17g", v);
  return b;
}

// statistics of the residuals picked by `take`, per axis
ResidualGroup make_group(const std::string& kind, const std::string& name, int64_t gap,
                         double tick_s, int dims, const std::vector<const Residual*>& rows) {
  ResidualGroup g;
  g.kind = kind;
  g.name = name;
  g.gap_ticks = gap;
  g.step_s = static_cast<double>(gap) * tick_s;
  std::vector<std::vector<double>> p(static_cast<size_t>(dims)), v(static_cast<size_t>(dims));
  for (const Residual* r : rows) {
    p[static_cast<size_t>(r->axis)].push_back(std::abs(r->position_m));
    v[static_cast<size_t>(r->axis)].push_back(std::abs(r->velocity_mps));
  }
  for (int a = 0; a < dims; ++a) {
    g.position_m.push_back(abs_quantiles(p[static_cast<size_t>(a)]));
    g.velocity_mps.push_back(abs_quantiles(v[static_cast<size_t>(a)]));
  }
  g.updates = g.position_m.empty() ? 0 : g.position_m[0].count;
  return g;
}

// every group of one class of updates: per vehicle × step length, per preset × step length, the
// fleet
std::vector<ResidualGroup> make_groups(const IdentifyReport& rep, bool near_fallback) {
  std::vector<const Residual*> picked;
  for (const auto& r : rep.residuals)
    if (r.near_fallback() == near_fallback) picked.push_back(&r);
  std::vector<ResidualGroup> out;
  if (picked.empty()) return out;
  std::set<int64_t> gaps;
  for (const Residual* r : picked) gaps.insert(r->gap_ticks);
  auto select = [&](auto&& pred) {
    std::vector<const Residual*> s;
    for (const Residual* r : picked)
      if (pred(*r)) s.push_back(r);
    return s;
  };
  for (size_t i = 0; i < rep.vehicles.size(); ++i)
    for (int64_t g : gaps) {
      auto s = select(
          [&](const Residual& r) { return r.vehicle == static_cast<int>(i) && r.gap_ticks == g; });
      if (!s.empty())
        out.push_back(make_group("vehicle", rep.vehicles[i].name, g, rep.tick_s, rep.dims, s));
    }
  std::vector<std::string> presets;
  for (const auto& v : rep.vehicles)
    if (std::find(presets.begin(), presets.end(), v.preset) == presets.end())
      presets.push_back(v.preset);
  for (const auto& pr : presets)
    for (int64_t g : gaps) {
      auto s = select([&](const Residual& r) {
        return rep.vehicles[static_cast<size_t>(r.vehicle)].preset == pr && r.gap_ticks == g;
      });
      if (!s.empty()) out.push_back(make_group("preset", pr, g, rep.tick_s, rep.dims, s));
    }
  out.push_back(make_group("fleet", "fleet", 0, rep.tick_s, rep.dims, picked));
  return out;
}

ResidualBox max_box(const IdentifyReport& rep, double factor, bool include_fallback,
                    const std::string& preset) {
  ResidualBox b;
  b.position_m.assign(static_cast<size_t>(rep.dims), 0.0);
  b.velocity_mps.assign(static_cast<size_t>(rep.dims), 0.0);
  const bool lag = !rep.vehicles.empty() && rep.vehicles.front().model.has_lag();
  if (lag) b.acceleration_mps2.assign(static_cast<size_t>(rep.dims), 0.0);
  std::set<std::pair<int, int64_t>> updates;
  for (const auto& r : rep.residuals) {
    if (!include_fallback && r.near_fallback()) continue;
    if (!preset.empty() && rep.vehicles[static_cast<size_t>(r.vehicle)].preset != preset) continue;
    auto a = static_cast<size_t>(r.axis);
    b.position_m[a] = std::max(b.position_m[a], std::abs(r.position_m));
    b.velocity_mps[a] = std::max(b.velocity_mps[a], std::abs(r.velocity_mps));
    if (lag) b.acceleration_mps2[a] = std::max(b.acceleration_mps2[a], std::abs(r.accel_mps2));
    updates.insert({r.vehicle, r.tick});
  }
  for (auto& x : b.position_m) x *= factor;
  for (auto& x : b.velocity_mps) x *= factor;
  for (auto& x : b.acceleration_mps2) x *= factor;
  b.updates = static_cast<int64_t>(updates.size());
  return b;
}

nlohmann::json quantiles_json(const AbsQuantiles& q) {
  return {{"count", q.count},
          {"q50", num(q.q50)},
          {"q90", num(q.q90)},
          {"q99", num(q.q99)},
          {"q100", num(q.q100)}};
}

nlohmann::json group_json(const ResidualGroup& g) {
  nlohmann::json j;
  j["kind"] = g.kind;
  j["name"] = g.name;
  j["step_ticks"] = g.gap_ticks;
  j["step_s"] = g.step_s;
  j["updates"] = g.updates;
  nlohmann::json p = nlohmann::json::object(), v = nlohmann::json::object();
  for (size_t a = 0; a < g.position_m.size(); ++a) {
    // the analyser assumes more than 3 axes (kAxis[3] out of range): position_m has one entry
    // per axis of the controller's dims, 2 or 3 (controller::validate)
    // NOLINTBEGIN(clang-analyzer-core.CallAndMessage)
    p[kAxis[a]] = quantiles_json(g.position_m[a]);
    v[kAxis[a]] = quantiles_json(g.velocity_mps[a]);
    // NOLINTEND(clang-analyzer-core.CallAndMessage)
  }
  j["position_m"] = p;
  j["velocity_mps"] = v;
  return j;
}

nlohmann::json box_json(const ResidualBox& b) {
  nlohmann::json j;
  j["position_m"] = b.position_m;
  j["velocity_mps"] = b.velocity_mps;
  if (!b.acceleration_mps2.empty()) j["acceleration_mps2"] = b.acceleration_mps2;
  j["updates"] = b.updates;
  return j;
}

void write_atomically(const std::filesystem::path& file, const std::string& text) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error("cannot write " + tmp.string());
    f << text;
    f.flush();
    if (!f) throw std::runtime_error("cannot write " + tmp.string() + " (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("cannot write " + file.string() + ": " + ec.message());
  }
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}

std::string box_text(const ResidualBox& b) {
  std::string s = "|e_p| ≤ (";
  for (size_t a = 0; a < b.position_m.size(); ++a)
    s += (a ? ", " : "") + fmt("%.4f", b.position_m[a]);
  s += ") m, |e_v| ≤ (";
  for (size_t a = 0; a < b.velocity_mps.size(); ++a)
    s += (a ? ", " : "") + fmt("%.4f", b.velocity_mps[a]);
  s += ") m/s";
  if (b.acceleration_mps2.empty()) return s;
  s += ", |e_a| ≤ (";
  for (size_t a = 0; a < b.acceleration_mps2.size(); ++a)
    s += (a ? ", " : "") + fmt("%.3f", b.acceleration_mps2[a]);
  return s + ") m/s² (the lag state)";
}

void table_rows(std::ostringstream& o, const std::vector<ResidualGroup>& groups) {
  o << "| group | step | updates | residual | axis | 50 % | 90 % | 99 % | max |\n";
  o << "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& g : groups) {
    const std::string name = g.kind == "fleet" ? "fleet" : g.kind + " " + g.name;
    const std::string step = g.gap_ticks > 0 ? fmt("%.2f s", g.step_s) : "all";
    for (int part = 0; part < 2; ++part) {
      const auto& qs = part == 0 ? g.position_m : g.velocity_mps;
      for (size_t a = 0; a < qs.size(); ++a) {
        const auto& q = qs[a];
        o << "| " << name << " | " << step << " | " << g.updates << " | "
          << (part == 0 ? "p (m)" : "v (m/s)") << " | " << kAxis[a] << " | " << fmt("%.4f", q.q50)
          << " | " << fmt("%.4f", q.q90) << " | " << fmt("%.4f", q.q99) << " | "
          << fmt("%.4f", q.q100) << " |\n";
      }
    }
  }
}

}  // namespace

AbsQuantiles abs_quantiles(std::vector<double> values) {
  AbsQuantiles q;
  q.count = static_cast<int64_t>(values.size());
  if (values.empty()) return q;
  for (auto& v : values) v = std::abs(v);
  std::sort(values.begin(), values.end());
  const auto n = values.size();
  auto rank = [&](double p) {
    // nearest rank: the ⌈p·n⌉-th smallest (1-based); the small slack keeps 0.5·4 = 2 exact
    auto r = static_cast<size_t>(std::ceil(p * static_cast<double>(n) - 1e-9));
    r = std::clamp<size_t>(r, 1, n);
    return values[r - 1];
  };
  q.q50 = rank(0.50);
  q.q90 = rank(0.90);
  q.q99 = rank(0.99);
  q.q100 = values.back();
  return q;
}

namespace {

using VehicleUpdates = std::vector<std::vector<std::pair<int64_t, Eigen::VectorXd>>>;

// The scenario's settings and the vehicles' models, copied into the report before the run.
void record_settings(IdentifyReport& rep, const Scenario& scenario, const Scenario& sc,
                     const IdentifyOptions& options) {
  rep.scenario = sc.name;
  rep.variant = sc.variant;
  rep.file = sc.file.string();
  rep.overrides = sc.overrides;
  rep.seed = sc.disturbances.seed;
  rep.dims = sc.dims;
  rep.tick_s = sc.tick_s();
  rep.physics_step_s = sc.physics_step_s;
  rep.duration_s = sc.duration_s;
  rep.scheme = controller::to_string(sc.controller.scheme);
  rep.update_sequence = sc.controller.update_sequence.text(sc.vehicle_names());
  rep.kicks_in_scenario =
      scenario.disturbances.kicks.enabled && scenario.disturbances.kicks.bound_m > 0;
  rep.wind_max_force_N = sc.disturbances.wind.max_force_N;
  rep.robust = sc.controller.robust;
  rep.w_bar_max_m =
      sc.controller.disturbance.w_bar.size() ? sc.controller.disturbance.w_bar.maxCoeff() : 0.0;
  rep.w_description = sc.controller.w_description;
  rep.safety_factor = options.safety_factor;
  for (const auto& v : sc.vehicles) {
    IdentifiedVehicle iv;
    iv.name = v.name;
    iv.preset = v.preset;
    iv.model = v.controller.model;
    iv.autopilot_kp_per_s2 = v.autopilot.k_p_per_s2;
    iv.autopilot_kd_per_s = v.autopilot.k_d_per_s;
    iv.autopilot_max_accel_mps2 = v.autopilot.max_accel_mps2;
    rep.vehicles.push_back(iv);
  }
}

// The measured state at every tick (index = tick), from the per-tick trajectory samples.
std::vector<const TrajectorySample*> states_by_tick(const CoSimulation& sim, int64_t spt,
                                                    int64_t ticks) {
  std::vector<const TrajectorySample*> at_tick(static_cast<size_t>(ticks), nullptr);
  for (const auto& s : sim.trajectory())
    if (s.physics_step % spt == 0 && s.physics_step / spt < ticks)
      at_tick[static_cast<size_t>(s.physics_step / spt)] = &s;
  return at_tick;
}

// Fallbacks per vehicle, by tick; each one counted in rep.fallbacks.
std::vector<std::set<int64_t>> fallback_ticks(IdentifyReport& rep, const CoSimulation& sim, int n,
                                              int64_t spt) {
  std::vector<std::set<int64_t>> fell_back(static_cast<size_t>(n));
  for (const auto& e : sim.events())
    if (e.kind == RunEventKind::fallback && e.vehicle >= 0 && e.vehicle < n) {
      fell_back[static_cast<size_t>(e.vehicle)].insert(e.physics_step / spt);
      ++rep.fallbacks;
    }
  return fell_back;
}

// Each vehicle's updates (tick, command), as logged; vehicle_residuals puts them in tick order.
VehicleUpdates updates_by_vehicle(const CoSimulation& sim, int n, int d) {
  std::vector<std::vector<std::pair<int64_t, Eigen::VectorXd>>> updates(static_cast<size_t>(n));
  for (const auto& c : sim.commands())
    if (c.vehicle >= 0 && c.vehicle < n)
      updates[static_cast<size_t>(c.vehicle)].emplace_back(c.tick, c.command_m.head(d));
  return updates;
}

// Vehicle i's one-step prediction residuals, one per update gap and axis, into rep.residuals.
using KickMap = std::map<std::pair<int, int64_t>, Eigen::VectorXd>;  // (vehicle, tick) → w

void vehicle_residuals(IdentifyReport& rep, const Scenario& sc, int i, VehicleUpdates& updates,
                       const std::vector<const TrajectorySample*>& at_tick,
                       const std::vector<std::set<int64_t>>& fell_back, int64_t ticks,
                       const KickMap& kicks) {
  const int d = sc.dims;
  auto& up = updates[static_cast<size_t>(i)];
  std::stable_sort(up.begin(), up.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  auto& iv = rep.vehicles[static_cast<size_t>(i)];
  iv.updates = static_cast<int64_t>(up.size());
  const auto& model = iv.model;
  std::map<int64_t, controller::LinearModel> models;  // per gap
  // the controller's state: with the lag state, a = what the rotors deliver (as the cosim measures)
  const sim::QuadrotorParams& qp = sc.vehicles[static_cast<size_t>(i)].quadrotor;
  const double gravity_mps2 = sim::WorldParams{}.gravity_mps2;  // the co-simulation's
  auto state = [&](int64_t tick) {
    const auto& s = at_tick[static_cast<size_t>(tick)]->states[static_cast<size_t>(i)];
    const Eigen::Vector3d a =
        model.has_lag() ? sim::thrust_acceleration_W(s, qp, gravity_mps2) : Eigen::Vector3d::Zero();
    return controller::make_state(model, s.position_W_m.head(d), s.velocity_W_mps.head(d),
                                  a.head(d));
  };
  // With the tube's feedback the setpoint moves at every tick (robust_design.md §9.3): the steps
  // are the vehicle's updates (the schedule), and the residual over a step is the closed loop's,
  // Σ_j Φ^{k⁺−1−j} e_j with e_j the open-loop residual of tick j under the setpoint it flew —
  // x(k⁺) minus the closed-loop prediction, without needing the plan's reference.
  std::map<int64_t, Eigen::VectorXd> tube_u;  // tick → setpoint
  std::vector<std::pair<int64_t, Eigen::VectorXd>> steps;
  if (model.has_feedback()) {
    for (const auto& [t, u] : up) tube_u[t] = u;
    for (int64_t t = 0; t < ticks; ++t) {
      const std::vector<int> who =
          sc.controller.update_sequence.updating_at(t, sc.controller.scheme);
      if (std::find(who.begin(), who.end(), i) != who.end() && tube_u.count(t))
        steps.emplace_back(t, tube_u[t]);
    }
  }
  const std::vector<std::pair<int64_t, Eigen::VectorXd>>& seq = model.has_feedback() ? steps : up;
  controller::AutopilotModel open = model;
  open.feedback_p = open.feedback_v = open.feedback_a = 0.0;
  const controller::LinearModel tick_open = controller::discretize(open, sc.tick_s());
  // tick by tick over the step: the tube (its setpoint moves) or kicked runs (a kick is removed
  // from the tick it lands in); Φ the step's tick map (closed loop, or the open loop under a held
  // command)
  const bool by_tick = model.has_feedback() || !kicks.empty();
  const Eigen::MatrixXd Phi = model.has_feedback() ? controller::tick_loop(model).Phi : tick_open.A;
  auto kick = [&](int64_t t) {
    const auto it = kicks.find({i, t});
    return it == kicks.end() ? Eigen::VectorXd(Eigen::VectorXd::Zero(model.state_size()))
                             : controller::rest_state(model, it->second);
  };
  Eigen::VectorXd prev_accel;
  for (size_t j = 0; j + 1 < seq.size(); ++j) {
    const int64_t k = seq[j].first, k2 = seq[j + 1].first;
    const int64_t gap = k2 - k;
    if (gap <= 0 || k < 0 || k2 >= ticks || !at_tick[static_cast<size_t>(k)] ||
        !at_tick[static_cast<size_t>(k2)])
      continue;
    const std::vector<int64_t> planned =
        sc.controller.update_sequence.step_ticks(i, k, 1, sc.controller.scheme);
    if (planned.empty() || planned[0] != gap) ++rep.schedule_mismatches;
    auto it = models.find(gap);
    if (it == models.end())
      it =
          models.emplace(gap, controller::discretize(model, static_cast<double>(gap) * sc.tick_s()))
              .first;
    // the state the controller measured at k (the log holds the pre-kick pose of a kick tick)
    const Eigen::VectorXd x0 = state(k) + kick(k), x1 = state(k2);
    const Eigen::VectorXd& u = seq[j].second;
    Eigen::VectorXd e;
    if (by_tick) {
      // e_t = x(t+1) − (A_τ x(t) + B_τ u_t), x(t) as measured (its kick in), x(t+1) before its
      // kick (which belongs to W, not to the model); the step's e = Σ Φ^(k⁺−1−t) e_t
      bool complete = true;
      e = Eigen::VectorXd::Zero(x0.size());
      for (int64_t t = k; t < k2 && complete; ++t) {
        complete = (!model.has_feedback() || tube_u.count(t) > 0) &&
                   at_tick[static_cast<size_t>(t)] != nullptr &&
                   at_tick[static_cast<size_t>(t) + 1] != nullptr;
        if (!complete) break;
        const Eigen::VectorXd& ut = model.has_feedback() ? tube_u[t] : u;
        e = Phi * e + (state(t + 1) - (tick_open.A * (state(t) + kick(t)) + tick_open.B * ut));
      }
      if (!complete) continue;
    } else {
      e = x1 - (it->second.A * x0 + it->second.B * u);
    }
    const Eigen::VectorXd accel =
        model.kp_per_s2 * (u - x0.head(d)) - model.kd_per_s * controller::velocity_of(model, x0);
    const bool fb = fell_back[static_cast<size_t>(i)].count(k) > 0;
    const bool after = j > 0 && fell_back[static_cast<size_t>(i)].count(seq[j - 1].first) > 0;
    for (int a = 0; a < d; ++a) {
      Residual r;
      r.vehicle = i;
      r.tick = k;
      r.gap_ticks = gap;
      r.axis = a;
      r.position_m = e(a);
      r.velocity_mps = e(d + a);
      if (model.has_lag()) r.accel_mps2 = e(2 * d + a);
      r.command_accel_mps2 = accel(a);
      if (prev_accel.size() == d) r.previous_accel_mps2 = prev_accel(a);
      r.fallback = fb;
      r.after_fallback = after;
      rep.residuals.push_back(r);
    }
    ++iv.residual_updates;
    prev_accel = accel;
  }
}

// The residual groups and the suggested W boxes (overall, with fallbacks, per preset).
void summarize(IdentifyReport& rep, const IdentifyOptions& options) {
  rep.regular = make_groups(rep, false);
  rep.near_fallback = make_groups(rep, true);
  rep.max_regular = max_box(rep, 1.0, false, "");
  rep.suggested_w = max_box(rep, options.safety_factor, false, "");
  rep.suggested_w_with_fallback = max_box(rep, options.safety_factor, true, "");
  std::vector<std::string> presets;
  for (const auto& v : rep.vehicles)
    if (std::find(presets.begin(), presets.end(), v.preset) == presets.end())
      presets.push_back(v.preset);
  for (const auto& p : presets)
    rep.suggested_w_per_preset.emplace_back(p, max_box(rep, options.safety_factor, false, p));
}

}  // namespace

IdentifyReport identify(const Scenario& scenario, const IdentifyOptions& options) {
  if (!std::isfinite(options.safety_factor) || options.safety_factor < 1.0)
    throw skein::InputError("identify: safety factor must be a finite number >= 1, got " +
                            fmt("%g", options.safety_factor));
  // the scenario as it flies, without the kicks (they are W's known part, not the model's
  // residual); one trajectory sample per tick, exactly at the ticks
  Scenario sc = scenario;
  sc.disturbances.kicks.enabled = options.keep_kicks && scenario.disturbances.kicks.enabled;
  sc.outputs.trajectory_every_steps = static_cast<int>(sc.steps_per_tick);

  IdentifyReport rep;
  record_settings(rep, scenario, sc, options);

  CoSimulation sim(sc);
  if (options.progress) sim.set_progress_hook(options.progress);
  const RunMetrics& m = sim.run();
  rep.solves = m.solves;
  rep.infeasible_solves = m.infeasible_solves;
  rep.trajectory_hash = m.trajectory_hash;

  const int d = sc.dims;
  const int64_t spt = sc.steps_per_tick;
  const int64_t ticks = sc.total_steps / spt + 1;
  const std::vector<const TrajectorySample*> at_tick = states_by_tick(sim, spt, ticks);
  const auto n = static_cast<int>(sc.vehicles.size());
  const std::vector<std::set<int64_t>> fell_back = fallback_ticks(rep, sim, n, spt);
  VehicleUpdates updates = updates_by_vehicle(sim, n, d);
  rep.kicks_kept = sc.disturbances.kicks.enabled;
  KickMap kicks;
  for (const auto& k : sim.kicks()) kicks[{k.vehicle, k.tick}] = k.kick_m.head(d);
  for (int i = 0; i < n; ++i)
    vehicle_residuals(rep, sc, i, updates, at_tick, fell_back, ticks, kicks);

  summarize(rep, options);
  return rep;
}

std::string identify_json(const IdentifyReport& rep) {
  nlohmann::json j;
  j["scenario"] = rep.scenario;
  j["variant"] = rep.variant;
  j["file"] = rep.file;
  j["overrides"] = rep.overrides;
  j["seed"] = rep.seed;
  j["dims"] = rep.dims;
  j["tick_s"] = rep.tick_s;
  j["physics_step_s"] = rep.physics_step_s;
  j["duration_s"] = rep.duration_s;
  j["scheme"] = rep.scheme;
  j["update_sequence"] = rep.update_sequence;
  j["kicks"] = !rep.kicks_in_scenario ? "none in the scenario"
               : rep.kicks_kept       ? "kept, each removed from the tick it lands in"
                                      : "switched off for the identification";
  j["wind_max_force_N"] = rep.wind_max_force_N;
  j["controller_robust"] = rep.robust;
  j["controller_w_bar_max_m"] = rep.w_bar_max_m;
  j["method"] =
      "e = x_meas(k+) - (A x_meas(k) + B u_k), (A, B) = discretize(model, (k+ - k) tick), per "
      "vehicle update k and its "
      "next update k+, per axis; |e| quantiles by nearest rank; regular = no fallback at k nor at "
      "the update before";
  nlohmann::json vs = nlohmann::json::array();
  for (const auto& v : rep.vehicles) {
    nlohmann::json x;
    x["name"] = v.name;
    x["preset"] = v.preset;
    x["model_kp_per_s2"] = v.model.kp_per_s2;
    x["model_kd_per_s"] = v.model.kd_per_s;
    x["autopilot_kp_per_s2"] = {v.autopilot_kp_per_s2.x(), v.autopilot_kp_per_s2.y(),
                                v.autopilot_kp_per_s2.z()};
    x["autopilot_kd_per_s"] = {v.autopilot_kd_per_s.x(), v.autopilot_kd_per_s.y(),
                               v.autopilot_kd_per_s.z()};
    x["autopilot_max_accel_mps2"] = v.autopilot_max_accel_mps2;
    x["updates"] = v.updates;
    x["residual_updates"] = v.residual_updates;
    vs.push_back(x);
  }
  j["vehicles"] = vs;
  j["run"] = {{"solves", rep.solves},
              {"infeasible_solves", rep.infeasible_solves},
              {"fallbacks", rep.fallbacks},
              {"schedule_mismatches", rep.schedule_mismatches},
              {"trajectory_hash", rep.trajectory_hash}};
  j["quantiles"] = {0.5, 0.9, 0.99, 1.0};
  nlohmann::json reg = nlohmann::json::array(), nf = nlohmann::json::array();
  for (const auto& g : rep.regular) reg.push_back(group_json(g));
  for (const auto& g : rep.near_fallback) nf.push_back(group_json(g));
  j["regular"] = reg;
  j["near_fallback"] = nf;
  nlohmann::json w;
  w["safety_factor"] = rep.safety_factor;
  w["max_regular"] = box_json(rep.max_regular);
  w["suggested"] = box_json(rep.suggested_w);
  w["suggested_with_fallback"] = box_json(rep.suggested_w_with_fallback);
  nlohmann::json pp = nlohmann::json::object();
  for (const auto& [name, b] : rep.suggested_w_per_preset) pp[name] = box_json(b);
  w["suggested_per_preset"] = pp;
  j["w_box"] = w;
  return j.dump(1) + "\n";
}

std::string identify_csv(const IdentifyReport& rep) {
  std::ostringstream o;
  o << "vehicle,name,preset,tick,time_s,step_ticks,step_s,axis,e_p_m,e_v_mps,a_cmd_mps2,a_prev_"
       "mps2,fallback,"
       "after_fallback\n";
  for (const auto& r : rep.residuals) {
    const auto& v = rep.vehicles[static_cast<size_t>(r.vehicle)];
    o << r.vehicle << ',' << v.name << ',' << v.preset << ',' << r.tick << ','
      << csv_num(static_cast<double>(r.tick) * rep.tick_s) << ',' << r.gap_ticks << ','
      << csv_num(static_cast<double>(r.gap_ticks) * rep.tick_s) << ',' << kAxis[r.axis] << ','
      << csv_num(r.position_m) << ',' << csv_num(r.velocity_mps) << ','
      << csv_num(r.command_accel_mps2) << ',' << csv_num(r.previous_accel_mps2) << ','
      << (r.fallback ? 1 : 0) << ',' << (r.after_fallback ? 1 : 0) << '\n';
  }
  return o.str();
}

std::string identify_table(const IdentifyReport& rep) {
  std::ostringstream o;
  std::string label = rep.scenario + (rep.variant.empty() ? "" : " [" + rep.variant + "]");
  o << "identify " << label << ", seed " << rep.seed << ": " << rep.vehicles.size()
    << " vehicle(s), " << rep.scheme << " σ = (" << rep.update_sequence
    << "), τ = " << fmt("%g", rep.tick_s) << " s; kicks "
    << (!rep.kicks_in_scenario ? "none"
        : rep.kicks_kept       ? "kept (removed from the residual)"
                               : "switched off")
    << ", wind "
    << (rep.wind_max_force_N > 0 ? fmt("%g N", rep.wind_max_force_N) : std::string("none")) << "\n";
  for (const auto& v : rep.vehicles)
    o << "  " << v.name << " (" << v.preset << "): model k_p " << fmt("%g", v.model.kp_per_s2)
      << ", k_d " << fmt("%g", v.model.kd_per_s)
      << (v.model.has_lag() ? ", lag " + fmt("%g", v.model.lag_s) + " s" : std::string())
      << (v.model.has_feedback()
              ? ", tube K (" + fmt("%g", v.model.feedback_p) + ", " +
                    fmt("%g", v.model.feedback_v) + ", " + fmt("%g", v.model.feedback_a) +
                    ") per tick: residuals of the closed loop over each update step"
              : std::string())
      << "; autopilot k_p " << fmt("%g", v.autopilot_kp_per_s2.x()) << ", k_d "
      << fmt("%g", v.autopilot_kd_per_s.x()) << ", |a| ≤ " << fmt("%g", v.autopilot_max_accel_mps2)
      << " m/s²; " << v.residual_updates << " residual updates\n";
  o << "  run: " << rep.solves << " solves, " << rep.infeasible_solves << " infeasible, "
    << rep.fallbacks << " fallbacks; trajectory hash " << rep.trajectory_hash << "\n";
  if (rep.wind_max_force_N <= 0 && !rep.kicks_kept)
    o << "  note: no wind and the kicks off: nothing in this run is random, every seed flies the "
         "same\n";
  if (rep.schedule_mismatches > 0)
    o << "  note: " << rep.schedule_mismatches
      << " update(s) came after a gap other than the initial σ's step (the actual gap was used)\n";
  o << "\none-step residual |e| = |x_meas(k⁺) − (A x_k + B u_k)|, regular updates (no fallback at "
       "k or the update "
       "before):\n\n";
  table_rows(o, rep.regular);
  if (!rep.near_fallback.empty()) {
    o << "\nupdates at or right after a fallback (" << rep.fallbacks << " fallbacks):\n\n";
    table_rows(o, rep.near_fallback);
  }
  o << "\nmax over the regular updates:      " << box_text(rep.max_regular) << "\n";
  o << "suggested W box (× " << fmt("%g", rep.safety_factor)
    << "):        " << box_text(rep.suggested_w) << "\n";
  if (!rep.near_fallback.empty())
    o << "with the fallback updates (× " << fmt("%g", rep.safety_factor)
      << "): " << box_text(rep.suggested_w_with_fallback) << "\n";
  if (rep.robust)
    o << "the controller assumes: "
      << (rep.w_description.empty() ? "|w| ≤ " + fmt("%g", rep.w_bar_max_m) + " m per component"
                                    : rep.w_description)
      << "\n";
  return o.str();
}

void prepare_identify_dir(const std::filesystem::path& dir) {
  std::error_code ec;
  if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
    throw skein::InputError("output folder " + dir.string() + ": exists and is not a folder");
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw skein::InputError("output folder " + dir.string() +
                            ": cannot create it: " + ec.message());
  // writable? (a run of minutes should not end in "cannot write")
  const auto probe = dir / "identify.json.tmp";
  {
    std::ofstream f(probe, std::ios::binary | std::ios::trunc);
    if (!f) throw skein::InputError("output folder " + dir.string() + ": not writable");
  }
  std::filesystem::remove(probe, ec);
}

void write_identify(const IdentifyReport& report, const std::filesystem::path& dir) {
  write_atomically(dir / "identify.json", identify_json(report));
  write_atomically(dir / "identify.csv", identify_csv(report));
}

}  // namespace skein::cosim
