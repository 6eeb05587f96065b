# The gate of scenarios/gate.yaml as ONE connected closed surface (issue 24's last piece): the posts
# and the beam of assets/gate_fused.obj (`tools/meshes/make_meshes.py gate_fused`) are fused into an
# inverted U, one body, which is not convex. The default (no `pieces` field, as `pieces: decompose`) cuts it by planes
# through its reflex edges into exact convex pieces (geometry/decompose.h; here one cut, the beam's
# underside, gives the beam and the two posts: obstacles gate#1..gate#3, the same solid, each exact
# in the FCL ground truth, one disjunction (25) each), so the opening stays open: 5 m wide
# (|y| < 2.5 m) and 4.5 m tall. The variant `hulled` (`pieces: hull`, what one non-convex body
# became before) is a 6 m x 5 m block the formation must go round or over. docs/results.md
# "The gate" counts both over seeds.
#
# Everything else is scenarios/gate.yaml's: the layout and controller of case 6 (V of three,
# spacing 1.5 m, N = 5, margin 0.3 m, inter-sample rows, cost-to-go weight 1), the gate at x = 8 m,
# target (18, 0, 2.5), workspace z up to 8 m. Disturbances: position kicks |w|inf <= 0.01 m on x,
# y, z every 3 ticks from t = 0.1 s, the sequence drawn from the seed (`--seed N`).
# Measured 2026-12-24 (`skein sweep scenarios/gate_fused.yaml --variants base,hulled --seeds
# 1..100`): base 0 collisions, 0 crashes, 0 infeasible solves, 0 missed targets, through the
# opening (leader at y ~ 0, z ~ 2.5 at the gate), min clearance 0.923 m, target at 4.250 / 4.258 s
# (median / max); hulled 0 / 0 / 0 / 0, round the block's side (y ~ +3.6 to +5.6 m), min clearance
# 0.462 m, target at 6.255 / 6.263 s.
name: gate_fused
description: 3D V of three through a gate frame that is one non-convex surface, decomposed into convex pieces, to (18, 0, 2.5)
dims: 3
workspace: {min_m: [-5, -10, 0.5], max_m: [30, 10, 8]}
physics: {step_s: 0.0025}
duration_s: 12

vehicle_defaults: {preset: crazyflie2, detection_range_m: 3.0, margin_m: 0.3}
vehicles:
  - {name: leader,   position_m: [0, 0, 2]}
  - {name: wingman1, position_m: [0, 1.5, 2]}
  - {name: wingman2, position_m: [0, -1.5, 2]}

controller:
  scheme: multiplexed
  update_sequence: [leader, wingman1, wingman2]
  tick_s: 0.1
  horizon: 5
  weights: {q_target: 1.0, q_formation: 1.0, r: 0.1}
  limits: {v_max_mps: 5.0, a_max_mps2: 6.0}
  d_safe_m: 0.5
  d_com_m: 10.0
  robust: {enabled: false}
  inter_sample: true
  cost_to_go: {weight: 1}
  solver: {node_limit: 2000}

obstacles:
  - {name: gate, mesh: gate_fused.obj, position_m: [8, 0, 0]}

groups:
  - {name: fleet, leader: leader, members: [wingman1, wingman2], shape: v, spacing_m: 1.5, target_m: [18, 0, 2.5]}

disturbances:
  seed: 1   # any seed: `--seed N` varies the kick sequence
  kicks: {bound_m: 0.01, axes: [x, y, z], every_ticks: 3, start_s: 0.1}

success:
  targets:
    - {vehicle: leader, position_m: [18, 0, 2.5], tolerance_m: 0.5, deadline_s: 11}
  expect_collisions: false

outputs: {video: false, fps: 30, resolution: [1280, 720], camera: perspective}

variants:
  hulled:
    description: the same surface as its convex hull (pieces hull); the formation goes round or over
    obstacles.0.pieces: hull
