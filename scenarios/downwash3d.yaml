# Aerodynamic interaction in 3D (issue 13 part 2, docs/sim.md "Aerodynamic interaction"): one
# vehicle (runner) flies straight under another (upper) that hovers 1 m above its path.
#
#   - upper hovers at (5, 0, 3); runner flies from (2, 0, 2) to (8, 0, 2) at up to 1 m/s, passing
#     under it at t ~ 3-4 s with a vertical gap of 1 m;
#   - downwash (gym-pybullet-drones' PYB_DW model, its cf2x.urdf coefficients) and ground effect
#     (Cheeseman-Bennett) on; at dz = 1 m the wake pushes down with 0.076 N (29 % of a Crazyflie's
#     weight) on its axis, in a Gaussian of width beta = 0.05 m: the runner dips as it crosses
#     (tests/cosim/aero_scenario_test.cc compares the base with the variant aero_off; seed 1:
#     min z 1.954 m under the upper vehicle, 1.994 m with aero_off);
#   - the ground effect is negligible at 2 m (factor 1 + 8e-6); it is on to exercise it in a run;
#   - the controller is case 6's (3D, multiplexed, nominal, hover terminal ingredient, N = 5).
# Disturbances: position kicks |w|inf <= 0.01 m on x, y and z every 3 ticks from t = 0.1 s, drawn
# from the seed (`--seed N` varies them). Variant `turbulence` adds light Dryden turbulence
# (MIL-F-8785C low altitude: W20 = 7.7 m/s (15 kt) at h = 2 m, mean wind 2 m/s towards +y).
name: downwash3d
description: one vehicle passes 1 m under another; downwash and ground effect on
dims: 3
workspace: {min_m: [-2, -5, 0.5], max_m: [12, 5, 6]}
physics:
  step_s: 0.0025
  aero:
    downwash: {enabled: true, model: gym_pybullet_drones}
    ground_effect: {enabled: true, model: cheeseman_bennett}
duration_s: 10

vehicle_defaults: {preset: crazyflie2, detection_range_m: 3.0, margin_m: 0.1}
vehicles:
  - {name: runner, position_m: [2, 0, 2]}
  - {name: upper,  position_m: [5, 0, 3]}

controller:
  scheme: multiplexed
  update_sequence: [runner, upper]
  tick_s: 0.1
  horizon: 5
  weights: {q_target: 1.0, q_formation: 1.0, r: 0.1}
  limits: {v_max_mps: 1.0, a_max_mps2: 6.0}
  d_safe_m: 0.5
  d_com_m: 10.0
  robust: {enabled: false}
  inter_sample: true
  solver: {node_limit: 2000}

groups:
  - {name: low,  leader: runner, target_m: [8, 0, 2]}
  - {name: high, leader: upper,  target_m: [5, 0, 3]}

disturbances:
  seed: 1   # any seed: `--seed N` varies the kicks (and the turbulence of the variant)
  kicks: {bound_m: 0.01, axes: [x, y, z], every_ticks: 3, start_s: 0.1}

success:
  targets:
    - {vehicle: runner, position_m: [8, 0, 2], tolerance_m: 0.3, deadline_s: 9.5}
  expect_collisions: false

variants:
  aero_off:
    description: the same run with downwash and ground effect off
    physics.aero.downwash.enabled: false
    physics.aero.ground_effect.enabled: false
  turbulence:
    description: plus light Dryden turbulence (W20 = 7.7 m/s at h = 2 m, mean wind 2 m/s to +y)
    disturbances.wind.turbulence: {model: dryden, mean_wind_mps: 2.0, direction_rad: 1.5707963267948966, wind_at_6m_mps: 7.7, altitude_m: 2.0}

outputs: {video: false, fps: 30, resolution: [1280, 720], camera: perspective}
