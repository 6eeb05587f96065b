// Reading a run folder (docs/cosim.md "Outputs") for the exporter: what summary.json says about
// the run and its vehicles, the flown paths (trajectory.csv) and the planned ones (plans.csv).
// Every refusal is a skein::InputError naming the file, and the line and column for a CSV.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "exporter/polynomial.h"

namespace skein::exporter {

struct RunInfo {
  std::filesystem::path dir;
  std::string scenario, variant, trajectory_hash;
  int dims = 3;
  double sim_time_s = 0.0;  // how far the run got (its duration unless interrupted)
  bool interrupted = false;
  std::optional<double> v_max_mps, a_max_mps2;  // summary.json limits (per axis); none: no bound
  std::vector<std::string> vehicles;            // by index, as trajectory.csv's `vehicle` column
};

// summary.json of `dir`: the fields above, each checked (type, finiteness).
RunInfo read_run_info(const std::filesystem::path& dir);

// Every vehicle's flown path (trajectory.csv: time_s, x_m…z_m, vx_mps…vz_mps), indexed like
// RunInfo::vehicles. Each vehicle's rows must be in increasing time and reach the run's end
// (a file cut short at a line break is still refused).
std::vector<SampledPath> read_flown_paths(const RunInfo& run);

// Every vehicle's planned path from plans.csv (tick,time_s,vehicle,name,k,t_s,x_m,y_m,z_m,
// hover_box_m; one row per point k = 0..N of every solve): for each plan of the vehicle, its
// points with time_s <= t_s < the vehicle's next plan's time_s (the head of the plan that was
// flown before the next one replaced it), and the last plan's points up to the run's end,
// concatenated. Refused when plans.csv is missing (named) or a plan's points are not in
// increasing k and t_s; a vehicle without any plan (it never solved) gets an empty path.
std::vector<SampledPath> read_planned_paths(const RunInfo& run);

// Position kicks (disturbances.csv: tick,time_s,vehicle,name,wx_m,wy_m,wz_m) per vehicle: how
// many and the largest ‖w‖. The simulation applies a kick as a jump of the position
// (sim::World::apply_position_kick), so a kicked flown path is not C³ where it was kicked.
// All zero when the run folder has no disturbances.csv.
struct KickStats {
  std::size_t count = 0;
  double max_m = 0.0;
};
std::vector<KickStats> read_kicks(const RunInfo& run);

}  // namespace skein::exporter
