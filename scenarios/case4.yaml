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
# Disturbances: position kicks |w|inf <= 0.03 m on x and y, every 3 ticks from t = 0.1 s, the
# sequence drawn from the seed (`--seed N` varies it; docs/results.md sweeps seeds 1-200), the
# same in both variants. The main variant (with_constraint) is the robust controller (tightening
# (22) and the hover terminal ingredient, as in case 3) with (27); W = kicks ⊕ the identified
# residual box:
#   - one kick per update step (every vehicle updates every 3 ticks); it lands 0..2 ticks before
#     a vehicle's next update (the three vehicles update on consecutive ticks): kick_lag_ticks: 2;
#   - the residual box 0.08 m, 0.12 m/s per axis: the one-step residual of this robust controller
#     without kicks (`skein identify --variant with_constraint`) is at most 0.062 m, 0.092 m/s,
#     kick-removed on kicked runs (seeds 101-104, tools/robust_study/identify.py) 0.064 m,
#     0.092 m/s (measured first with a 0.07 m, 0.18 m/s box: 0.066 m, 0.094 m/s); x 1.2, rounded up;
#   - W's w̄ = 0.045 m, 1.5x the kicks' 0.03 m: the extra is a margin for the pop-up pillar, which
#     is outside the robust argument (robust_design.md A6). With W's w̄ equal to the kicks' (0.03 m)
#     seed 66 of seeds 1-100 loses feasibility once (wingman1 at 3.1 s: after the pillar appears
#     its shifted candidate violates the spatial horizon (27); the fallback flies, no collision);
#     at 0.045 m seeds 1-200 are clean. Until 2026-12-24 W counted three kicks per step (the sum
#     zonotope, robust_design.md §9.7) and gave this margin without saying so: margins m_1..m_3
#     0.167 0.330 0.453 m then, 0.125 0.256 0.359 m now. The hover box stays 0.75 m (below).
# The without_constraint variant is the paper's nominal controller without (27), W = {0}: it is
# expected to fly through the pillar. Note: the robust controller with its hover boxes keeps the
# leader off the pillar even without (27) (measured: seeds 1-10 with `--variant with_constraint
# --set controller.popup_constraint.enabled=false`, 0 collisions), so the contrast is the
# paper's point-wise controller with vs. without (27) in spirit, not one switch of this file. (The nominal controller with (27) and the default 0.1 m
# vehicle margin was not clean under kicks: at 0.05 m wingman1, whose slot the leader drags
# across the pillar when a kick sends the leader round its top side, grazed it on 3 of seeds
# 1-40, FCL -0.04 m.)
# Hover box b = 0.75 m and formation weight q_formation = 0.25 (below), chosen here for issue 10's
# 15 % target-time criterion (first pass, undisturbed: 4.20 s, so <= 4.83 s). With the box from W
# (b = 0.72 m) and q_formation 1 the leader reached its target at 4.902 s median / 5.170 s max over
# seeds 1-200 (+16.7 % / +23.1 %): it cannot fly faster than ~3.8 m/s (it must be able to stop in
# its box within N = 3 steps) and slows to ~1.2 m/s rounding the pillar (at (9, 1.87) on seed 1,
# the events show no infeasible solve or fallback there: its own plan, not a failure). A larger box
# lets it carry more speed; 0.75 m is the largest the 2 m line spacing holds (d_safe + 2b = 2 m;
# `skein check --set controller.terminal.hold_radius_m=0.76` refuses it: 2.02 m). No margin is
# lowered: the box is where the vehicle stays under W, and it must clear the obstacles (+ r_v)
# and the neighbours' boxes (+ d_safe) as before. Measured 2026-12-16 (`skein sweep
# scenarios/case4.yaml --variants with_constraint --seeds 1..200 --grid
# controller.terminal.hold_radius_m=0.73,0.74,0.75`, q_formation 1): b 0.73 m clean, 4.825 /
# 4.883 s; 0.74 m 69 of 200 infeasible; 0.75 m 4.788 / 4.815 s but 1 of 200 infeasible (seed
# 75; seeds 201-600: 4 of 400). Every one of those is wingman1 at 2.2 s, the tick it detects the
# pillar: "shifted candidate violates disjunction 3 (vehicle 1 obstacle 0 hover box)", the box of
# its previous plan overlapping the pillar it had not seen (a pop-up is outside the recursive-
# feasibility argument). Which seeds it hits depends on where wingman1 heads at that tick, which
# the formation weight changes without changing the leader's times: with b = 0.75 m, q_formation
# 0.15 / 0.2 / 0.3 / 0.4 / 1.5 / 3 / 4 clean on seeds 1-40, 0.5 11 of 20 infeasible, 1 as above,
# 0.25 and 2 clean on seeds 1-600 (4.788 / 4.817 s on 1-200 for 0.25, 4.788 / 4.815 s for 2; 4.827 s
# max on 201-600 for both). q_formation 0.25 is used: a weaker pull towards the slot that the
# leader drags across the pillar keeps wingman1 further from it (seeds 1-200: min clearance
# 0.568 m against 0.321 m with 2; formation error, per-run mean, median 2.07 m against 2.89 m
# with 2, 2.66 m with 1 and 2.69 m in the old file), and wingman1's spatial horizon (27) is
# relaxed as often as with the old file (`popup_relaxed`, docs/mpc.md: 16 events in 11 of 200
# runs; old file 16 in 13; b = 0.75 m with q_formation 1: 83 in 43, with 2: 118 in 60); no
# `candidate_used` in any of them. This is an empirical population result
# over seeds 1-600, not a guarantee, with 13 ms to spare on the max of seeds 1-200 (3 ms on seeds
# 201-600).
# Tried and not adopted (seeds 1-20, b from W): cost-to-go weight 1 / 2 / 4 / 9 (the default,
# 2 q v_max T) / 20 -> 5.235/5.520, 4.902/5.575, 4.933/5.490, 4.907/4.973, 4.907/4.973 s;
# cost_to_go off 6.815 / 7.147 s; q_target 0.5 / 2 / 4 (5.220, 4.918, 4.825 s median; 4 has a
# 6.555 s seed); r 0.02 / 0.05 / 0.2 (4.915, 4.918, 5.220 s median); N = 4: 4.793 / 5.535 s
# (and with b = 0.75 m 8 of 20 infeasible).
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
  weights: {q_target: 1.0, q_formation: 0.25, r: 0.1}   # q_formation 0.25: header, measured
  limits: {v_max_mps: 5.0, a_max_mps2: 6.0}
  d_safe_m: 0.5
  d_com_m: 10.0
  # W = kicks (w̄ 0.045 m > the kicks' 0.03 m: the pop-up margin, header; landing up to 2 ticks
  # before an update) + the identified residual box
  robust: {enabled: true, w_bar_m: 0.045, kick_lag_ticks: 2, residual_p_m: 0.08, residual_v_mps: 0.12, eps: 0.0}
  # the hover box b: 0.75 m, the largest the 2 m spacing holds (W's smallest + 0.1 m is 0.72 m;
  # header: measured)
  terminal: {hold_set: true, hold_radius_m: 0.75}
  popup_constraint: {enabled: true, polygon_sides: 8}
  solver: {node_limit: 2000}

obstacles:
  - {name: pillar, mesh: pillar.obj, position_m: [9, 0, 1.5], scale: [1, 1, 3], known: false}   # z in [0, 3]

groups:
  - {name: fleet, leader: leader, members: [wingman1, wingman2], shape: line, spacing_m: 2.0, target_m: [14, 0]}

disturbances:
  seed: 1   # any seed: `--seed N` varies the kick sequence
  kicks: {bound_m: 0.03, axes: [x, y], every_ticks: 3, start_s: 0.1}

success:
  targets:
    - {vehicle: leader, position_m: [14, 0], tolerance_m: 0.5, deadline_s: 7.5}
  expect_collisions: false

outputs: {video: false, fps: 30, resolution: [1280, 720], camera: top}

variants:
  with_constraint:
    description: Robust MPC with the spatial-horizon constraint (27) — no collision expected
    controller.popup_constraint.enabled: true
  without_constraint:
    description: The paper's nominal MPC without (27) — the leader crashes into the pillar (FCL collision and crash expected)
    controller.popup_constraint.enabled: false
    controller.robust.enabled: false
    # the paper's controller without (27): also without the hover terminal ingredient, whose box
    # rows on the last command would otherwise keep the leader off the pillar once detected
    # (measured 2026-12-16: 0 collisions with it on) and hide what (27) is for
    controller.terminal.hold_set: false
    # the paper's weights (Q_l = I): the main variant's q_formation 0.25 (header) is not the paper's
    controller.weights.q_formation: 1.0
    success.expect_collisions: true
    # the solid world (issue 13): the leader crashes into the pillar at 2.44 s and falls, so it
    # never reaches its target; with physics.obstacles: ghost it passes through and does (3.50 s)
    success.expect_crashes: true
    success.expect_targets_reached: false
