// Vehicle-steps per second of sim::World: N quadrotors, each with its PD autopilot in the loop,
// motors, drag and wind, stepped at 400 Hz on one thread. Target (issue 2): >= 300 000
// vehicle-steps/s at 10 vehicles. Results and the command: docs/benchmarks/sim.md.
#include <benchmark/benchmark.h>

#include <cmath>

#include "sim/world.h"

namespace {

using skein::sim::AutopilotParams;
using skein::sim::QuadrotorParams;
using skein::sim::Setpoint;
using skein::sim::WindParams;
using skein::sim::World;
using skein::sim::WorldParams;

// N vehicles on a grid 1 m apart, each flying towards a setpoint 1 m away (so the autopilot does
// real work: tilting, mixing), with wind on.
World make_world(int n) {
  World world(WorldParams{1.0 / 400.0, 9.81, 1});
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p(i % side, i / side, 1.0);
    world.add_vehicle(QuadrotorParams{}, AutopilotParams{}, p, 0.0, WindParams{0.002, 0.5});
    Setpoint sp;
    sp.position_W_m = p + Eigen::Vector3d(1.0, -0.5, 0.3);
    sp.yaw_rad = 0.5;
    world.set_setpoint(i, sp);
  }
  return world;
}

void BM_WorldStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  World world = make_world(n);
  std::int64_t steps = 0;
  for (auto _ : state) {
    world.step();
    ++steps;
    // every 4 s of simulated time, send everyone back and forth so the loop never idles at hover
    if (steps % 1600 == 0) {
      for (int i = 0; i < n; ++i) {
        Setpoint sp = world.setpoint(i);
        sp.position_W_m.x() += (steps / 1600) % 2 == 0 ? 1.0 : -1.0;
        world.set_setpoint(i, sp);
      }
    }
  }
  benchmark::DoNotOptimize(world.state(0));
  state.SetItemsProcessed(state.iterations() * n);  // items = vehicle-steps
  state.counters["vehicle_steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * n, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_WorldStep)->Arg(1)->Arg(10)->Arg(100)->Unit(benchmark::kMicrosecond);

// The autopilot alone (one update), for the share of the step it takes.
void BM_AutopilotUpdate(benchmark::State& state) {
  const QuadrotorParams q;
  const skein::sim::Autopilot ap(q, AutopilotParams{});
  skein::sim::VehicleState s;
  s.velocity_W_mps = Eigen::Vector3d(0.3, -0.2, 0.1);
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d(1, 1, 0).normalized()));
  Setpoint sp;
  sp.position_W_m = Eigen::Vector3d(1.0, 0.5, 0.2);
  for (auto _ : state) {
    benchmark::DoNotOptimize(ap.update(s, sp));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_AutopilotUpdate)->Unit(benchmark::kNanosecond);

}  // namespace

BENCHMARK_MAIN();
