# Case 3 of the paper (Sec. 6, Fig. 9) at the paper's disturbance, w_bar = 1 m: robust (constraint
# tightening) versus nominal MPC, the leader visiting two targets past case 3's two walls, the
# wingman keeping its slot below it, both kicked in x and y by |w|inf <= 1 m. Each seed draws a
# different kick sequence; no seed is favoured (population results: docs/results.md, "Case 3 at
# the paper's w_bar = 1 m").
#
# Why not case3.yaml's layout (0.2 s prediction steps, a_max 6, wingman 4 m below): there no
# tightening is honest at 1 m. A 1 m kick every 0.2 s moves a vehicle faster (5 m/s equivalent)
# than it may fly, and on its own it makes the PD autopilot ask k_p * 1 m = 4 m/s^2; no hover
# terminal set exists for any candidate feedback (docs/robust_design.md §2.3; `skein check
# scenarios/case3.yaml --set controller.robust.w_bar_m=1 --set disturbances.kicks.bound_m=1`
# refuses it). The layout here is the one that the tightening admits, each change forced by a
# number `skein check` prints:
#   - prediction step 0.6 s: tick 0.3 s (the paper's sample time) with the sequence (1, 2), one
#     kick per prediction step (every 2 ticks, from 0.3 s: it lands 0 or 1 tick before a
#     vehicle's update, kick_lag_ticks: 1). At 0.4 s steps (tick 0.2 s) the hover box is
#     b = 3.28 m (7.07 m between the vehicles); at 0.2 s none exists;
#   - a_max = 10 m/s^2 per axis: the tightening reserves the autopilot's reaction to the kicks
#     (the acceleration margins), at 8 m/s^2 no hover set is left (`--set
#     controller.limits.a_max_mps2=8` is refused). The Crazyflie's thrust-to-weight 2.25 affords
#     it: the autopilot's clamp is raised to 12 m/s^2 per axis and its tilt limit to 60 deg
#     (|a| up to 17 m/s^2 horizontally at full thrust; 10 m/s^2 on both axes needs 55 deg);
#   - the wingman 6 m below the leader: the hover boxes (b = 2.41 m, `skein monodromy`) need
#     d_safe + 2b = 5.32 m (5.3 m is refused); at 5.5 m the wingman's box hems the leader in
#     (seeds 1-1000: target 1 median 6.69 s, 8 seeds miss its deadline; at 6 m seeds 1-4 take
#     3.9-4.9 s);
#   - W = the kick hull + the model-residual box 0.17 m, 0.31 m/s per axis: the one-step residual
#     of the controller's model without kicks (`skein identify scenarios/case3_w1m.yaml --variant
#     robust`) is at most 0.070 m, 0.208 m/s; kick-removed on kicked runs of this file
#     (tools/robust_study/identify.py RUN --tick 0.3) at most 0.142 m, 0.216 m/s over seeds
#     101-160 (9 360 axis-steps). The position part grows with the kick (the attitude loop lags
#     behind a 1 m correction): a first box of 0.13 m, sized on 6 seeds, was exceeded on 2 of
#     the next 20, hence 0.17 m.
# Everything else is case3.yaml's: the walls 0.3 m off the leader's straight paths, the targets,
# deadlines and the timeline, the hover terminal ingredient and the cost-to-go.
# The nominal variant (W = {0}, no hover ingredient) flies the straight line 0.14 m below wall
# 1's inflated face, where a kick pushes it into the wall (the world is solid: it crashes there).
name: case3_w1m
description: Case 3 at the paper's w_bar = 1 m, in the layout its tightening admits (0.6 s steps, a_max 10); robust vs nominal
dims: 2
altitude_m: 1.0
workspace: {min_m: [-5, -15, 0], max_m: [40, 15, 5]}
physics: {step_s: 0.0025}
duration_s: 24

vehicle_defaults: {preset: crazyflie2, detection_range_m: 3.0, autopilot: {max_accel_mps2: 12.0, max_tilt_rad: 1.0472}}
vehicles:
  - {name: leader,  position_m: [0, 0]}
  - {name: wingman, position_m: [0, -6]}

controller:
  scheme: multiplexed
  update_sequence: [leader, wingman]
  tick_s: 0.3
  horizon: 6     # 3.6 s: N = 10 (6 s) flies the same (seeds 1-4: targets within 0.3 s) at 3x the solve time
  weights: {q_target: 1.0, q_formation: 1.0, r: 0.1}
  limits: {v_max_mps: 5.0, a_max_mps2: 10.0}
  d_safe_m: 0.5
  d_com_m: 10.0
  robust: {enabled: true, w_bar_m: 1.0, kick_lag_ticks: 1, residual_p_m: 0.17, residual_v_mps: 0.31, eps: 0.0}
  terminal: {hold_set: true, hold_radius_m: 0}
  cost_to_go: {weight: 4}
  inter_sample: true
  solver: {node_limit: 2000}

obstacles:
  - {name: wall1, mesh: obstacles/box_prism.obj, position_m: [9, 1.8, 0],  scale: [6, 3, 1]}
  - {name: wall2, mesh: obstacles/box_prism.obj, position_m: [23, 1.3, 0], scale: [4, 3, 1]}

groups:
  - {name: pair, leader: leader, members: [wingman], shape: line, spacing_m: 6.0, target_m: [16, 0]}

timeline:
  - at_s: 9.0
    set_target: {group: pair, target_m: [30, -1]}

disturbances:
  seed: 1   # any seed: `--seed N` varies the kick sequence (docs/results.md sweeps seeds 1-1000)
  kicks: {bound_m: 1.0, axes: [x, y], every_ticks: 2, start_s: 0.3}

success:
  targets:
    - {vehicle: leader, position_m: [16, 0],  tolerance_m: 1.0, deadline_s: 9}
    - {vehicle: leader, position_m: [30, -1], tolerance_m: 1.0, deadline_s: 23}
  expect_collisions: false

outputs: {video: false, fps: 30, resolution: [1280, 720], camera: top}

variants:
  robust:
    description: tightening (22) against W, hover terminal ingredient, cost-to-go
    controller.robust.enabled: true
  nominal:
    description: the paper's nominal MPC, W = {0} and no hover ingredient
    controller.robust.enabled: false
    controller.terminal.hold_set: false
