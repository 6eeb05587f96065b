// Ground-truth cost per physics step (broadphase + narrowphase + swept certificate), plus the
// kernels underneath. Targets (issue 3): 100 vehicles x 50 obstacles <= 200 us per step,
// 10 x 10 <= 20 us, one core, vehicles at 5 m/s and 400 Hz (0.0125 m per step).
//
//   cmake --build build-geometry --target bench_geometry -j1
//   ./build-geometry/bench/bench_geometry --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "geometry/ground_truth.h"
#include "geometry/line_of_sight.h"
#include "geometry/mesh.h"
#include "geometry/polytope.h"

namespace {

using namespace skein::geometry;

constexpr double kDt = 1.0 / 400.0;
constexpr double kSpeed = 5.0;

std::string asset(const std::string& n) { return std::string(SKEIN_SOURCE_DIR) + "/assets/" + n; }

// Obstacles on a jittered grid over the field, 1-3 m across, 3 m tall prisms and boxes, random
// yaw; vehicles in a square formation with 2.5 m spacing crossing the field in +x at 5 m/s with a
// gentle weave (each vehicle its own phase), 1.5 m up. The field is sized so that a fair share of
// vehicles pass within the 0.5 m cutoff of an obstacle, and some hit one (no controller here).
struct World {
  std::vector<ConvexPolytope> obstacles;
  std::vector<VehicleShape> vehicles;
  std::vector<Eigen::Vector3d> start;
  std::vector<double> phase;
};

World make_world(int nv, int no, uint64_t seed, double spacing = 2.5) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const char* names[] = {"triangle_prism.obj", "hex_prism.obj", "box.stl", "pillar.obj",
                         "rock.ply"};
  std::vector<ConvexPolytope> base;
  for (const char* n : names) base.push_back(ConvexPolytope::from_mesh(load_mesh(asset(n)).mesh));
  World w;
  const int side_v = static_cast<int>(std::ceil(std::sqrt(nv)));
  const double width = side_v * spacing;
  const int side_o = static_cast<int>(std::ceil(std::sqrt(no)));
  const double cell = std::max(4.0, width / side_o);
  for (int o = 0; o < no; ++o) {
    const int i = o % side_o, j = o / side_o;
    const double s = 1.0 + 2.0 * u(rng);
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(2 * M_PI * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    // scale x/y by s, z to 3 m: transformed() scales uniformly, so build the base at unit height
    // and place its centre at 1.5 m (a 3 m tall obstacle when s = 3; shorter ones are fine too)
    const Eigen::Vector3d c(10.0 + (i + 0.2 + 0.6 * u(rng)) * cell,
                            (j + 0.2 + 0.6 * u(rng)) * cell - 0.5 * width, 1.5);
    w.obstacles.push_back(base[o % base.size()].transformed(R, c, s));
  }
  for (int v = 0; v < nv; ++v) {
    VehicleShape s;
    s.radius_m = 0.15;
    w.vehicles.push_back(s);
    w.start.emplace_back(-(v % side_v) * spacing,
                         (v / side_v) * spacing - 0.5 * width + 0.3 * u(rng), 1.5 + 0.2 * u(rng));
    w.phase.push_back(2 * M_PI * u(rng));
  }
  return w;
}

void positions_at(const World& w, int64_t k, std::vector<Eigen::Vector3d>* p) {
  const double t = k * kDt;
  p->resize(w.start.size());
  for (std::size_t v = 0; v < w.start.size(); ++v) {
    // weave: lateral amplitude 0.5 m, period ~4 s; speed stays ~5 m/s
    (*p)[v] = w.start[v] + Eigen::Vector3d(kSpeed * t, 0.5 * std::sin(1.5 * t + w.phase[v]), 0.0);
  }
}

void BM_GroundTruthStep(benchmark::State& state) {
  const int nv = static_cast<int>(state.range(0));
  const int no = static_cast<int>(state.range(1));
  const double spacing = state.range(2) / 10.0;
  const World w = make_world(nv, no, 42, spacing);
  // precompute the trajectory so the timed loop is the checker only
  const int64_t steps = 8000;  // 20 s of flight
  std::vector<VehiclePoses> traj(steps);
  for (int64_t k = 0; k < steps; ++k) positions_at(w, k, &traj[k].positions_W_m);
  GroundTruth gt(w.obstacles, w.vehicles);
  int64_t k = 0;
  double candidates = 0, queries = 0, subdivided = 0;
  for (auto _ : state) {
    if (k == steps) {
      state.PauseTiming();
      gt = GroundTruth(w.obstacles, w.vehicles);
      k = 0;
      state.ResumeTiming();
    }
    const StepReport r = gt.step(k, k * kDt, traj[k], kDt);
    candidates += r.num_candidate_pairs;
    queries += r.num_narrowphase_queries;
    subdivided += r.num_subdivided_pairs;
    benchmark::DoNotOptimize(r.min_clearance_m);
    ++k;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["candidate_pairs"] = candidates / n;
  state.counters["narrowphase_queries"] = queries / n;
  state.counters["subdivided_pairs"] = subdivided / n;
  state.counters["events_total"] = static_cast<double>(gt.events().size());
}
// args: vehicles, obstacles, formation spacing in decimetres (25 = 2.5 m; 8 = a dense 0.8 m
// formation where every vehicle has neighbours inside the 0.5 m cutoff: a harder case)
BENCHMARK(BM_GroundTruthStep)
    ->Args({10, 10, 25})
    ->Args({100, 50, 25})
    ->Args({100, 50, 8})
    ->Unit(benchmark::kMicrosecond)
    ->Iterations(8000);

void BM_NarrowphaseSphereConvex(benchmark::State& state) {
  const auto rock = ConvexPolytope::from_mesh(load_mesh(asset("rock.ply")).mesh);
  VehicleShape s;
  s.radius_m = 0.15;
  GroundTruth gt({rock}, {s});
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::Vector3d> pts(1024);
  for (auto& p : pts) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        gt.vehicle_obstacle_clearance(0, pts[i++ & 1023], Eigen::Matrix3d::Identity(), 0));
  }
}
BENCHMARK(BM_NarrowphaseSphereConvex);

void BM_NarrowphaseBoxConvex(benchmark::State& state) {
  const auto rock = ConvexPolytope::from_mesh(load_mesh(asset("rock.ply")).mesh);
  VehicleShape s;
  s.body =
      ConvexPolytope::box(Eigen::Vector3d(-0.15, -0.1, -0.05), Eigen::Vector3d(0.15, 0.1, 0.05));
  GroundTruth gt({rock}, {s});
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::Vector3d> pts(1024);
  for (auto& p : pts) p = Eigen::Vector3d(u(rng), u(rng), u(rng));
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(gt.vehicle_obstacle_clearance(0, pts[i++ & 1023], R, 0));
}
BENCHMARK(BM_NarrowphaseBoxConvex);

void BM_LineOfSight100x50(benchmark::State& state) {
  const World w = make_world(100, 50, 42);
  std::vector<Eigen::Vector3d> p;
  positions_at(w, 1200, &p);
  for (auto _ : state) benchmark::DoNotOptimize(visibility_matrix(p, w.obstacles));
}
BENCHMARK(BM_LineOfSight100x50)->Unit(benchmark::kMicrosecond);

void BM_PolytopeFromPoints(benchmark::State& state) {
  const auto m = load_mesh(asset("rock.ply")).mesh;
  for (auto _ : state) benchmark::DoNotOptimize(ConvexPolytope::from_mesh(m).volume());
}
BENCHMARK(BM_PolytopeFromPoints)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
