# Case 5 of the paper (Sec. 6, Fig. 11): multiplexed versus all-at-once updates.
# Leader at (0, 0), wingmen at (0, -3) and (0, -6); the leader is sent to target 1 (12, 0) and,
# at t = 1.3 s, re-targeted to target 2; 3 s in total. With sigma = (1, 2, 1, 3) the leader solves
# every 0.2 s (and sees the new target at tick 14, 0.1 s later); the simultaneous scheme updates
# every vehicle together every 0.3 s (sigma = (1, 2, 3), the paper's standard sample time), so the
# leader sees the new target at tick 15 and plans with 0.3 s steps.
#
# Numbers the paper leaves out, chosen here:
#   - target 2 at (6, 3) m (reachable in the 1.7 s left; the paper's black circle has no coordinates);
#   - the simultaneous variant uses sigma = (1, 2, 3) (T = 0.3 s) — stated above;
#   - target tolerance 0.3 m, deadline 3 s (both variants are expected to reach it; the test
#     compares the times).
# Disturbances: position kicks |w|inf <= 0.08 m on x and y, every 4 ticks from t = 0.1 s, the
# sequence drawn from the seed (`--seed N` varies it; docs/results.md sweeps seeds 1-200). The
# robust controller (tightening (22) and the hover terminal ingredient, as in case 3) is
# admissible here because the vehicles start 3 m apart. W = kicks ⊕ the identified residual box:
#   - one kick per update step at most: every 4 ticks, i.e. exactly one in each of the wingmen's
#     0.4 s steps (multiplexed) and at most one in every 0.2 s / 0.3 s step; it lands 0, 1 or 2
#     ticks before the vehicle's next update (wingman2 updates 2 ticks after the kick that lands
#     on wingman1's update tick), hence kick_lag_ticks: 2;
#   - the residual box 0.05 m, 0.18 m/s per axis: the kick-removed one-step residual of this
#     robust controller on kicked runs (seeds 101-108, both variants,
#     tools/robust_study/identify.py) is at most 0.040 m, 0.151 m/s, without kicks (`skein
#     identify`) 0.036 m, 0.122 m/s; x 1.2, rounded up;
#   - w̄ = 0.08 m was the largest w̄ (in 0.01 m steps) whose hover boxes the initial 3 m spacing
#     held while W counted three kicks per step; since the chain zonotope (robust_design.md §9.7)
#     the leader's b is 0.93 m (was 1.54 m) and `skein check --set controller.robust.w_bar_m=0.2
#     --set disturbances.kicks.bound_m=0.2` admits 0.2 m too (not flown over seeds: the file keeps
#     0.08 m).
name: case5
description: Leader re-targeted at 1.3 s; multiplexed (1,2,1,3) vs simultaneous
dims: 2
altitude_m: 1.0
workspace: {min_m: [-5, -12, 0], max_m: [20, 10, 5]}
physics: {step_s: 0.0025}
duration_s: 3

vehicle_defaults: {preset: crazyflie2, detection_range_m: 3.0}
vehicles:
  - {name: leader,   position_m: [0, 0]}
  - {name: wingman1, position_m: [0, -3]}
  - {name: wingman2, position_m: [0, -6]}

controller:
  scheme: multiplexed
  update_sequence: [leader, wingman1, leader, wingman2]   # (1, 2, 1, 3)
  tick_s: 0.1
  horizon: 3
  weights: {q_target: 1.0, q_formation: 1.0, r: 0.1}
  limits: {v_max_mps: 5.0, a_max_mps2: 6.0}
  d_safe_m: 0.5
  d_com_m: 10.0
  # W = kicks (w̄ = 0.08 m, landing up to 2 ticks before an update) + the identified residual box
  robust: {enabled: true, w_bar_m: 0.08, kick_lag_ticks: 2, residual_p_m: 0.05, residual_v_mps: 0.18, eps: 0.0}
  terminal: {hold_set: true, hold_radius_m: 0}   # the hover box b from W (smallest + 0.1 m)
  solver: {node_limit: 2000}

groups:
  - {name: fleet, leader: leader, members: [wingman1, wingman2], shape: line, spacing_m: 3.0, target_m: [12, 0]}

timeline:
  - at_s: 1.3
    set_target: {group: fleet, target_m: [6, 3]}

disturbances:
  seed: 1   # any seed: `--seed N` varies the kick sequence
  kicks: {bound_m: 0.08, axes: [x, y], every_ticks: 4, start_s: 0.1}

success:
  targets:
    - {vehicle: leader, position_m: [6, 3], tolerance_m: 0.3, deadline_s: 3.0}
  expect_collisions: false

outputs: {video: false, fps: 30, resolution: [1280, 720], camera: top}

variants:
  multiplexed:
    description: sigma = (1, 2, 1, 3), one vehicle per 0.1 s tick
    controller.scheme: multiplexed
    controller.update_sequence: [leader, wingman1, leader, wingman2]
  simultaneous:
    description: every vehicle together every 0.3 s (the paper's Scheme 1, sigma = (1, 2, 3))
    controller.scheme: simultaneous
    controller.update_sequence: [leader, wingman1, wingman2]
