# A lab-sized flight for real Crazyflies: the starts come from a Crazyswarm2 robots file
# (crazyswarm2/crazyflies.yaml, `vehicles_from:`), the three enabled robots in the file's order
# (cf231, cf6, cf7; cf5 is disabled) become leader, wingman1, wingman2 after a take-off to 1 m.
# A V of three crosses a 5 m x 3 m arena past a pillar at lab speeds (v_max 1 m/s, a_max 2 m/s^2),
# then `skein export RUN --format crazyswarm2` writes one trajectory file per vehicle for
# Crazyswarm2's uploadTrajectory (docs/export.md).
name: crazyflies_lab
description: Three Crazyflies from crazyflies.yaml in a V across a lab arena past a pillar
dims: 2
altitude_m: 1.0
workspace: {min_m: [-3, -2, 0], max_m: [3, 2, 2.5]}
physics: {step_s: 0.0025}
duration_s: 10

vehicles_from: {file: crazyswarm2/crazyflies.yaml, takeoff_height_m: 1.0}
vehicle_defaults: {preset: crazyflie2, detection_range_m: 2.0}
vehicles:
  - {name: leader}
  - {name: wingman1}
  - {name: wingman2}

controller:
  scheme: multiplexed
  update_sequence: [leader, wingman1, wingman2]
  tick_s: 0.1
  horizon: 4
  weights: {q_target: 1.0, q_formation: 1.0, r: 0.1}
  limits: {v_max_mps: 1.0, a_max_mps2: 2.0}
  d_safe_m: 0.3
  d_com_m: 5.0
  inter_sample: true
  cost_to_go: {weight: 4}   # per metre of path beyond the horizon: around the pillar, not stuck at it
  solver: {node_limit: 2000}

obstacles:
  - {name: pillar, mesh: obstacles/box_prism.obj, position_m: [0.3, -0.6, 0], scale: [0.3, 0.3, 0.8]}

groups:
  - {name: fleet, leader: leader, members: [wingman1, wingman2], shape: v, spacing_m: 0.6, target_m: [2.0, 0.0]}

success:
  targets:
    - {vehicle: leader, position_m: [2.0, 0.0], tolerance_m: 0.2, deadline_s: 9}
  expect_collisions: false
