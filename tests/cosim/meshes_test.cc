// Meshes as users have them, end to end (issue 24): the gate file's three bodies keep the opening
// open (and its hull closes it), the FCL ground truth on the pieces equals an exact point-to-
// triangle distance to the authored mesh, a 10 000-face sphere in case 6 flies with the bounded
// controller polytope, and a stop request during a large load or a long solve leaves a valid
// summary within 2 s. The 20-seed and 100-seed campaigns are in docs/results.md "Large meshes"
// and "The gate".
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cosim/cosim.h"
#include "cosim/run.h"
#include "cosim/scenario.h"
#include "geometry/mesh.h"
#include "tests/cli_support.h"
#include "tests/cosim/scenario_test_support.h"
#include "tests/cosim/summary_support.h"
#include "tests/mesh_support.h"

namespace fs = std::filesystem;
using namespace skein::cosim;

namespace {

const fs::path kRepo = SKEIN_SOURCE_DIR;

// The first trajectory sample of `vehicle` at or past x = x0 (world frame).
Eigen::Vector3d crossing(const CoSimulation& sim, int vehicle, double x0) {
  for (const auto& s : sim.trajectory()) {
    const Eigen::Vector3d& p = s.states[static_cast<std::size_t>(vehicle)].position_W_m;
    if (p.x() >= x0) return p;
  }
  return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) out.push_back(f);
  return out;
}

void write_uv_sphere(const fs::path& file, int rings, int segments) {
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<int, 3>> t;
  skein::test::uv_sphere(rings, segments, v, t);
  skein::test::write_binary_stl(file, v, t);
}

}  // namespace

// The gate as three bodies in one file (gate.yaml), as one fused non-convex surface cut into
// three exact convex pieces (gate_fused.yaml, geometry/decompose.h), and a ring gate, one curved
// surface that no exact decomposition within the limit exists for, flown as 32 convex pieces that
// contain it while the ground truth checks the ring itself (ring_gate.yaml): the same checks.
struct GateFile {
  const char* scenario;
  const char* mesh;
  std::size_t pieces;
  bool ring;  // the opening is the disc of radius 2.25 m about (y, z) = (0, 2.75)
};
const GateFile kGates[] = {{"scenarios/gate.yaml", "assets/gate.obj", 3, false},
                           {"scenarios/gate_fused.yaml", "assets/gate_fused.obj", 3, false},
                           {"scenarios/ring_gate.yaml", "assets/ring_gate.obj", 32, true}};

// Where a vehicle crossing the gate's plane at p went: through the opening, or round the hull.
bool in_opening(const GateFile& g, const Eigen::Vector3d& p) {
  if (g.ring) return std::hypot(p.y(), p.z() - 2.75) < 2.25;
  return std::abs(p.y()) < 2.5 && p.z() < 4.5;
}
bool outside_hull(const GateFile& g, const Eigen::Vector3d& p) {
  if (g.ring) return std::hypot(p.y(), p.z() - 2.75) > 2.75;
  return std::abs(p.y()) > 3.0 || p.z() > 5.0;
}

TEST(Gate, TheFormationFliesThroughTheOpeningAndTheHullClosesIt) {
  for (const GateFile& g : kGates)
    for (int seed = 1; seed <= 10; ++seed) {
      SCOPED_TRACE(std::string(g.scenario) + " seed " + std::to_string(seed));
      LoadOptions lo;
      lo.seed = static_cast<uint64_t>(seed);
      Scenario s = load_scenario(kRepo / g.scenario, lo);
      // the file's three bodies, the fused body's 3 pieces, or the ring's 32
      ASSERT_EQ(s.obstacles.size(), g.pieces);
      EXPECT_EQ(s.obstacles[0].piece_of, g.ring ? "ring" : "gate");
      for (const auto& o : s.obstacles) EXPECT_EQ(o.bevel_faces, g.ring);
      CoSimulation sim(s);
      const RunMetrics m = sim.run();
      EXPECT_EQ(m.collisions, 0);
      EXPECT_TRUE(m.crashes.empty());
      EXPECT_TRUE(m.all_targets_reached);
      // every vehicle crosses the gate's plane inside the opening
      for (int v = 0; v < 3; ++v) {
        const Eigen::Vector3d p = crossing(sim, v, 8.0);
        EXPECT_TRUE(in_opening(g, p)) << v << ": " << p.transpose();
      }
    }
  for (const GateFile& g : kGates)
    for (int seed = 1; seed <= 5; ++seed) {
      SCOPED_TRACE(std::string(g.scenario) + " hulled, seed " + std::to_string(seed));
      LoadOptions lo;
      lo.seed = static_cast<uint64_t>(seed);
      lo.variant = "hulled";
      Scenario s = load_scenario(kRepo / g.scenario, lo);
      ASSERT_EQ(s.obstacles.size(), 1u);
      CoSimulation sim(s);
      const RunMetrics m = sim.run();
      EXPECT_EQ(m.collisions, 0);
      EXPECT_TRUE(m.all_targets_reached);
      // the hull (gates: |y| <= 3, z <= 5; the ring's: a disc of radius 2.75 m): the leader goes
      // round or over it
      const Eigen::Vector3d p = crossing(sim, 0, 8.0);
      EXPECT_TRUE(outside_hull(g, p)) << p.transpose();
    }
}

// For the fused gate this is the decomposition's exactness seen from the run: the pieces' FCL
// clearances, minimised, equal the exact signed distance to the one authored surface; for the
// ring, whose pieces contain it, it is the ground truth checking each piece's exact part (the
// parts partition the ring) instead of the piece.
TEST(Gate, GroundTruthOnThePiecesIsTheExactDistanceToTheAuthoredMesh) {
  for (const GateFile& g : kGates) {
    SCOPED_TRACE(g.scenario);
    const fs::path out = skein::test::scratch_dir("meshes_gate_gt");
    LoadOptions lo;
    lo.seed = 3;
    Scenario s = load_scenario(kRepo / g.scenario, lo);
    s.outputs.trajectory_every_steps = 4;
    RunOptions ro;
    ro.out_dir = out;
    ro.overwrite = true;
    ro.render = false;
    ro.quiet = true;
    run_scenario(s, ro);
    // the authored triangles, as the file holds them, placed at the obstacle's position
    skein::geometry::MeshLoadOptions mo;
    mo.make_convex = false;
    const skein::geometry::TriangleMesh raw =
        skein::geometry::load_mesh((kRepo / g.mesh).string(), mo).source_mesh;
    const Eigen::Vector3d at = s.obstacles[0].position_m;
    // positions per (step, vehicle)
    std::map<std::pair<long, int>, Eigen::Vector3d> pos;
    {
      std::ifstream f(out / "trajectory.csv");
      std::string line;
      std::getline(f, line);
      while (std::getline(f, line)) {
        const auto c = split(line);
        pos[{std::stol(c[0]), std::stoi(c[2])}] =
            Eigen::Vector3d(std::stod(c[4]), std::stod(c[5]), std::stod(c[6]));
      }
    }
    std::ifstream f(out / "clearances.csv");
    std::string line;
    std::getline(f, line);
    const auto header = split(line);
    std::vector<std::size_t> obstacle_cols;
    for (std::size_t k = 0; k < header.size(); ++k)
      if (header[k].rfind("obstacle", 0) == 0) obstacle_cols.push_back(k);
    ASSERT_EQ(obstacle_cols.size(), g.pieces);
    std::mt19937_64 rng(5);
    long compared = 0, beyond = 0;
    while (std::getline(f, line)) {
      const auto c = split(line);
      const int v = std::stoi(c[2]);
      const auto it = pos.find({std::stol(c[0]), v});
      ASSERT_NE(it, pos.end()) << line;
      double fcl = std::numeric_limits<double>::infinity();
      for (std::size_t k : obstacle_cols) fcl = std::min(fcl, std::stod(c[k]));
      const double exact = skein::test::signed_distance_to_solid(raw.vertices_m, raw.triangles,
                                                                 it->second - at, rng) -
                           s.vehicles[static_cast<std::size_t>(v)].radius_m;
      // a piece is logged while the vehicle is within kClearanceLogRange_m of its box, so
      // within that range of the surface every piece that could be nearest is: the minimum is
      // the distance to the surface; further out it is over some pieces (or none), never less
      if (exact < kClearanceLogRange_m) {
        EXPECT_NEAR(fcl, exact, 1e-6) << line;
        ++compared;
      } else {
        EXPECT_GE(fcl, exact - 1e-6) << line;
        ++beyond;
      }
    }
    EXPECT_GT(compared, 100);  // the samples near the gate, where it matters
    std::printf("  %s: %ld samples compared, %ld beyond the logged range\n", g.scenario, compared,
                beyond);
  }
}

// How the ring is loaded: by default (and as `pieces: approximate`) 32 convex pieces that contain
// it, each with its exact part for the ground truth where that part is not convex, a warning that
// says why and what it gives away; `pieces: decompose` refuses it by file, count and limit.
TEST(RingGate, LoadsAsPiecesThatContainItWithTheirExactPartsOrIsRefusedWhenExactIsAsked) {
  for (const char* pieces : {"", "approximate"}) {
    SCOPED_TRACE(std::string("pieces: ") + pieces);
    LoadOptions lo;
    if (*pieces) lo.overrides = {std::string("obstacles.0.pieces=") + pieces};
    const Scenario s = load_scenario(kRepo / "scenarios/ring_gate.yaml", lo);
    ASSERT_EQ(s.obstacles.size(), 32u);
    int with_part = 0;
    for (const auto& o : s.obstacles) {
      EXPECT_EQ(o.piece_of, "ring");
      EXPECT_TRUE(o.bevel_faces);
      if (!o.exact_part_W) continue;
      ++with_part;
      // the part lies inside its piece
      for (const auto& v : o.exact_part_W->vertices_m)
        EXPECT_LE((o.polytope_W->A() * v - o.polytope_W->b()).maxCoeff(), 1e-9);
    }
    EXPECT_GT(with_part, 16);
    ASSERT_FALSE(s.obstacles[0].mesh_warnings.empty());
    const std::string w = s.obstacles[0].mesh_warnings.back();
    EXPECT_NE(w.find("obstacle 'ring' (file ring_gate.obj)"), std::string::npos) << w;
    EXPECT_NE(w.find("the limit is 32 (max_pieces)"), std::string::npos) << w;
    EXPECT_NE(w.find("flown as 32 convex pieces that contain it"), std::string::npos) << w;
    EXPECT_NE(w.find("its convex hull would be +285"), std::string::npos) << w;
    EXPECT_NE(s.obstacles[0].decomposition.find("32 convex pieces that contain it, not all exact"),
              std::string::npos)
        << s.obstacles[0].decomposition;
  }
  LoadOptions lo;
  lo.overrides = {"obstacles.0.pieces=decompose"};
  try {
    load_scenario(kRepo / "scenarios/ring_gate.yaml", lo);
    ADD_FAILURE()
        << "pieces: decompose accepted a ring no exact decomposition within 32 exists for";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("ring_gate.obj"), std::string::npos) << m;
    EXPECT_NE(m.find("the limit is 32 (max_pieces)"), std::string::npos) << m;
  }
}

// concavity_m: the approximation stops cutting where a piece lies within it of the ring (in the
// world: a scaled obstacle's threshold is taken in the file's units through its largest scale
// factor), says so, and the cache keeps the two apart.
TEST(RingGate, ConcavityKeepsShallowPocketsAsHullsAndSaysHowDeep) {
  auto cache = std::make_shared<MeshCache>();
  LoadOptions lo;
  lo.mesh_cache = cache;
  lo.overrides = {"obstacles.0.concavity_m=0.3"};
  const Scenario s = load_scenario(kRepo / "scenarios/ring_gate.yaml", lo);
  EXPECT_LT(s.obstacles.size(), 32u);
  EXPECT_GE(s.obstacles.size(), 4u);
  ASSERT_FALSE(s.obstacles[0].mesh_warnings.empty());
  const std::string w = s.obstacles[0].mesh_warnings.back();
  EXPECT_NE(w.find("pockets at most ~"), std::string::npos) << w;
  EXPECT_NE(w.find("(concavity_m 0.3 m)"), std::string::npos) << w;
  // the opening's centre is clear of every piece by more than the ring's 2.25 m less the
  // threshold, and every piece's part is inside it
  const Eigen::Vector3d centre(8, 0, 2.75);
  for (const auto& o : s.obstacles) {
    EXPECT_GT((o.polytope_W->A() * centre - o.polytope_W->b()).maxCoeff(), 2.25 - 0.3 - 0.14)
        << o.name;
    if (!o.exact_part_W) continue;
    for (const auto& v : o.exact_part_W->vertices_m)
      EXPECT_LE((o.polytope_W->A() * v - o.polytope_W->b()).maxCoeff(), 1e-9);
  }
  // scaled 2×: the same world threshold is half as deep in the file, so more pieces
  lo.overrides = {"obstacles.0.concavity_m=0.3", "obstacles.0.scale=2",
                  "obstacles.0.position_m=[8, 0, -2.75]"};
  const Scenario big = load_scenario(kRepo / "scenarios/ring_gate.yaml", lo);
  EXPECT_GT(big.obstacles.size(), s.obstacles.size());
  // the file as written, at 0.3 and at 0.15 (in the file: 0.3 / 2) are three entries, and the
  // hulled variant one for all three (it does not read concavity_m)
  EXPECT_EQ(cache->size(), 4u);
  // a threshold above the ring's own pocket (its hull's farthest point, the centre, is 2.25 m
  // away): not cut at all, its hull, and the warning says why
  lo.overrides = {"obstacles.0.concavity_m=3"};
  const Scenario hulled = load_scenario(kRepo / "scenarios/ring_gate.yaml", lo);
  ASSERT_EQ(hulled.obstacles.size(), 1u);
  ASSERT_FALSE(hulled.obstacles[0].mesh_warnings.empty());
  EXPECT_NE(hulled.obstacles[0].mesh_warnings.back().find("so it was not cut"), std::string::npos)
      << hulled.obstacles[0].mesh_warnings.back();
  EXPECT_EQ(cache->size(), 5u);
  // without it (the default 0): the 32 pieces, the entry of the file as written
  lo.overrides = {};
  EXPECT_EQ(load_scenario(kRepo / "scenarios/ring_gate.yaml", lo).obstacles.size(), 32u);
  EXPECT_EQ(cache->size(), 5u);
}

// LoadOptions::mesh_cache: the base, the variants and the overrides of one load, the variants of
// `skein check` and a sweep's grid points share one load of each mesh file per piece options; the
// same pieces come back; a file changed on disk, or other piece options, are loaded again.
TEST(MeshCache, OneLoadPerFileAndOptionsTheSamePiecesAndAChangedFileIsReadAgain) {
  const fs::path d = skein::test::scratch_dir("mesh_cache");
  fs::copy_file(kRepo / "assets/ring_gate.obj", d / "ring.obj");
  auto cache = std::make_shared<MeshCache>();
  LoadOptions lo;
  lo.mesh_cache = cache;
  lo.overrides = {"obstacles.0.mesh=" + (d / "ring.obj").string()};
  const Scenario a = load_scenario(kRepo / "scenarios/ring_gate.yaml", lo);
  // the file as written (assets/ring_gate.obj), its variant `hulled` (the same file as a hull)
  // and the override (the copy): three entries, each read once
  const std::size_t n = cache->size();
  EXPECT_EQ(n, 3u);
  const Scenario b = load_scenario(kRepo / "scenarios/ring_gate.yaml", lo);
  EXPECT_EQ(cache->size(), n);
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (std::size_t k = 0; k < a.obstacles.size(); ++k) {
    EXPECT_EQ(a.obstacles[k].polytope_W->A(), b.obstacles[k].polytope_W->A());
    EXPECT_EQ(a.obstacles[k].polytope_W->b(), b.obstacles[k].polytope_W->b());
    EXPECT_EQ(a.obstacles[k].mesh_warnings, b.obstacles[k].mesh_warnings);
  }
  // the copy under the hulled variant: other piece options, another entry
  lo.variant = "hulled";
  EXPECT_EQ(load_scenario(kRepo / "scenarios/ring_gate.yaml", lo).obstacles.size(), 1u);
  EXPECT_EQ(cache->size(), n + 1);
  // the copy rewritten (a hexagonal prism now, one convex piece): read again
  lo.variant = "";
  fs::copy_file(kRepo / "assets/hex_prism.obj", d / "ring.obj",
                fs::copy_options::overwrite_existing);
  fs::last_write_time(d / "ring.obj",
                      fs::last_write_time(d / "ring.obj") + std::chrono::seconds(5));
  EXPECT_EQ(load_scenario(kRepo / "scenarios/ring_gate.yaml", lo).obstacles.size(), 1u);
  EXPECT_EQ(cache->size(), n + 2);
  fs::remove_all(d);
}

TEST(LargeMeshes, ATenThousandFaceSphereInCase6FliesCleanWithTheBoundedPolytope) {
  const fs::path d = skein::test::scratch_dir("meshes_sphere");
  write_uv_sphere(d / "sphere.stl", 50, 100);  // 9 900 triangles
  for (int seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    LoadOptions lo;
    lo.seed = static_cast<uint64_t>(seed);
    lo.overrides = {"obstacles.0.mesh=" + (d / "sphere.stl").string()};
    Scenario s = load_scenario(kRepo / "scenarios/case6.yaml", lo);
    ASSERT_GT(s.obstacles[0].polytope_W->num_faces(), 9000);
    const auto spec = s.controller_obstacle(0);
    ASSERT_TRUE(spec.bounded);
    EXPECT_LE(spec.A.rows(), s.controller.obstacle_max_faces);
    CoSimulation sim(s);
    const RunMetrics m = sim.run();
    EXPECT_EQ(m.collisions, 0);
    EXPECT_TRUE(m.crashes.empty());
    EXPECT_TRUE(m.all_targets_reached);
  }
}

// SIGTERM while a 1 M-triangle file loads and while a long solve runs: exit 130 and a valid
// summary, marked interrupted, within 2 s of the signal.
TEST(StopRequests, SigtermDuringALargeLoadAndALongSolveWritesTheSummaryWithinTwoSeconds) {
  const fs::path d = skein::test::scratch_dir("meshes_stop");
  write_uv_sphere(d / "big.stl", 500, 1000);  // 998 000 triangles, 50 MB
  struct Stage {
    std::string name, sets, wait_for;
    double after_s;
  };
  const std::vector<Stage> stages = {
      {"load", "--set obstacles.0.mesh='" + (d / "big.stl").string() + "'", "", 1.0},
      // N = 30 in 3D: each solve takes seconds (node limit lifted); the signal lands in one
      {"solve",
       "--set controller.horizon=30 --set controller.solver.node_limit=100000000 "
       "--set duration_s=2 --set success.targets.0.deadline_s=2",
       "solves.csv", 1.5},
  };
  for (const Stage& st : stages) {
    SCOPED_TRACE(st.name);
    const fs::path out = d / ("out_" + st.name);
    fs::remove_all(out);
    const std::string wait = st.wait_for.empty() ? ""
                                                 : "for i in $(seq 1200); do [ -e '" +
                                                       (out / st.wait_for).string() +
                                                       "' ] && break; sleep 0.05; done; ";
    // the time from the signal to the exit, measured by the shell (date +%s%N, nanoseconds)
    const std::string cmd = "'" + std::string(SKEIN_EXECUTABLE) + "' run '" +
                            (kRepo / "scenarios/case6.yaml").string() + "' " + st.sets +
                            " --no-render --quiet --out '" + out.string() +
                            "' > /dev/null 2>&1 & pid=$!; " + wait + "sleep " +
                            std::to_string(st.after_s) +
                            "; t0=$(date +%s%N); kill -TERM $pid; wait $pid; rc=$?; "
                            "t1=$(date +%s%N); echo $rc $(( (t1 - t0) / 1000000 ))";
    const auto r = skein::test::run_shell(cmd);
    int rc = -1;
    long ms = -1;
    std::istringstream(r.out) >> rc >> ms;
    EXPECT_EQ(rc, 130) << r.out;
    EXPECT_GE(ms, 0) << r.out;
    EXPECT_LT(ms, 2000) << r.out;
    const auto j = skein::test::read_summary(out);
    EXPECT_EQ(j["interrupted"], true) << j.dump();
    EXPECT_EQ(j["success"], false);
  }
}

// A body that cannot be cut into exact convex pieces, with no room for an approximation either
// (the ring gate with max_pieces 1), is flown as its convex hull by default, with a warning that
// says why — a mesh users have always loads — and refused when `pieces: decompose` is written (the
// refusal names the file and why). With room (the default 32) it is the approximate pieces
// (RingGate.*).
TEST(Decomposition, ABodyThatCannotBeCutIsHulledByDefaultAndRefusedWhenDecomposeIsWritten) {
  const fs::path tiny = kRepo / "tools/hostile_inputs/cases/tiny.yaml";
  const std::vector<std::string> ring = {"obstacles.0.mesh=ring_gate.obj",
                                         "obstacles.0.position_m=[4, 0, 0]",
                                         "obstacles.0.max_pieces=1"};
  LoadOptions lo;
  lo.overrides = ring;
  const Scenario s = load_scenario(tiny, lo);
  ASSERT_EQ(s.obstacles.size(), 1u);  // one hull, not pieces
  EXPECT_FALSE(s.obstacles[0].exact_part_W);
  std::string warnings;
  for (const std::string& w : s.obstacles[0].mesh_warnings) warnings += w + "\n";
  EXPECT_NE(warnings.find("replaced by its convex hull"), std::string::npos) << warnings;
  EXPECT_NE(warnings.find("not cut into exact convex pieces"), std::string::npos) << warnings;
  lo.overrides.push_back("obstacles.0.pieces=decompose");
  try {
    (void)load_scenario(tiny, lo);
    ADD_FAILURE() << "pieces: decompose accepted a body it cannot cut";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("ring_gate.obj"), std::string::npos) << m;
    EXPECT_NE(m.find("pieces: hull"), std::string::npos) << m;
  }
  // the fused gate is cut exactly under the default and under decompose: 3 pieces either way
  for (const bool written : {false, true}) {
    LoadOptions g;
    if (written) g.overrides.push_back("obstacles.0.pieces=decompose");
    EXPECT_EQ(load_scenario(kRepo / "scenarios/gate_fused.yaml", g).obstacles.size(), 3u)
        << "written " << written;
  }
}
