# A ring gate: one closed CURVED non-convex surface (assets/ring_gate.obj, a torus standing in the
# plane x = 8 m, major radius 2.5 m, tube 0.25 m, opening a disc of radius 2.25 m about
# (8, 0, 2.75); `tools/meshes/make_meshes.py ring_gate`). Unlike gate_fused.yaml's U, plane cuts
# cannot make it exactly convex within max_pieces 32, so the default (no `pieces` field, the same
# as `pieces: approximate`) flies it as an approximate convex decomposition (geometry/decompose.h):
# the same cuts, most concave part first, 32 convex pieces that CONTAIN the ring (obstacles
# ring#1..ring#32, +7.7 % volume against the hull's +285 %), which the controller avoids one
# disjunction (25) each, with the axis-aligned bevel faces (the cut wedges' face-by-face inflation
# would otherwise close the opening); the FCL ground truth and the solid world check the EXACT
# ring (each piece's part, an FCL BVH model and a Bullet triangle mesh), so a collision is one
# with the surface as authored. The variant `hulled` (`pieces: hull`) is the ring's convex hull,
# a 5.5 m disc the formation goes round.
#
# Layout and controller as scenarios/gate_fused.yaml (a V of three, spacing 1.5 m, N = 5, margin
# 0.3 m, inter-sample rows, cost-to-go weight 1), flying at z = 2.75 m through the ring's centre to
# (18, 0, 2.75). Disturbances: position kicks |w|inf <= 0.01 m on x, y, z every 3 ticks from
# t = 0.1 s, the sequence drawn from the seed (`--seed N`).
# Measured: docs/results.md "The ring gate" (`skein sweep scenarios/ring_gate.yaml --variants
# base,hulled --seeds 1..100`).
name: ring_gate
description: 3D V of three through a ring gate (a torus, curved and not convex), flown as convex pieces that contain it, to (18, 0, 2.75)
dims: 3
workspace: {min_m: [-5, -10, 0.5], max_m: [30, 10, 8]}
physics: {step_s: 0.0025}
duration_s: 12

vehicle_defaults: {preset: crazyflie2, detection_range_m: 3.0, margin_m: 0.3}
vehicles:
  - {name: leader,   position_m: [0, 0, 2.75]}
  - {name: wingman1, position_m: [0, 1.5, 2.75]}
  - {name: wingman2, position_m: [0, -1.5, 2.75]}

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
  - {name: ring, mesh: ring_gate.obj, position_m: [8, 0, 0]}

groups:
  - {name: fleet, leader: leader, members: [wingman1, wingman2], shape: v, spacing_m: 1.5, target_m: [18, 0, 2.75]}

disturbances:
  seed: 1   # any seed: `--seed N` varies the kick sequence
  kicks: {bound_m: 0.01, axes: [x, y, z], every_ticks: 3, start_s: 0.1}

success:
  targets:
    - {vehicle: leader, position_m: [18, 0, 2.75], tolerance_m: 0.5, deadline_s: 11}
  expect_collisions: false

outputs: {video: false, fps: 30, resolution: [1280, 720], camera: perspective}

variants:
  hulled:
    description: the same ring as its convex hull (pieces hull); the formation goes round it
    obstacles.0.pieces: hull
