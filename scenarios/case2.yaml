# Case 2 of the paper (Sec. 6, Fig. 8): formation splitting.
# Five vehicles start on the y axis at x = 0; the leader flies to (15, 0) with the fleet in a V;
# then the fleet splits into group 1 {leader, wingman1, wingman2} -> (50, 0) and
# group 2 {wingman3, wingman4} -> (50, -15), past obstacles.
#
# Numbers the paper leaves out, chosen here:
#   - start y positions 0, 2, -2, 4, -4 m (the V's left/right arms: wingman1/3 left, 2/4 right);
#   - V spacing 2 m (each arm's rows 2 m back and 2 m out), sigma = (1, 2, 3, 4, 5);
#   - split at t = 6 s (the leader is near (15, 0) by then);
#   - group 1 keeps its V (spacing 2 m); group 2 flies a line (wingman4 2 m to the right of wingman3);
#   - obstacles: a hexagon (circumradius 2 m) at (32, 1) in group 1's way, a 3 m x 3 m block at
#     (36, -10) in group 2's way;
#   - duration 32 s; target tolerance 0.6 m, deadline 30 s.
# Disturbances: none yet, so every seed flies the same trajectory (`--seed` says so). Measured
# 2026-12-15 with a seeded 0.02 N wind (7 % of a Crazyflie's weight), seeds 1-6: 0 of 6 runs
# collide, 4 of 6 lose feasibility (`skein run scenarios/case2.yaml --seed S --set
# 'disturbances={wind: {max_force_N: 0.02}}'`): the controller is not yet robust to them
# (docs/robust_design.md). The robust-guarantee issue switches them on.
name: case2
description: Five vehicles in a V to (15, 0), then split into {leader, w1, w2} -> (50, 0) and {w3, w4} -> (50, -15)
dims: 2
altitude_m: 1.0
workspace: {min_m: [-5, -25, 0], max_m: [60, 15, 5]}
physics: {step_s: 0.0025}
duration_s: 32

vehicle_defaults: {preset: crazyflie2, detection_range_m: 3.0}
vehicles:
  - {name: leader,   position_m: [0, 0]}
  - {name: wingman1, position_m: [0, 2]}
  - {name: wingman2, position_m: [0, -2]}
  - {name: wingman3, position_m: [0, 4]}
  - {name: wingman4, position_m: [0, -4]}

controller:
  scheme: multiplexed
  update_sequence: [leader, wingman1, wingman2, wingman3, wingman4]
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
  - {name: hexagon, mesh: obstacles/hexagon_prism.obj, position_m: [32, 1, 0], scale: [2, 2, 1]}
  - {name: block,   mesh: obstacles/box_prism.obj,     position_m: [36, -10, 0], scale: [3, 3, 1]}

groups:
  - name: fleet
    leader: leader
    members: [wingman1, wingman2, wingman3, wingman4]
    shape: v
    spacing_m: 2.0
    target_m: [15, 0]

timeline:
  - at_s: 6.0
    split:
      group: fleet
      into:
        - {name: group1, leader: leader,   members: [wingman1, wingman2], shape: v,    spacing_m: 2.0, target_m: [50, 0]}
        - {name: group2, leader: wingman3, members: [wingman4],           shape: line, spacing_m: 2.0, target_m: [50, -15]}

success:
  targets:
    - {vehicle: leader,   position_m: [50, 0],   tolerance_m: 0.6, deadline_s: 30}
    - {vehicle: wingman3, position_m: [50, -15], tolerance_m: 0.6, deadline_s: 30}
  expect_collisions: false

outputs: {video: false, fps: 30, resolution: [1280, 720], camera: top}
