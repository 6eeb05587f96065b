# Case 1 of the paper (Sec. 6, Fig. 7): formation flight past a triangular obstacle.
# Leader + two wingmen initially aligned along y with 1 m separation; the leader is sent to
# (25, 0) m and the wingmen keep the commanded 1 m y-separation.
#
# Numbers the paper leaves out, chosen here (a fair test: the obstacle blocks all three straight
# paths, so the formation has to go around it):
#   - start positions: leader (0, 0), wingman1 (0, -1), wingman2 (0, -2) (a "line" to the right);
#   - the triangle: 4 m base on y = -3 from x = 10 to 14, apex at (12, 1); 3 m tall prism;
#   - flight altitude 1 m, workspace x in [-5, 35], y in [-15, 15], z in [0, 5];
#   - a_max 6 m/s^2 per axis (the autopilot's own acceleration clip);
#   - duration 20 s, target tolerance 0.5 m, deadline 18 s.
# Disturbances: position kicks |w|inf <= 0.075 m on x and y every 3 ticks from t = 0.1 s, the
# sequence drawn from the seed (`--seed N` varies it; docs/results.md sweeps seeds 1-200).
# Controller: the paper's nominal MPC with the hover terminal ingredient (the default box b = 1 m),
# NOT the robust one: the 1 m formation spacing (the paper's) is smaller than d_safe + 2b for any
# W that contains the model residual. Identified (`skein identify`, no kicks) the residual is
# 0.046 m, 0.156 m/s; even the smaller box 0.03 m, 0.1 m/s with no kicks at all needs b = 0.28 m,
# i.e. 1.07 m between the vehicles (`skein check scenarios/case1.yaml --set
# controller.robust.enabled=true --set controller.terminal.hold_radius_m=0 --set
# controller.robust.residual_p_m=0.03 --set controller.robust.residual_v_mps=0.1` refuses it).
# So "clean at 0.075 m" is an empirical population result over seeds 1-200, not a guarantee.
# 0.075 m is the strongest level of the ladder 0.05 / 0.075 / 0.1 / 0.15 / 0.2 m that stays
# clean on seeds 1-200: at 0.1 m seed 139 loses feasibility once (wingman2 at t = 4.4 s, "feasible
# without neighbours / inter_sample / accel_rows": a kick against the 1 m formation's neighbour
# rows, which the nominal controller does not tighten), at 0.15 m 5 of seeds 1-40 do.
name: case1
description: Leader + 2 wingmen in line (1 m in y) to (25, 0) past a triangular obstacle
dims: 2
altitude_m: 1.0
workspace: {min_m: [-5, -15, 0], max_m: [35, 15, 5]}
physics: {step_s: 0.0025}            # 400 Hz
duration_s: 20

vehicle_defaults:
  preset: crazyflie2
  detection_range_m: 3.0
vehicles:
  - {name: leader,   position_m: [0, 0]}
  - {name: wingman1, position_m: [0, -1]}
  - {name: wingman2, position_m: [0, -2]}

controller:                          # the paper's Sec. 6 setup
  scheme: multiplexed
  update_sequence: [leader, wingman1, wingman2]   # sigma = (1, 2, 3): 0.3 s prediction step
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
  - name: triangle
    mesh: obstacles/triangle_prism.obj   # base 2 m (y = -1), apex (0, 1): scaled x2
    position_m: [12, -1, 0]
    scale: [2, 2, 1]

groups:
  - name: fleet
    leader: leader
    members: [wingman1, wingman2]
    shape: line
    spacing_m: 1.0
    target_m: [25, 0]

success:
  targets:
    - {vehicle: leader, position_m: [25, 0], tolerance_m: 0.5, deadline_s: 18}
  expect_collisions: false

disturbances:
  seed: 1   # any seed: `--seed N` varies the kick sequence
  kicks: {bound_m: 0.075, axes: [x, y], every_ticks: 3, start_s: 0.1}

outputs:
  video: false
  fps: 30
  resolution: [1280, 720]
  camera: top
  trajectory_every_steps: 10
