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
# Disturbances: position kicks |w|inf <= 0.03 m on x and y, every 5 ticks from t = 0.1 s, the
# sequence drawn from the seed (`--seed N` varies it; docs/results.md sweeps seeds 1-200). The
# robust controller (tightening (22) and the hover terminal ingredient, as in case 3), with
# W = kicks ⊕ the identified residual box:
#   - one kick per update step: every vehicle updates every 5 ticks (sigma of five) and a kick
#     comes every 5 ticks, landing 0..4 ticks before a vehicle's next update: kick_lag_ticks: 4;
#   - the residual box 0.1 m, 0.19 m/s per axis: the one-step residual of this robust controller
#     without kicks (`skein identify`) is at most 0.072 m, 0.155 m/s, kick-removed on kicked runs
#     (seeds 101-103, tools/robust_study/identify.py) 0.073 m, 0.156 m/s (at w̄ = 0.03 m with the
#     default cost-to-go: 0.081 m, 0.156 m/s); x 1.2, rounded up;
#   - w̄ = 0.03 m (b = 0.47 m since the chain zonotope, robust_design.md §9.7; 0.67 m before, when
#     this was the largest w̄ the 2 m spacing held). The variant `tube` flies w̄ = 0.15 m (below).
#     Until 2026-12-16 the file ran 0.02 m: at 0.03 m
#     the controller lost feasibility on 2 of seeds 1-200 (wingman1 catching up with its slot past
#     the hexagon while the leader flew on): connectivity was a row switched on by a state test,
#     on the wingman only, so the leader could leave the wingman's shifted candidate out of range
#     (robust_design.md A7). Connectivity is now switched on once both plans keep the pair in
#     range and then kept on both sides; seeds 1-200 are clean at 0.03 m. The paper's w̄ is far
#     out of reach: the residual alone takes most of the box.
#   - cost-to-go weight 4 (as case 3): with the default weight wingman3 reaches its target at
#     18.08 s (median, max 21.24 s) over seeds 1-200, with 4 at 17.09 s (max 17.11 s), both clean.
# (Before this, the nominal controller lost feasibility once without disturbances, and on 3 of
# seeds 1-40 with 0.05 m kicks; the hover ingredient alone removed the undisturbed one.)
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
  # W = kicks (w̄ = 0.03 m, landing up to 4 ticks before an update) + the identified residual box
  robust: {enabled: true, w_bar_m: 0.03, kick_lag_ticks: 4, residual_p_m: 0.1, residual_v_mps: 0.19, eps: 0.0}
  terminal: {hold_set: true, hold_radius_m: 0}   # the hover box b from W (smallest + 0.1 m)
  cost_to_go: {weight: 4}   # per metre of path beyond the horizon (header: measured)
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

disturbances:
  seed: 1   # any seed: `--seed N` varies the kick sequence
  kicks: {bound_m: 0.03, axes: [x, y], every_ticks: 5, start_s: 0.1}

success:
  targets:
    - {vehicle: leader,   position_m: [50, 0],   tolerance_m: 0.6, deadline_s: 30}
    - {vehicle: wingman3, position_m: [50, -15], tolerance_m: 0.6, deadline_s: 30}
  expect_collisions: false

outputs: {video: false, fps: 30, resolution: [1280, 720], camera: top}

variants:
  tube:
    description: w̄ = 0.15 m, five times the file's kicks, robust with the lag state and the tube (robust_design.md §9.7)
    # The lag state [p; v; a] (§9.2) and the tube u = r + K (x - [r; 0; 0]), K = (-0.8, -0.3) per
    # axis (§9.3; with the first residual box below b 0.488 / 0.458 / 0.433 m for K = (-0.5, -0.2) /
    # (-0.8, -0.3) / (-1.2, -0.5): the
    # middle one leaves the plan more of a_max than the last for a 6 % larger box). W = kicks of
    # 0.15 m (one per 0.5 s step at any of its 5 ticks: the chain zonotope, §9.7) + the residual
    # of this configuration, `skein identify --variant tube --keep-kicks --seed S`, max over seeds
    # 1-20 x 1.2 = 0.0527 m, 0.0557 m/s, 0.896 m/s^2, rounded up; held out on seeds 21-30: 0.0496 m,
    # 0.0562 m/s, 0.836 m/s^2, inside. (A first box from seeds 1-5, 0.05 m, 0.052 m/s, was exceeded
    # on seeds 9, 14 and 19 of 1-20.) b = 0.468 m, d_safe + 2b = 1.44 m < the V's 2 m (`skein monodromy
    # --variant tube`); the largest w̄ with a hover set here is 0.25 m (b = 0.636 m).
    vehicle_defaults.model.lag_s: 0.045
    controller.tube: {gain_p: -0.8, gain_v: -0.3}
    controller.robust.w_bar_m: 0.15
    controller.robust.residual_p_m: 0.055
    controller.robust.residual_v_mps: 0.058
    controller.robust.residual_a_mps2: 0.9
    disturbances.kicks.bound_m: 0.15
  tube_nominal:
    description: the same kicks (w̄ = 0.15 m), the nominal MPC (W = {0}, no hover ingredient), as contrast
    controller.robust.enabled: false
    controller.terminal.hold_set: false
    disturbances.kicks.bound_m: 0.15
