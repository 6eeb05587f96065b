// Internal to cosim/ (not installed): the run's logs as they grow, what run.h's files hold
// (trajectory.csv, events.jsonl, solves.csv, commands.csv, disturbances.csv, clearances.csv) and
// CoSimulation's accessors return. Appended to by the loop, never rewritten.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "controller/formation_controller.h"
#include "cosim/cosim.h"
#include "cosim/scenario.h"
#include "geometry/ground_truth.h"

namespace skein::cosim {

struct LogSink {
  std::vector<TrajectorySample> trajectory;  // decimated, plus the last step
  std::vector<RunEvent> events;
  std::vector<SolveLogRow> solves;
  std::vector<CommandLogRow> commands;
  std::vector<KickLogRow> kicks;
  std::vector<ClearanceLogRow> clearances;  // one row per vehicle per trajectory sample
  std::vector<PlanLogRow> plans;            // every new plan of a solve with a solution

  void add_event(int64_t physics_step, double time_s, RunEventKind kind, int vehicle,
                 const std::string& detail, int other = -1);
  // the start of an FCL contact episode, its bodies named by the scenario
  void add_collision(const Scenario& sc, const geometry::CollisionEvent& c);
  // one of the controller's solves as a row of solves.csv
  void add_solve(const controller::SolveRecord& s);
  // the plan a solve at `tick` produced, lifted to the world frame (planar: at altitude_m)
  void add_plan(const Scenario& sc, int64_t tick, const controller::Plan& plan);
};

}  // namespace skein::cosim
