# Beyond the paper (Sec. 7, P13, the solver-and-scale issue): 100 vehicles, ten 10-vehicle V
# formations in parallel lanes crossing an obstacle field, multiplexed within each group: entry k
# of the update sequence holds vehicle k of every group, so 10 vehicles solve per tick (a group
# entry: they can solve concurrently, `skein run --threads N`) and each vehicle's prediction step
# is the period, 10 ticks = 1.0 s. Used by the benchmark (docs/benchmarks/scale.md) and
# tests/cosim/fleet100_test.cc.
#
# Chosen here: lanes 20 m apart (y = -90, -70, ..., 90), each a fleet10-like V (spacing 1.5 m,
# leader at (0, y), wingmen on the V's slots behind it) flying to (45, y); per lane a hexagon
# (circumradius 1.5 m) across the left arm's path at x = 20, and in every other lane a small
# pillar across the right arm's path at x = 30 (odd lanes) or a triangle at x = 32 (even lanes),
# so every formation must bend around something. v_max 3 m/s (the 1 s prediction steps of a
# 10-entry sequence are long; at 5 m/s a step is 5 m). Disturbances on at a stated level: position
# kicks |w| <= 0.05 m on x and y every 10 ticks plus wind up to 0.002 N per vehicle (about
# 0.07 m/s^2 on a Crazyflie); the realisation varies with the seed (--seed), the level does not.
# r_v = radius + 0.2 m (margin_m): with the default 0.1 m a wingman grazed a triangle by 0.5 mm at
# 21 s (seed 1; the PD loop lags the plan by more than 0.1 m near the corner). Duration 30 s.
name: fleet100
description: Ten 10-vehicle V formations crossing an obstacle field, one vehicle of every group per update (10 solves per tick)
dims: 2
altitude_m: 1.0
workspace: {min_m: [-15, -102, 0], max_m: [60, 102, 5]}
physics: {step_s: 0.0025}
duration_s: 30

vehicle_defaults: {preset: crazyflie2, detection_range_m: 3.0, margin_m: 0.2}
vehicles:
  - {name: g0_leader, position_m: [0, -90]}
  - {name: g0_w1, position_m: [-1.5, -88.5]}
  - {name: g0_w2, position_m: [-1.5, -91.5]}
  - {name: g0_w3, position_m: [-3, -87]}
  - {name: g0_w4, position_m: [-3, -93]}
  - {name: g0_w5, position_m: [-4.5, -85.5]}
  - {name: g0_w6, position_m: [-4.5, -94.5]}
  - {name: g0_w7, position_m: [-6, -84]}
  - {name: g0_w8, position_m: [-6, -96]}
  - {name: g0_w9, position_m: [-7.5, -82.5]}
  - {name: g1_leader, position_m: [0, -70]}
  - {name: g1_w1, position_m: [-1.5, -68.5]}
  - {name: g1_w2, position_m: [-1.5, -71.5]}
  - {name: g1_w3, position_m: [-3, -67]}
  - {name: g1_w4, position_m: [-3, -73]}
  - {name: g1_w5, position_m: [-4.5, -65.5]}
  - {name: g1_w6, position_m: [-4.5, -74.5]}
  - {name: g1_w7, position_m: [-6, -64]}
  - {name: g1_w8, position_m: [-6, -76]}
  - {name: g1_w9, position_m: [-7.5, -62.5]}
  - {name: g2_leader, position_m: [0, -50]}
  - {name: g2_w1, position_m: [-1.5, -48.5]}
  - {name: g2_w2, position_m: [-1.5, -51.5]}
  - {name: g2_w3, position_m: [-3, -47]}
  - {name: g2_w4, position_m: [-3, -53]}
  - {name: g2_w5, position_m: [-4.5, -45.5]}
  - {name: g2_w6, position_m: [-4.5, -54.5]}
  - {name: g2_w7, position_m: [-6, -44]}
  - {name: g2_w8, position_m: [-6, -56]}
  - {name: g2_w9, position_m: [-7.5, -42.5]}
  - {name: g3_leader, position_m: [0, -30]}
  - {name: g3_w1, position_m: [-1.5, -28.5]}
  - {name: g3_w2, position_m: [-1.5, -31.5]}
  - {name: g3_w3, position_m: [-3, -27]}
  - {name: g3_w4, position_m: [-3, -33]}
  - {name: g3_w5, position_m: [-4.5, -25.5]}
  - {name: g3_w6, position_m: [-4.5, -34.5]}
  - {name: g3_w7, position_m: [-6, -24]}
  - {name: g3_w8, position_m: [-6, -36]}
  - {name: g3_w9, position_m: [-7.5, -22.5]}
  - {name: g4_leader, position_m: [0, -10]}
  - {name: g4_w1, position_m: [-1.5, -8.5]}
  - {name: g4_w2, position_m: [-1.5, -11.5]}
  - {name: g4_w3, position_m: [-3, -7]}
  - {name: g4_w4, position_m: [-3, -13]}
  - {name: g4_w5, position_m: [-4.5, -5.5]}
  - {name: g4_w6, position_m: [-4.5, -14.5]}
  - {name: g4_w7, position_m: [-6, -4]}
  - {name: g4_w8, position_m: [-6, -16]}
  - {name: g4_w9, position_m: [-7.5, -2.5]}
  - {name: g5_leader, position_m: [0, 10]}
  - {name: g5_w1, position_m: [-1.5, 11.5]}
  - {name: g5_w2, position_m: [-1.5, 8.5]}
  - {name: g5_w3, position_m: [-3, 13]}
  - {name: g5_w4, position_m: [-3, 7]}
  - {name: g5_w5, position_m: [-4.5, 14.5]}
  - {name: g5_w6, position_m: [-4.5, 5.5]}
  - {name: g5_w7, position_m: [-6, 16]}
  - {name: g5_w8, position_m: [-6, 4]}
  - {name: g5_w9, position_m: [-7.5, 17.5]}
  - {name: g6_leader, position_m: [0, 30]}
  - {name: g6_w1, position_m: [-1.5, 31.5]}
  - {name: g6_w2, position_m: [-1.5, 28.5]}
  - {name: g6_w3, position_m: [-3, 33]}
  - {name: g6_w4, position_m: [-3, 27]}
  - {name: g6_w5, position_m: [-4.5, 34.5]}
  - {name: g6_w6, position_m: [-4.5, 25.5]}
  - {name: g6_w7, position_m: [-6, 36]}
  - {name: g6_w8, position_m: [-6, 24]}
  - {name: g6_w9, position_m: [-7.5, 37.5]}
  - {name: g7_leader, position_m: [0, 50]}
  - {name: g7_w1, position_m: [-1.5, 51.5]}
  - {name: g7_w2, position_m: [-1.5, 48.5]}
  - {name: g7_w3, position_m: [-3, 53]}
  - {name: g7_w4, position_m: [-3, 47]}
  - {name: g7_w5, position_m: [-4.5, 54.5]}
  - {name: g7_w6, position_m: [-4.5, 45.5]}
  - {name: g7_w7, position_m: [-6, 56]}
  - {name: g7_w8, position_m: [-6, 44]}
  - {name: g7_w9, position_m: [-7.5, 57.5]}
  - {name: g8_leader, position_m: [0, 70]}
  - {name: g8_w1, position_m: [-1.5, 71.5]}
  - {name: g8_w2, position_m: [-1.5, 68.5]}
  - {name: g8_w3, position_m: [-3, 73]}
  - {name: g8_w4, position_m: [-3, 67]}
  - {name: g8_w5, position_m: [-4.5, 74.5]}
  - {name: g8_w6, position_m: [-4.5, 65.5]}
  - {name: g8_w7, position_m: [-6, 76]}
  - {name: g8_w8, position_m: [-6, 64]}
  - {name: g8_w9, position_m: [-7.5, 77.5]}
  - {name: g9_leader, position_m: [0, 90]}
  - {name: g9_w1, position_m: [-1.5, 91.5]}
  - {name: g9_w2, position_m: [-1.5, 88.5]}
  - {name: g9_w3, position_m: [-3, 93]}
  - {name: g9_w4, position_m: [-3, 87]}
  - {name: g9_w5, position_m: [-4.5, 94.5]}
  - {name: g9_w6, position_m: [-4.5, 85.5]}
  - {name: g9_w7, position_m: [-6, 96]}
  - {name: g9_w8, position_m: [-6, 84]}
  - {name: g9_w9, position_m: [-7.5, 97.5]}

controller:
  scheme: multiplexed
  update_sequence:
    - [g0_leader, g1_leader, g2_leader, g3_leader, g4_leader, g5_leader, g6_leader, g7_leader, g8_leader, g9_leader]
    - [g0_w1, g1_w1, g2_w1, g3_w1, g4_w1, g5_w1, g6_w1, g7_w1, g8_w1, g9_w1]
    - [g0_w2, g1_w2, g2_w2, g3_w2, g4_w2, g5_w2, g6_w2, g7_w2, g8_w2, g9_w2]
    - [g0_w3, g1_w3, g2_w3, g3_w3, g4_w3, g5_w3, g6_w3, g7_w3, g8_w3, g9_w3]
    - [g0_w4, g1_w4, g2_w4, g3_w4, g4_w4, g5_w4, g6_w4, g7_w4, g8_w4, g9_w4]
    - [g0_w5, g1_w5, g2_w5, g3_w5, g4_w5, g5_w5, g6_w5, g7_w5, g8_w5, g9_w5]
    - [g0_w6, g1_w6, g2_w6, g3_w6, g4_w6, g5_w6, g6_w6, g7_w6, g8_w6, g9_w6]
    - [g0_w7, g1_w7, g2_w7, g3_w7, g4_w7, g5_w7, g6_w7, g7_w7, g8_w7, g9_w7]
    - [g0_w8, g1_w8, g2_w8, g3_w8, g4_w8, g5_w8, g6_w8, g7_w8, g8_w8, g9_w8]
    - [g0_w9, g1_w9, g2_w9, g3_w9, g4_w9, g5_w9, g6_w9, g7_w9, g8_w9, g9_w9]
  tick_s: 0.1
  horizon: 3
  weights: {q_target: 1.0, q_formation: 1.0, r: 0.1}
  limits: {v_max_mps: 3.0, a_max_mps2: 6.0}
  d_safe_m: 0.5
  d_com_m: 10.0
  robust: {enabled: false}
  inter_sample: true
  # the hover terminal box at its automatic size (nominal: ~0.1 m, a near stop at the horizon's
  # end). Measured 2026-12-16: with the 1 m default box the last commands keep 1 m + r_v off the
  # obstacles and the bent paths let a wingman graze hex7 by 0.09 m between 1 s samples (seeds 1,
  # 2); with the automatic box seeds 1-3 keep >= 0.12 m
  terminal: {hold_radius_m: 0}
  solver: {node_limit: 2000}

obstacles:
  - {name: hex0, mesh: obstacles/hexagon_prism.obj, position_m: [20, -83, 0], scale: [1.5, 1.5, 1]}
  - {name: tri0, mesh: obstacles/triangle_prism.obj, position_m: [32, -95, 0]}
  - {name: hex1, mesh: obstacles/hexagon_prism.obj, position_m: [20, -63, 0], scale: [1.5, 1.5, 1]}
  - {name: pillar1, mesh: obstacles/pillar_small.obj, position_m: [30, -74, 0]}
  - {name: hex2, mesh: obstacles/hexagon_prism.obj, position_m: [20, -43, 0], scale: [1.5, 1.5, 1]}
  - {name: tri2, mesh: obstacles/triangle_prism.obj, position_m: [32, -55, 0]}
  - {name: hex3, mesh: obstacles/hexagon_prism.obj, position_m: [20, -23, 0], scale: [1.5, 1.5, 1]}
  - {name: pillar3, mesh: obstacles/pillar_small.obj, position_m: [30, -34, 0]}
  - {name: hex4, mesh: obstacles/hexagon_prism.obj, position_m: [20, -3, 0], scale: [1.5, 1.5, 1]}
  - {name: tri4, mesh: obstacles/triangle_prism.obj, position_m: [32, -15, 0]}
  - {name: hex5, mesh: obstacles/hexagon_prism.obj, position_m: [20, 17, 0], scale: [1.5, 1.5, 1]}
  - {name: pillar5, mesh: obstacles/pillar_small.obj, position_m: [30, 6, 0]}
  - {name: hex6, mesh: obstacles/hexagon_prism.obj, position_m: [20, 37, 0], scale: [1.5, 1.5, 1]}
  - {name: tri6, mesh: obstacles/triangle_prism.obj, position_m: [32, 25, 0]}
  - {name: hex7, mesh: obstacles/hexagon_prism.obj, position_m: [20, 57, 0], scale: [1.5, 1.5, 1]}
  - {name: pillar7, mesh: obstacles/pillar_small.obj, position_m: [30, 46, 0]}
  - {name: hex8, mesh: obstacles/hexagon_prism.obj, position_m: [20, 77, 0], scale: [1.5, 1.5, 1]}
  - {name: tri8, mesh: obstacles/triangle_prism.obj, position_m: [32, 65, 0]}
  - {name: hex9, mesh: obstacles/hexagon_prism.obj, position_m: [20, 97, 0], scale: [1.5, 1.5, 1]}
  - {name: pillar9, mesh: obstacles/pillar_small.obj, position_m: [30, 86, 0]}

groups:
  - name: g0
    leader: g0_leader
    members: [g0_w1, g0_w2, g0_w3, g0_w4, g0_w5, g0_w6, g0_w7, g0_w8, g0_w9]
    shape: v
    spacing_m: 1.5
    target_m: [45, -90]
  - name: g1
    leader: g1_leader
    members: [g1_w1, g1_w2, g1_w3, g1_w4, g1_w5, g1_w6, g1_w7, g1_w8, g1_w9]
    shape: v
    spacing_m: 1.5
    target_m: [45, -70]
  - name: g2
    leader: g2_leader
    members: [g2_w1, g2_w2, g2_w3, g2_w4, g2_w5, g2_w6, g2_w7, g2_w8, g2_w9]
    shape: v
    spacing_m: 1.5
    target_m: [45, -50]
  - name: g3
    leader: g3_leader
    members: [g3_w1, g3_w2, g3_w3, g3_w4, g3_w5, g3_w6, g3_w7, g3_w8, g3_w9]
    shape: v
    spacing_m: 1.5
    target_m: [45, -30]
  - name: g4
    leader: g4_leader
    members: [g4_w1, g4_w2, g4_w3, g4_w4, g4_w5, g4_w6, g4_w7, g4_w8, g4_w9]
    shape: v
    spacing_m: 1.5
    target_m: [45, -10]
  - name: g5
    leader: g5_leader
    members: [g5_w1, g5_w2, g5_w3, g5_w4, g5_w5, g5_w6, g5_w7, g5_w8, g5_w9]
    shape: v
    spacing_m: 1.5
    target_m: [45, 10]
  - name: g6
    leader: g6_leader
    members: [g6_w1, g6_w2, g6_w3, g6_w4, g6_w5, g6_w6, g6_w7, g6_w8, g6_w9]
    shape: v
    spacing_m: 1.5
    target_m: [45, 30]
  - name: g7
    leader: g7_leader
    members: [g7_w1, g7_w2, g7_w3, g7_w4, g7_w5, g7_w6, g7_w7, g7_w8, g7_w9]
    shape: v
    spacing_m: 1.5
    target_m: [45, 50]
  - name: g8
    leader: g8_leader
    members: [g8_w1, g8_w2, g8_w3, g8_w4, g8_w5, g8_w6, g8_w7, g8_w8, g8_w9]
    shape: v
    spacing_m: 1.5
    target_m: [45, 70]
  - name: g9
    leader: g9_leader
    members: [g9_w1, g9_w2, g9_w3, g9_w4, g9_w5, g9_w6, g9_w7, g9_w8, g9_w9]
    shape: v
    spacing_m: 1.5
    target_m: [45, 90]

disturbances:
  seed: 1
  kicks: {bound_m: 0.05, axes: [x, y], every_ticks: 10, start_s: 0.1}
  wind: {max_force_N: 0.002, correlation_time_s: 1.0}

success:
  targets:
    - {vehicle: g0_leader, position_m: [45, -90], tolerance_m: 0.5, deadline_s: 28}
    - {vehicle: g1_leader, position_m: [45, -70], tolerance_m: 0.5, deadline_s: 28}
    - {vehicle: g2_leader, position_m: [45, -50], tolerance_m: 0.5, deadline_s: 28}
    - {vehicle: g3_leader, position_m: [45, -30], tolerance_m: 0.5, deadline_s: 28}
    - {vehicle: g4_leader, position_m: [45, -10], tolerance_m: 0.5, deadline_s: 28}
    - {vehicle: g5_leader, position_m: [45, 10], tolerance_m: 0.5, deadline_s: 28}
    - {vehicle: g6_leader, position_m: [45, 30], tolerance_m: 0.5, deadline_s: 28}
    - {vehicle: g7_leader, position_m: [45, 50], tolerance_m: 0.5, deadline_s: 28}
    - {vehicle: g8_leader, position_m: [45, 70], tolerance_m: 0.5, deadline_s: 28}
    - {vehicle: g9_leader, position_m: [45, 90], tolerance_m: 0.5, deadline_s: 28}
  expect_collisions: false

outputs: {video: false, fps: 30, resolution: [1280, 720], camera: top}

variants:
  robust:
    description: robust at the file's kicks (w̄ 0.05 m) with the lag state, the tube and the hover terminal ingredient (robust_design.md §9.7)
    # W = the kicks (one per 1 s step, landing up to 9 ticks before an update: the chain zonotope)
    # + case 2's tube residual box 0.055 m, 0.058 m/s, 0.9 m/s^2, which contains this file's
    # (`skein identify --variant robust --keep-kicks --seed 1`, x 1.2: 0.012 m, 0.023 m/s,
    # 0.31 m/s^2; the wind is in it). b = 0.223 m: d_safe + 2b = 0.95 m inside the 1.5 m V.
    # Every robust plan ends at rest in its box 3 s (N = 3 steps of 1 s) ahead, so the leaders
    # average ~1 m/s instead of ~2: after 30 s they were 14.8 m short (seeds 1-20), hence 60 s.
    controller.robust: {enabled: true, w_bar_m: 0.05, kick_lag_ticks: 9, residual_p_m: 0.055, residual_v_mps: 0.058, residual_a_mps2: 0.9}
    controller.terminal: {hold_set: true, hold_radius_m: 0}
    controller.tube: {gain_p: -0.8, gain_v: -0.3}
    vehicle_defaults.model.lag_s: 0.045
    duration_s: 60
    success.targets.0.deadline_s: 58
    success.targets.1.deadline_s: 58
    success.targets.2.deadline_s: 58
    success.targets.3.deadline_s: 58
    success.targets.4.deadline_s: 58
    success.targets.5.deadline_s: 58
    success.targets.6.deadline_s: 58
    success.targets.7.deadline_s: 58
    success.targets.8.deadline_s: 58
    success.targets.9.deadline_s: 58
