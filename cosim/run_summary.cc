// summary.json (run.h): the metrics (cosim.h RunMetrics) with the scenario's identity and the
// verdict, as JSON text, and the file it is written to atomically (SummaryFile, run_internal.h).
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>

#include "cosim/run.h"
#include "cosim/run_internal.h"

namespace skein::cosim {

namespace {

nlohmann::json num(double v) {
  if (std::isfinite(v)) return v;
  return nullptr;  // JSON has no infinity: null means "none" (e.g. no vehicle pair)
}

nlohmann::json crashes_json(const Scenario& sc, const RunMetrics& m) {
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
  return {{"count", m.crashes.size()}, {"list", crash_list}};
}

// the scenario's faults: what they did (docs/cosim.md "Faults")
nlohmann::json faults_json(const Scenario& sc, const RunMetrics& m) {
  const FaultMetrics& f = m.faults;
  nlohmann::json rotors = nlohmann::json::array();
  for (const auto& r : f.rotor_failures)
    rotors.push_back({{"vehicle", sc.vehicles[static_cast<std::size_t>(r.vehicle)].name},
                      {"rotor", r.rotor},
                      {"factor", r.factor},
                      {"time_s", r.time_s}});
  return {{"count", sc.faults.size()},
          {"rotor_failures", rotors},
          {"noisy_measurements", f.noisy_measurements},
          {"radio",
           {{"broadcasts", f.broadcasts},
            {"link_sends", f.link_sends},
            {"lost", f.lost},
            {"out_of_range", f.out_of_range},
            {"delayed", f.delayed},
            {"stale_views", f.stale_views},
            {"max_stale_ticks", f.max_stale_ticks},
            {"commits", f.commits},
            {"aborts_missing", f.aborts_missing},
            {"aborts_conflict", f.aborts_conflict}}}};
}

nlohmann::json min_clearance_json(const RunMetrics& m) {
  // Every pair that came within the broadphase cutoff (exact); the far pairs' lower bounds too
  // unless there are more than kFarPairsListed of them: a fleet of 1000 has ~600 000 pairs, an
  // 86 MB summary of bounds nobody reads (`far_pairs_not_listed` counts them)
  constexpr std::size_t kFarPairsListed = 1000;
  std::size_t far = 0;
  for (const auto& p : m.pair_minima) far += p.exact ? 0 : 1;
  const bool list_far = far <= kFarPairsListed;
  nlohmann::json pairs = nlohmann::json::array();
  for (const auto& p : m.pair_minima) {
    if (!p.exact && !list_far) continue;
    pairs.push_back({{"a", p.a},
                     {"b", p.b},
                     {"min_clearance_m", num(p.min_clearance_m)},
                     {"exact", p.exact},
                     {"time_s", p.time_s}});
  }
  nlohmann::json j = {{"vehicle_vehicle_m", num(m.min_clearance_vehicle_vehicle_m)},
                      {"vehicle_obstacle_m", num(m.min_clearance_vehicle_obstacle_m)},
                      {"vehicle_vehicle_exact", m.min_clearance_vehicle_vehicle_exact},
                      {"vehicle_obstacle_exact", m.min_clearance_vehicle_obstacle_exact},
                      {"pairs", pairs},
                      {"far_pairs_not_listed", list_far ? 0 : far},
                      {"note",
                       "FCL signed clearance; pairs with exact=false never came within the "
                       "broadphase cutoff and carry a lower bound (not listed when there are more "
                       "than " +
                           std::to_string(kFarPairsListed) + " of them: far_pairs_not_listed)"}};
  return j;
}

nlohmann::json targets_json(const RunMetrics& m) {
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
  return targets;
}

// the same as numbers, and what the time-series plots (skein plot) draw their limits from
nlohmann::json tightening_json(const RunMetrics& m) {
  nlohmann::json tight = nlohmann::json::array();
  for (const auto& t : m.tightening)
    tight.push_back({{"vehicle", t.vehicle},
                     {"step_s", t.step_s},
                     {"position_margin_m", t.position_margin_m},
                     {"d_safe_tightened_m", t.d_safe_tightened_m}});
  return tight;
}

nlohmann::json vehicles_json(const Scenario& sc) {
  nlohmann::json vehicles = nlohmann::json::array();
  for (const auto& v : sc.vehicles)
    vehicles.push_back({{"name", v.name},
                        {"radius_m", v.radius_m},
                        {"margin_m", v.margin_m},
                        {"kp_per_s2", v.controller.model.kp_per_s2},
                        {"kd_per_s", v.controller.model.kd_per_s},
                        // the lag state and the tube (robust_design.md §9); 0 = off
                        {"lag_s", v.controller.model.lag_s},
                        {"tube_gain",
                         {v.controller.model.feedback_p, v.controller.model.feedback_v,
                          v.controller.model.feedback_a}}});
  return vehicles;
}

nlohmann::json obstacles_json(const Scenario& sc) {
  nlohmann::json obstacles = nlohmann::json::array();
  for (std::size_t i = 0; i < sc.obstacles.size(); ++i) {
    const ObstacleConfig& o = sc.obstacles[i];
    nlohmann::json ob = {{"name", o.name}, {"known_in_advance", o.known_in_advance}};
    // a body of a file of several (ObstacleConfig::piece_of), and the controller's bounded polytope
    if (!o.piece_of.empty()) ob["piece_of"] = o.piece_of;
    if (o.polytope_W) {
      const controller::ObstacleSpec spec = sc.controller_obstacle(i);
      if (spec.bounded)
        ob["controller_polytope"] = {{"faces", spec.bounded->faces},
                                     {"exact_faces", spec.bounded->exact_faces},
                                     {"size_added", spec.bounded->size - spec.bounded->exact_size},
                                     {"clearance_given_m", spec.bounded->clearance_given_m}};
    }
    obstacles.push_back(ob);
  }
  return obstacles;
}

}  // namespace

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
  j["crashes"] = crashes_json(sc, m);
  if (!sc.faults.empty()) j["faults"] = faults_json(sc, m);
  j["collisions"] = {{"total", m.collisions},
                     {"vehicle_obstacle", m.vehicle_obstacle_collisions},
                     {"vehicle_vehicle", m.vehicle_vehicle_collisions},
                     {"max_penetration_m", m.max_penetration_m}};
  j["min_clearance"] = min_clearance_json(m);
  j["formation_error_m"] = {{"mean", m.formation_error_mean_m},
                            {"rms", m.formation_error_rms_m},
                            {"max", m.formation_error_max_m},
                            {"final_mean", m.formation_error_final_m}};
  j["targets"] = targets_json(m);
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
  j["tightening"] = tightening_json(m);
  j["dims"] = sc.dims;
  j["tick_s"] = sc.controller.tick_s;
  j["duration_s"] = sc.duration_s;
  j["limits"] = {{"v_max_mps", num(sc.controller.limits.v_max_mps)},
                 {"a_max_mps2", num(sc.controller.limits.a_max_mps2)},
                 {"d_safe_m", sc.controller.d_safe_m},
                 {"note", "per axis (infinity norm), as the MPC bounds them; null: no bound"}};
  j["vehicles"] = vehicles_json(sc);
  j["obstacles"] = obstacles_json(sc);
  j["notes"] = notes;
  // names are validated UTF-8 at load; replace anything else rather than lose the summary
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

SummaryFile::SummaryFile(std::filesystem::path dir) : dir_(std::move(dir)) {
  // 1 MiB holds the summary of a 100-vehicle fleet with every pair's minimum clearance
  std::FILE* f = std::fopen(tmp().c_str(), "w");
  if (!f) return;
  static const std::string block(static_cast<std::size_t>(64) * 1024, ' ');
  for (int i = 0; i < 16 && std::fwrite(block.data(), 1, block.size(), f) == block.size(); ++i) {
  }
  reserved_ = std::fflush(f) == 0 && !std::ferror(f);
  std::fclose(f);
}

std::string SummaryFile::write(const std::string& text) const {
  // truncating the reservation frees its blocks for the text that follows at once
  std::FILE* f = std::fopen(tmp().c_str(), "w");
  if (!f) return std::string("cannot open ") + tmp().string() + ": " + std::strerror(errno);
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0;
  const std::string err = ok ? "" : std::strerror(errno);
  std::fclose(f);
  if (!ok) return "cannot write " + tmp().string() + ": " + err;
  std::error_code ec;
  std::filesystem::rename(tmp(), dir_ / "summary.json", ec);
  if (ec) return "cannot rename " + tmp().string() + ": " + ec.message();
  return "";
}

}  // namespace skein::cosim
