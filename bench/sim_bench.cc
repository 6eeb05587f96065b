// Vehicle-steps per second of sim::World: N quadrotors, each with its PD autopilot in the loop,
// motors, drag and wind, stepped at 400 Hz on one thread. Target (issue 2): >= 300 000
// vehicle-steps/s at 10 vehicles. Results and the command: docs/benchmarks/sim.md; the solid
// world's effects (BM_WorldStepSolid, issue 13) and the aerodynamic interaction's
// (BM_WorldStepAero, issue 13 part 2): docs/benchmarks.md 2026-12-16.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "sim/world.h"

namespace {

using skein::sim::AutopilotParams;
using skein::sim::QuadrotorParams;
using skein::sim::Setpoint;
using skein::sim::WindParams;
using skein::sim::World;
using skein::sim::WorldParams;

// N vehicles on a grid 1 m apart (odd ones `odd_dz_m` higher), each flying towards a setpoint 1 m
// away (so the autopilot does real work: tilting, mixing), with `wind`.
void add_fleet(World& world, int n, const WindParams& wind, double odd_dz_m = 0.0) {
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p(i % side, i / side, 1.0 + odd_dz_m * (i % 2));
    world.add_vehicle(QuadrotorParams{}, AutopilotParams{}, p, 0.0, wind);
    Setpoint sp;
    sp.position_W_m = p + Eigen::Vector3d(1.0, -0.5, 0.3);
    sp.yaw_rad = 0.5;
    world.set_setpoint(i, sp);
  }
}

World make_world(int n) {
  World world(WorldParams{1.0 / 400.0, 9.81, 1});
  add_fleet(world, n, WindParams{0.002, 0.5});
  return world;
}

// The timed loop of every benchmark here: one world step per iteration, after_step(world) after
// each (a template, so nothing is added when it is empty), and every 4 s of simulated time
// everyone sent back and forth so the loop never idles at hover; items = vehicle-steps.
template <class AfterStep>
void fly_fleet(benchmark::State& state, World& world, int n, AfterStep after_step) {
  std::int64_t steps = 0;
  for (auto _ : state) {
    world.step();
    ++steps;
    after_step(world);
    if (steps % 1600 == 0) {
      for (int i = 0; i < n; ++i) {
        Setpoint sp = world.setpoint(i);
        sp.position_W_m.x() += (steps / 1600) % 2 == 0 ? 1.0 : -1.0;
        world.set_setpoint(i, sp);
      }
    }
  }
  benchmark::DoNotOptimize(world.state(0));
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["vehicle_steps_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * n, benchmark::Counter::kIsRate);
}

void BM_WorldStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  World world = make_world(n);
  fly_fleet(state, world, n, [](const World&) {});
}
BENCHMARK(BM_WorldStep)->Arg(1)->Arg(10)->Arg(100)->Unit(benchmark::kMicrosecond);

// The solid world's cost (issue 13), same fleet and motion as BM_WorldStep. range(1) says which
// effects are on:
//   0 ghost            the world as before issue 13 (nothing collides; obstacles are FCL's only)
//   1 solid            vehicles collide with each other (broadphase pairs, contact collection)
//   2 solid + ground   the ground plane: its box covers every vehicle, so every vehicle is
//                      narrowphased against it every step
//   3 solid + walls    two static walls whose bounding boxes cover the whole fleet (diagonal
//                      slabs along x + y = -1.6 and -2.6, >= 0.7 m from every vehicle): every
//                      vehicle is narrowphased against both every step, the worst case
//   4 solid + walls + ground   everything, worst case
//   5 solid + ground + two axis-aligned walls along the fleet's outer rows, 0.25 m from them
//                      (case 3's walls run 0.3 m beside the straight paths): what a scene with
//                      obstacles costs while no vehicle is within Bullet's bounding-box margin
// Nothing touches (counter "contacts" = 0), so the trajectories are those of 0 bit for bit.
void BM_WorldStepSolid(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int effects = static_cast<int>(state.range(1));
  WorldParams params{1.0 / 400.0, 9.81, 1};
  params.solid = effects >= 1;
  World world(params);
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  if (effects == 3 || effects == 4) {
    for (double k : {-1.6, -2.6}) {
      const double t = side + 2.0;  // the slab runs from (k + t, -t) to (k - t, t), 0.2 m thick
      std::vector<Eigen::Vector3d> slab;
      for (double z : {0.0, 3.0})
        for (double e : {0.0, -0.2}) {
          slab.emplace_back(k + e + t, -t, z);
          slab.emplace_back(k + e - t, t, z);
        }
      world.add_obstacle(slab);
    }
  }
  if (effects == 5) {
    // the rows fly y in [row - 0.5, row]: walls at y in [side - 0.75, side - 0.55] and
    // [-0.75, -0.95], 3 m tall, as long as the fleet's x range
    auto wall = [&](double y0, double y1) {
      std::vector<Eigen::Vector3d> v;
      for (int k = 0; k < 8; ++k)
        v.emplace_back(k & 1 ? side + 1.0 : -1.0, k & 2 ? y1 : y0, k & 4 ? 3.0 : 0.0);
      world.add_obstacle(v);
    };
    wall(side - 0.75, side - 0.55);
    wall(-0.95, -0.75);
  }
  if (effects == 2 || effects == 4 || effects == 5) world.add_ground(0.0);
  add_fleet(world, n, WindParams{0.002, 0.5});
  std::int64_t contacts = 0;
  fly_fleet(state, world, n, [&contacts](const World& w) {
    contacts += static_cast<std::int64_t>(w.contacts().size());
  });
  state.counters["contacts"] = static_cast<double>(contacts);
}
BENCHMARK(BM_WorldStepSolid)
    ->ArgsProduct({{10, 100}, {0, 1, 2, 3, 4, 5}})
    ->ArgNames({"vehicles", "effects"})
    ->Unit(benchmark::kMicrosecond);

// The aerodynamic interaction's cost (issue 13 part 2, sim/aero.h), the fleet of BM_WorldStep in
// two layers (odd vehicles 0.5 m higher, so that half the pairs have a vehicle above the other
// and the downwash's Gaussian is evaluated, the worst case for its pair loop). range(1):
//   0 every effect off (the same layered fleet: the reference)
//   1 downwash       every pair, every step (N^2)
//   2 ground effect  Cheeseman-Bennett on every rotor (one factor per rotor per step)
//   3 turbulence     a Dryden generator per vehicle (5 Gaussian variates per step) and its drag
//   4 all three
void BM_WorldStepAero(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int effects = static_cast<int>(state.range(1));
  WorldParams params{1.0 / 400.0, 9.81, 1};
  params.downwash.enabled = effects == 1 || effects == 4;
  params.ground_effect.enabled = effects == 2 || effects == 4;
  World world(params);
  WindParams wind{0.002, 0.5};
  if (effects == 3 || effects == 4) {
    wind.turbulence.enabled = true;
    wind.turbulence.mean_wind_mps = 2.0;
    wind.turbulence.sigma_mps = Eigen::Vector3d(1.5, 1.5, 0.77);
    wind.turbulence.scale_length_m = Eigen::Vector3d(15.4, 15.4, 2.0);
  }
  add_fleet(world, n, wind, 0.5);
  fly_fleet(state, world, n, [](const World&) {});
}
BENCHMARK(BM_WorldStepAero)
    ->ArgsProduct({{10, 100}, {0, 1, 2, 3, 4}})
    ->ArgNames({"vehicles", "effects"})
    ->Unit(benchmark::kMicrosecond);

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
