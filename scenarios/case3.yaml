# Case 3 of the paper (Sec. 6, Fig. 9): robust (constraint tightening) versus nominal MPC under a
# bounded disturbance. The leader visits two targets past obstacles; the wingman keeps its slot
# 4 m below it. Both vehicles get position kicks w with |w|_inf <= w_bar injected into x and y,
# the same sequence (same seed) for both variants; the seed varies the sequence and no seed is
# favoured here (population results over seeds: docs/results.md, "Case 3 over seeds").
#
# Numbers the paper leaves out, chosen here:
#   - leader (0, 0), wingman (0, -4), sigma = (1, 2): 0.2 s prediction steps, N = 10 (2 s);
#   - target 1 (16, 0) until t = 9 s, then target 2 (30, -1);
#   - two walls whose lower faces run along the leader's straight paths, 0.3 m away: wall1
#     6 m x 3 m centred (9, 1.8) (lower face y = 0.3 for x in [6, 12]), wall2 4 m x 3 m centred
#     (23, 1.3) (lower face y = -0.2). The nominal controller flies the straight line 0.14 m from
#     the inflated face, where a kick can push it inside;
#   - a kick every 3 ticks (0.3 s), from t = 0.1 s (at most one per 0.2 s prediction step), so a
#     kick lands 0 or 1 tick before an update: W = the hull of both (kick_lag_ticks: 1);
#   - w_bar = 0.15 m, NOT the paper's 1 m (docs/robust_design.md §2.3: with the kick's velocity
#     part no terminal set exists at 1 m for any feedback; `skein check --set
#     controller.robust.w_bar_m=1 --set disturbances.kicks.bound_m=1` says so; the layout that
#     admits 1 m is scenarios/case3_w1m.yaml: 0.6 s steps, a_max 10). W also contains
#     the physics residual of the controller's model, identified with `skein identify` and
#     tools/robust_study/identify.py on kicked runs of this file (max 0.063 m, 0.177 m/s over
#     seeds 1-20): the box 0.09 m, 0.31 m/s for the [p; v] model; the robust variant flies the
#     lag state and the tube, whose residual is 0.018 m, 0.044 m/s, 0.85 m/s^2 (below);
#   - the robust variant ends every plan in a hover box (b = 0.72 m with the lag state and the
#     tube, `skein monodromy`; 1.61 m with neither): d_safe + 2b = 1.94 m, so the paper's 3 m
#     spacing is admitted; the file keeps 4 m so that the nominal variant flies as it always has;
#   - duration 24 s; tolerance 1.0 m; deadlines 9 s / 23 s.
# The world is solid (physics.obstacles defaults to solid): the walls are Bullet bodies, so when a
# kick pushes the nominal leader into wall 1 it crashes there, falls and misses both targets (seed
# 4, for one: docs/results.md "Case 3 nominal in the solid world"); FCL reports the collision too.
# With --set physics.obstacles=ghost it flies through the wall as before.
name: case3
description: Leader + wingman (3 m in y) visit two targets past obstacles under bounded position kicks; robust vs nominal
dims: 2
altitude_m: 1.0
workspace: {min_m: [-5, -15, 0], max_m: [40, 15, 5]}
physics: {step_s: 0.0025}
duration_s: 24

vehicle_defaults: {preset: crazyflie2, detection_range_m: 3.0}
vehicles:
  - {name: leader,  position_m: [0, 0]}
  - {name: wingman, position_m: [0, -4]}

controller:
  scheme: multiplexed
  update_sequence: [leader, wingman]   # (1, 2): 0.2 s prediction step each
  tick_s: 0.1
  horizon: 10
  weights: {q_target: 1.0, q_formation: 1.0, r: 0.1}
  limits: {v_max_mps: 5.0, a_max_mps2: 6.0}
  d_safe_m: 0.5
  d_com_m: 10.0
  robust: {enabled: true, w_bar_m: 0.15, kick_lag_ticks: 1, residual_p_m: 0.09, residual_v_mps: 0.31, eps: 0.0}
  # the hover terminal ingredient (docs/robust_design.md §1.4) and the cost-to-go round the walls
  # (§3): what makes the robust controller recursively feasible without stalling
  terminal: {hold_set: true, hold_radius_m: 0}
  # the cost-to-go's weight per metre of path beyond the horizon, chosen here: with the default
  # (2 q v_max T = 20 at N = 10) the leader hesitates at the corners; measured 2026-12-16, seeds
  # 1-10: weight 40 / 20 / 5 / 2.5 / 1 -> target 1 median 4.70 / 4.33 / 4.04 / 4.03 / 4.04 s
  cost_to_go: {weight: 4}
  # Beyond the paper: p_t and p_t+1 on the same obstacle face. With the paper's point-wise
  # constraint (25) alone, predicted points 1.5 m apart straddle corners and FCL reports the
  # vehicles cutting them (measured here: docs/scenarios.md). Off in case4, whose point is that.
  inter_sample: true
  solver: {node_limit: 2000}

obstacles:
  - {name: wall1, mesh: obstacles/box_prism.obj, position_m: [9, 1.8, 0],  scale: [6, 3, 1]}
  - {name: wall2, mesh: obstacles/box_prism.obj, position_m: [23, 1.3, 0], scale: [4, 3, 1]}

groups:
  - {name: pair, leader: leader, members: [wingman], shape: line, spacing_m: 4.0, target_m: [16, 0]}

timeline:
  - at_s: 9.0
    set_target: {group: pair, target_m: [30, -1]}

disturbances:
  seed: 1   # any seed: `--seed N` varies the kick sequence (docs/results.md sweeps seeds 1-1000)
  kicks: {bound_m: 0.15, axes: [x, y], every_ticks: 3, start_s: 0.1}

success:
  targets:
    - {vehicle: leader, position_m: [16, 0],  tolerance_m: 1.0, deadline_s: 9}
    - {vehicle: leader, position_m: [30, -1], tolerance_m: 1.0, deadline_s: 23}
  expect_collisions: false

outputs: {video: false, fps: 30, resolution: [1280, 720], camera: top}

variants:
  robust:
    description: tightening (22) against W (kicks + identified residual), hover terminal ingredient, cost-to-go, the lag state and the tube
    controller.robust.enabled: true
    # the lag state [p; v; a] (docs/robust_design.md §9.2): the real acceleration follows the
    # commanded one with 45 ms; and the tube (§9.3): at every tick the setpoint corrects the
    # measured state against the plan, u = r + K (x - [r; 0; 0]), K = (-1.0, -0.45) per axis
    # (tools/robust_study/tube_study.py: the smallest box whose feedback leaves the plan
    # ~2 m/s^2 of a_max). Together the physics residual shrinks from 0.09 m, 0.31 m/s to
    # 0.018 m, 0.044 m/s (+ 0.85 m/s^2 on a) and the hover box from 1.61 m to 0.72 m (`skein
    # monodromy`). Residual: `skein identify --variant robust --keep-kicks`, max over seeds 1-20
    # (0.0147 m, 0.0368 m/s, 0.707 m/s^2) x 1.2; held out on seeds 21-40: 0.0152 m, 0.033 m/s,
    # 0.65 m/s^2, inside. The price: the feedback takes acceleration the plan no longer has, so
    # target 1 comes later (docs/results.md; a softer K, (-0.6, -0.35), keeps the time within
    # 8 % of nominal at b = 0.90 m).
    vehicle_defaults.model.lag_s: 0.045
    controller.tube: {gain_p: -1.0, gain_v: -0.45}
    controller.robust.residual_p_m: 0.018
    controller.robust.residual_v_mps: 0.044
    controller.robust.residual_a_mps2: 0.85
  nominal:
    description: the paper's nominal MPC, W = {0} and no hover ingredient; a kick can push it into a wall
    controller.robust.enabled: false
    controller.terminal.hold_set: false
