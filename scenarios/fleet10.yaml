# Beyond the paper (Sec. 7, P13): a 10-vehicle V, two vehicles updated per tick, so the period
# stays at 5 ticks (0.5 s) instead of 10. Used by the benchmark (docs/benchmarks/cosim.md) and the
# integration tests. One obstacle on the way.
#
# Chosen here: V spacing 1.5 m; starts on the V's slots behind the leader at (0, 0); target
# (40, 0); a hexagon (circumradius 1.5 m) at (20, 8) beside the left arm; duration 16 s.
name: fleet10
description: Ten vehicles in a V, update groups of two (Sec. 7), to (40, 0)
dims: 2
altitude_m: 1.0
workspace: {min_m: [-15, -20, 0], max_m: [50, 20, 5]}
physics: {step_s: 0.0025}
duration_s: 16

vehicle_defaults: {preset: crazyflie2, detection_range_m: 3.0}
vehicles:
  - {name: leader, position_m: [0, 0]}
  - {name: w1, position_m: [-1.5, 1.5]}
  - {name: w2, position_m: [-1.5, -1.5]}
  - {name: w3, position_m: [-3.0, 3.0]}
  - {name: w4, position_m: [-3.0, -3.0]}
  - {name: w5, position_m: [-4.5, 4.5]}
  - {name: w6, position_m: [-4.5, -4.5]}
  - {name: w7, position_m: [-6.0, 6.0]}
  - {name: w8, position_m: [-6.0, -6.0]}
  - {name: w9, position_m: [-7.5, 7.5]}

controller:
  scheme: multiplexed
  update_sequence: [[leader, w1], [w2, w3], [w4, w5], [w6, w7], [w8, w9]]
  tick_s: 0.1
  horizon: 3
  weights: {q_target: 1.0, q_formation: 1.0, r: 0.1}
  limits: {v_max_mps: 5.0, a_max_mps2: 6.0}
  d_safe_m: 0.5
  d_com_m: 10.0
  robust: {enabled: false}
  # Beyond the paper: p_t and p_t+1 on the same obstacle face. With the paper's point-wise
  # constraint (25) alone, predicted points 1.5 m apart straddle corners and FCL reports the
  # vehicles cutting them (measured here: docs/scenarios.md). Off in case4, whose point is that.
  inter_sample: true
  solver: {node_limit: 2000}

obstacles:
  - {name: hexagon, mesh: obstacles/hexagon_prism.obj, position_m: [20, 8, 0], scale: [1.5, 1.5, 1]}

groups:
  - name: fleet
    leader: leader
    members: [w1, w2, w3, w4, w5, w6, w7, w8, w9]
    shape: v
    spacing_m: 1.5
    target_m: [40, 0]

success:
  targets:
    - {vehicle: leader, position_m: [40, 0], tolerance_m: 0.5, deadline_s: 15}
  expect_collisions: false

outputs: {video: false, fps: 30, resolution: [1280, 720], camera: top}

# The file as written is nominal and undisturbed (the benchmark's fleet). The robust variant
# (docs/robust_design.md §8: also the variant the radio campaigns fly, docs/results.md "Radio
# faults") takes case 2's W — kicks |w|inf <= 0.03 m every 5 ticks from the seed, landing up to 4
# ticks before an update, plus the identified residual box 0.1 m, 0.19 m/s — and case 2's hover box
# (b = 0.47 m from W since the chain zonotope, robust_design.md §9.7; 0.67 m before). Its V is 2 m
# (chosen when two boxes needed about that; d_safe + 2b = 1.44 m now) and the vehicles start on
# the 2 m slots; robust plans end at rest in their boxes, so the leader gets 24 s (deadline 23 s)
# instead of 16.
variants:
  robust:
    description: case 2's W and hover box, a 2 m V (the hover boxes need 2 m), kicks from the seed
    controller.robust: {enabled: true, w_bar_m: 0.03, kick_lag_ticks: 4, residual_p_m: 0.1, residual_v_mps: 0.19}
    controller.terminal: {hold_set: true, hold_radius_m: 0}
    controller.cost_to_go: {weight: 4}
    disturbances.kicks: {bound_m: 0.03, every_ticks: 5}
    groups.fleet.spacing_m: 2.0
    vehicles.w1.position_m: [-2, 2]
    vehicles.w2.position_m: [-2, -2]
    vehicles.w3.position_m: [-4, 4]
    vehicles.w4.position_m: [-4, -4]
    vehicles.w5.position_m: [-6, 6]
    vehicles.w6.position_m: [-6, -6]
    vehicles.w7.position_m: [-8, 8]
    vehicles.w8.position_m: [-8, -8]
    vehicles.w9.position_m: [-10, 10]
    duration_s: 24
    success.targets: [{vehicle: leader, position_m: [40, 0], tolerance_m: 0.5, deadline_s: 23}]
  robust_tube:
    description: the robust variant at w̄ = 0.15 m (five times its kicks) with case 2's lag state, tube and W (robust_design.md §9.7)
    # As case2.yaml's variant tube: the lag state, K = (-0.8, -0.3), W = the kicks' chain zonotope
    # + the residual box 0.055 m, 0.058 m/s, 0.9 m/s^2. Identified on this file (`skein identify
    # --variant robust_tube --keep-kicks --seed S`, seeds 1-20, max x 1.2): 0.039 m, 0.046 m/s,
    # 0.86 m/s^2, inside it. b = 0.468 m, d_safe + 2b = 1.44 m < the 2 m V.
    controller.robust: {enabled: true, w_bar_m: 0.15, kick_lag_ticks: 4, residual_p_m: 0.055, residual_v_mps: 0.058, residual_a_mps2: 0.9}
    controller.terminal: {hold_set: true, hold_radius_m: 0}
    controller.cost_to_go: {weight: 4}
    controller.tube: {gain_p: -0.8, gain_v: -0.3}
    vehicle_defaults.model.lag_s: 0.045
    disturbances.kicks: {bound_m: 0.15, every_ticks: 5}
    groups.fleet.spacing_m: 2.0
    vehicles.w1.position_m: [-2, 2]
    vehicles.w2.position_m: [-2, -2]
    vehicles.w3.position_m: [-4, 4]
    vehicles.w4.position_m: [-4, -4]
    vehicles.w5.position_m: [-6, 6]
    vehicles.w6.position_m: [-6, -6]
    vehicles.w7.position_m: [-8, 8]
    vehicles.w8.position_m: [-8, -8]
    vehicles.w9.position_m: [-10, 10]
    duration_s: 24
    success.targets: [{vehicle: leader, position_m: [40, 0], tolerance_m: 0.5, deadline_s: 23}]
