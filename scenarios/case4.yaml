# Case 4 of the paper (Sec. 6, Fig. 10): a small obstacle, not known in advance.
# With a 0.3 s prediction step at 5 m/s the predicted points are 1.5 m apart, more than the
# obstacle's 1.13 m diagonal, so point-wise avoidance (25) can place consecutive predicted points
# on both sides of it: the leader flies into it (FCL reports the collision; in the solid world,
# the default, the leader crashes into the pillar, falls and misses its target). The
# spatial-horizon constraint (27), |p_1 - p_0| <= H*, added once the obstacle is detected,
# prevents that.
#
# Numbers the paper leaves out, chosen here:
#   - leader at (0, 0), wingmen at (0, -2) and (0, -4) (a line, spacing 2 m), sigma = (1, 2, 3);
#   - the pillar: assets/pillar.obj, a square of diagonal 1.13 m with its diagonals on the x and
#     y axes, i.e. 1.13 m long along the direction of travel (the paper compares the 1.5 m step
#     with the diagonal), stretched to 3 m tall, at (9, 0) on the leader's straight path to its
#     target (14, 0); a pop-up obstacle (known: false) detected within H = 4 m (braking from 5 m/s
#     at 6 m/s^2 takes 2.1 m; docs/mpc.md asks for H >= braking distance + r_v + 1.5 m);
#   - whether the point-wise constraint lets the leader through depends on where its 1.5 m-spaced
#     predicted points fall: measured (16:40) with the pillar at x = 8 and 9 it flies through
#     (FCL -0.17 m, -0.27 m), at x = 7 and 10 the points happen to avoid it. x = 9 is used;
#     the same pillar axis-aligned (assets/obstacles/pillar_small.obj) was hit in both variants;
#   - duration 8 s; target tolerance 0.5 m, deadline 7.5 s.
# Disturbances: none yet, so every seed flies the same trajectory (`--seed` says so). Measured
# 2026-12-15 with a seeded 0.02 N wind (7 % of a Crazyflie's weight), seeds 1-6: 0 of 6 runs
# collide, 1 of 6 lose feasibility (`skein run scenarios/case4.yaml --seed S --set
# 'disturbances={wind: {max_force_N: 0.02}}'`): the controller is not yet robust to them
# (docs/robust_design.md). The robust-guarantee issue switches them on.
name: case4
description: Small pop-up obstacle on the leader's path; with / without the spatial-horizon constraint (27)
dims: 2
altitude_m: 1.0
workspace: {min_m: [-5, -10, 0], max_m: [25, 10, 5]}
physics: {step_s: 0.0025}
duration_s: 8

vehicle_defaults: {preset: crazyflie2, detection_range_m: 4.0}   # >= braking distance + r_v + 1.5 m (docs/mpc.md)
vehicles:
  - {name: leader,   position_m: [0, 0]}
  - {name: wingman1, position_m: [0, -2]}
  - {name: wingman2, position_m: [0, -4]}

controller:
  scheme: multiplexed
  update_sequence: [leader, wingman1, wingman2]
  tick_s: 0.1
  horizon: 3
  weights: {q_target: 1.0, q_formation: 1.0, r: 0.1}
  limits: {v_max_mps: 5.0, a_max_mps2: 6.0}
  d_safe_m: 0.5
  d_com_m: 10.0
  robust: {enabled: false}
  popup_constraint: {enabled: true, polygon_sides: 8}
  solver: {node_limit: 2000}

obstacles:
  - {name: pillar, mesh: pillar.obj, position_m: [9, 0, 1.5], scale: [1, 1, 3], known: false}   # z in [0, 3]

groups:
  - {name: fleet, leader: leader, members: [wingman1, wingman2], shape: line, spacing_m: 2.0, target_m: [14, 0]}

success:
  targets:
    - {vehicle: leader, position_m: [14, 0], tolerance_m: 0.5, deadline_s: 7.5}
  expect_collisions: false

outputs: {video: false, fps: 30, resolution: [1280, 720], camera: top}

variants:
  with_constraint:
    description: Spatial-horizon constraint (27) on — no collision expected
    controller.popup_constraint.enabled: true
  without_constraint:
    description: Spatial-horizon constraint (27) off — the leader crashes into the pillar (FCL collision and crash expected)
    controller.popup_constraint.enabled: false
    # the paper's controller without (27): also without the hover terminal ingredient, whose box
    # rows on the last command would otherwise keep the leader off the pillar once detected
    # (measured 2026-12-16: 0 collisions with it on) and hide what (27) is for
    controller.terminal.hold_set: false
    success.expect_collisions: true
    # the solid world (issue 13): the leader crashes into the pillar at 2.44 s and falls, so it
    # never reaches its target; with physics.obstacles: ghost it passes through and does (3.50 s)
    success.expect_crashes: true
    success.expect_targets_reached: false
