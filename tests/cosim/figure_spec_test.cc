// The run's figure data (cosim/run.h figure_spec): formation snapshots taken as the run passes
// outputs.snapshots_s (vehicles joined along their formation tree), time marks along the trails,
// where task events and arrivals happened; and the outputs keys refused when they make no sense.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cosim/cosim.h"
#include "cosim/run.h"
#include "cosim/scenario.h"

namespace fs = std::filesystem;
using namespace skein::cosim;

namespace {

const fs::path kRepo = SKEIN_SOURCE_DIR;

std::string load_error(const std::vector<std::string>& sets) {
  LoadOptions lo;
  lo.overrides = sets;
  try {
    load_scenario(kRepo / "scenarios/case2.yaml", lo);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(FigureSpec, SnapshotsFollowTheFormationAndEventsAreMarked) {
  LoadOptions lo;
  lo.overrides = {"outputs.snapshots_s=[3, 10]", "outputs.time_marks_s=5"};
  const Scenario sc = load_scenario(kRepo / "scenarios/case2.yaml", lo);
  ASSERT_EQ(snapshot_times(sc), (std::vector<double>{3, 10}));
  CoSimulation sim(sc);
  std::vector<skein::render::FigureSnapshot> snaps;
  const std::vector<double> times = snapshot_times(sc);
  while (sim.step()) {
    if (snaps.size() < times.size() && sim.time_s() >= times[snaps.size()] - 1e-9)
      snaps.push_back(formation_snapshot(sim));
  }
  ASSERT_EQ(snaps.size(), 2u);
  EXPECT_NEAR(snaps[0].time_s, 3.0, 1e-9);
  ASSERT_EQ(snaps[0].positions_m.size(), 5u);
  // before the split (6 s) one V of five: four links; after it {leader, w1, w2} and {w3, w4}:
  // 2 + 1 links
  EXPECT_EQ(snaps[0].links.size(), 4u);
  EXPECT_EQ(snaps[1].links.size(), 3u);
  // every link joins two vehicles of one group, and the positions are the vehicles' at that time
  for (const auto& l : snaps[1].links) EXPECT_NE(l[0], l[1]);
  // the simulation took the same snapshots itself, at the same steps
  ASSERT_EQ(sim.figure_snapshots().size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(sim.figure_snapshots()[k].time_s, snaps[k].time_s);
    EXPECT_EQ(sim.figure_snapshots()[k].positions_m, snaps[k].positions_m);
    EXPECT_EQ(sim.figure_snapshots()[k].links, snaps[k].links);
  }
  const auto spec = figure_spec(sim);
  EXPECT_EQ(spec.snapshots.size(), 2u);
  int time_marks = 0, labelled = 0, task = 0, arrivals = 0;
  for (const auto& m : spec.marks) {
    if (m.role == skein::render::FigureMark::Role::time) {
      ++time_marks;
      labelled += !m.text.empty();
    }
    if (m.role == skein::render::FigureMark::Role::task) {
      ++task;
      EXPECT_NE(m.text.find("split"), std::string::npos) << m.text;
    }
    if (m.text.find("arrives") != std::string::npos) ++arrivals;
  }
  // marks at 5, 10, ..., 30 s (the run is 32 s) on each of 5 trails, the times on the first's
  EXPECT_EQ(time_marks, 6 * 5);
  EXPECT_EQ(labelled, 6);
  EXPECT_EQ(task, 1);
  EXPECT_EQ(arrivals, 2);  // leader and wingman3 reach their targets
}

TEST(FigureSpec, DefaultsAndRefusals) {
  const Scenario sc = load_scenario(kRepo / "scenarios/case2.yaml");
  EXPECT_EQ(snapshot_times(sc), (std::vector<double>{8, 16, 24}));  // 1/4, 1/2, 3/4 of 32 s
  LoadOptions none;
  none.overrides = {"outputs.snapshots_s=[]", "outputs.time_marks_s=0"};
  EXPECT_TRUE(snapshot_times(load_scenario(kRepo / "scenarios/case2.yaml", none)).empty());
  EXPECT_NE(load_error({"outputs.snapshots_s=[-1]"}).find("outputs.snapshots_s"),
            std::string::npos);
  EXPECT_NE(load_error({"outputs.snapshots_s=[40]"}).find("[0, duration_s]"), std::string::npos);
  EXPECT_NE(load_error({"outputs.snapshots_s=7"}).find("outputs.snapshots_s"), std::string::npos);
  EXPECT_NE(load_error({"outputs.time_marks_s=-2"}).find("outputs.time_marks_s"),
            std::string::npos);
}
