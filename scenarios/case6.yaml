# Case 6 of the paper (Sec. 6, Fig. 12): formation flight in 3D with obstacles.
# The same controller with dims = 3: positions, targets, avoidance and obstacles in x, y, z.
#
# Numbers the paper leaves out, chosen here:
#   - leader at (0, 0, 2), wingmen at (0, 1.5, 2) and (0, -1.5, 2), a V of spacing 1.5 m in the
#     horizontal plane; target (20, 0, 3.5);
#   - obstacles: two 2 m cubes at (7, 0, 2) and (13, -1, 3.5) (one on the path at start height,
#     one on the climbing path), a 1 m x 6 m x 1 m bar at (10, 0, 0.5) near the ground;
#   - workspace z in [0.5, 6]; sigma = (1, 2, 3); duration 14 s; tolerance 0.5 m, deadline 13 s;
#   - vehicle margin 0.3 m instead of 0.1 m (below); inter-sample on with N = 5 (below: before
#     the hover ingredient it gave collisions in 3D, with it the wingmen no longer cut cube2).
# Disturbances: position kicks |w|inf <= 0.01 m on x, y and z every 3 ticks from t = 0.1 s, the
# sequence drawn from the seed (`--seed N` varies it; docs/results.md sweeps seeds 1-200).
# Controller: the paper's nominal MPC with the hover terminal ingredient (the default box b = 1 m),
# NOT the robust one: the V's 1.5 m spacing (chosen here, but the case's layout) is smaller than
# d_safe + 2b for any W that contains this controller's model residual, 3D at N = 5: identified
# on the robust controller without kicks (`skein identify`) at most 0.113 m, 0.206 m/s, and that
# box alone (0.12 m, 0.21 m/s, no kicks) needs b = 0.67 m, i.e. 1.83 m between the vehicles
# (`skein check scenarios/case6.yaml --set controller.robust.enabled=true --set
# controller.terminal.hold_radius_m=0 --set controller.robust.residual_p_m=0.12 --set
# controller.robust.residual_v_mps=0.21` refuses it). So "clean at 0.01 m" is an empirical
# population result over seeds 1-200, not a guarantee, and the level is small: on the ladder
# 0.01 / 0.02 / 0.05 / 0.1 m it is the only clean one; at 0.02 m 2 of seeds 1-40 lose
# feasibility once (wingman2 at t = 4.4 s, kicked against its obstacle and acceleration rows:
# "feasible without obstacles / inter_sample / accel_rows"), the nominal controller having no
# tightening to absorb a kick. (The spacing is a free choice of this file: at 2.5 m the robust
# controller is admissible, but only up to w̄ ≈ 0.02 m with that residual box (0.03 m is refused),
# no stronger than the level here; measured once, seed 1, w̄ = 0.01 m: clean, target at 5.75 s.
# Not adopted: it changes the case's layout and buys no larger disturbance.)
# Variant robust_tube (2026-12-24, robust_design.md §9.8): robust in 3D at the file's 1.5 m, with
# the lag state and the tube K = (-1.5, -0.6), N = 9, kicks of 0.085 m: W = those kicks (the chain
# zonotope) + the residual box identified with this very W (`skein identify --variant robust_tube
# --keep-kicks`, seeds 1-20 max x 1.2 = 0.042 m, 0.161 m/s, 1.07 m/s^2; held out on 21-30 0.050,
# 0.170, 1.27), rounded up to 0.055 m, 0.19 m/s, 1.5 m/s^2; b = 0.481 m, d_safe + 2b = 1.46 m.
# w_bar 0.1 m does not fit: its own residual (0.054, 0.195, 1.54) admits at most 0.089 m here.
# The price is time: the leader arrives at about 13 s (nominal 5.4 s), hence its own duration
# (20 s) and deadline (18 s).
# Variant tube_nominal: the same kicks, the nominal MPC. Counts: docs/results.md.
# Cost-to-go weight 1 (below), chosen here for issue 10's 15 % target-time criterion (first pass,
# undisturbed: 4.69 s, so <= 5.39 s). With the default weight (2 q v_max T = 15 at N = 5, 0.3 s
# steps) the leader reached its target at 5.812 s median / 5.825 s max over seeds 1-200 (+24 %):
# the cost-to-go's graph has only the inflated cubes' corners as nodes, so its path goes round
# cube1's side (y = +3.9 m) instead of over it, and the leader slows near x = 15 where the target
# comes into view past cube2. Measured 2026-12-16 (`skein sweep scenarios/case6.yaml --seeds 1..20
# --grid controller.cost_to_go.weight=...`, the file otherwise as committed): weight 0.5 / 1 /
# 1.5 / 2 / 3 / 4 / 8 / 15 -> median / max 5.360/5.367, 5.365/5.373, 5.370/5.375, 5.373/5.815,
# 5.380/5.825, 5.815/5.825, 5.333/5.808, 5.810/5.822 s, all clean; over seeds 1-200
# (`--set controller.cost_to_go.weight=1 --seeds 1..200`): 0 collisions, 0 infeasible, 0 missed,
# 5.365 / 5.375 s (+14.4 % / +14.6 %), min clearance 0.309 m (was 0.251 m); seeds 201-600 the
# same (0 / 0 / 0, 5.365 / 5.375 s); weight 0.75 5.362 / 5.373 s and 1.25 5.367 / 5.817 s (one
# seed back in the slow mode) on seeds 1-200, all clean. The margin to 5.39 s is small (15 ms).
# Tried and not adopted (seeds 1-20 unless said): hold_radius_m 0.5 / 0.75 / 1.5 with weights
# 0.5-3: 4-5 of 20 infeasible at 0.5, 5.55-5.58 s at 0.75, 5.76-5.99 s at 1.5; horizon 4 (every
# seed infeasible), 6, 7 (5.83-5.87 s); q_target 0.25 / 0.5 (6.1-6.3 s; 0.5 every seed
# infeasible), q_target 2 / 4 (5.14-5.23 s but 1-4 of 20 infeasible at 2); r 0.02 with weight 4:
# 5.085 / 5.093 s, clean on seeds 1-200, but its neighbours are not (r 0.015 with weight 5 or 6:
# 4 of 20 infeasible; r 0.01 with weight 4: 13 of 20; r 0.05 with weight 1: 4 of 20, wingman2 at
# 4.1 s against cube2), so the paper's weights are kept.
name: case6
description: 3D formation flight (V of three) past cubes to (20, 0, 3.5)
dims: 3
workspace: {min_m: [-5, -10, 0.5], max_m: [30, 10, 6]}
physics: {step_s: 0.0025}
duration_s: 14

# margin_m 0.3 (r_v = radius + 0.3 m): with the default 0.1 m the predicted points, 1.5 m apart,
# cut the cubes' corners down to 0.03 m true clearance (measured 16:32; 0.3 m gives 0.2 m)
vehicle_defaults: {preset: crazyflie2, detection_range_m: 3.0, margin_m: 0.3}
vehicles:
  - {name: leader,   position_m: [0, 0, 2]}
  - {name: wingman1, position_m: [0, 1.5, 2]}
  - {name: wingman2, position_m: [0, -1.5, 2]}

controller:
  scheme: multiplexed
  update_sequence: [leader, wingman1, wingman2]
  tick_s: 0.1
  horizon: 5   # with the hover terminal ingredient a plan must end able to hold; N = 5 (1.0 s) keeps
               # the pace (robust_design.md §2.4)
  weights: {q_target: 1.0, q_formation: 1.0, r: 0.1}
  limits: {v_max_mps: 5.0, a_max_mps2: 6.0}
  d_safe_m: 0.5
  d_com_m: 10.0
  robust: {enabled: false}
  # segments between predicted points kept clear too. Measured 2026-12-16 with the hover terminal
  # ingredient: off (N = 3) a wingman cuts cube2 between samples (FCL -0.086 m); on with N = 5:
  # 0 collisions, 0 infeasible solves, min clearance 0.27 m (before the hover ingredient, on gave
  # 1 collision + 35 infeasible solves)
  inter_sample: true
  cost_to_go: {weight: 1}   # per metre of path beyond the horizon (header: measured)
  solver: {node_limit: 2000}

obstacles:
  - {name: cube1, mesh: obstacles/cube.obj, position_m: [7, 0, 2],    scale: 2}
  - {name: cube2, mesh: obstacles/cube.obj, position_m: [13, -1, 3.5], scale: 2}
  - {name: bar,   mesh: obstacles/cube.obj, position_m: [10, 0, 0.5], scale: [1, 6, 1]}

groups:
  - {name: fleet, leader: leader, members: [wingman1, wingman2], shape: v, spacing_m: 1.5, target_m: [20, 0, 3.5]}

disturbances:
  seed: 1   # any seed: `--seed N` varies the kick sequence
  kicks: {bound_m: 0.01, axes: [x, y, z], every_ticks: 3, start_s: 0.1}

success:
  targets:
    - {vehicle: leader, position_m: [20, 0, 3.5], tolerance_m: 0.5, deadline_s: 13}
  expect_collisions: false

outputs: {video: false, fps: 30, resolution: [1280, 720], camera: perspective}

variants:
  nominal:
    description: the file as written (the nominal MPC, kicks of 0.01 m)
  robust_tube:
    description: robust in 3D with the lag state and the tube (robust_design.md §9.8)
    vehicle_defaults.model.lag_s: 0.045
    controller.horizon: 9
    controller.tube: {gain_p: -1.5, gain_v: -0.6}
    controller.robust: {enabled: true, w_bar_m: 0.085, kick_lag_ticks: 2, residual_p_m: 0.055, residual_v_mps: 0.19, residual_a_mps2: 1.5, eps: 0.0}
    controller.terminal: {hold_set: true, hold_radius_m: 0}
    disturbances.kicks.bound_m: 0.085
    # the robust plans cruise at ~1.5 m/s (robust_design.md §9.8): 2.4x the nominal's time, so a
    # longer run and deadline than the file's 13 s (the nominal's 5.4 s + margin)
    duration_s: 20
    success.targets.0.deadline_s: 18
  tube_nominal:
    description: the same kicks (w̄ = 0.085 m), the nominal MPC (W = {0}), as contrast
    disturbances.kicks.bound_m: 0.085
