# hostile case: YAML alias expansion bomb (9^9 nodes if expanded)
name: tiny
dims: 2
altitude_m: 1.0
workspace: {min_m: [-5, -5, 0], max_m: [10, 5, 5]}
physics: {step_s: 0.0025}
duration_s: 2
vehicles:
  - {name: leader, position_m: [0, 0]}
  - {name: wing, position_m: [0, -1]}
controller:
  update_sequence: [leader, wing]
  tick_s: 0.1
  horizon: 3
obstacles:
  - {name: block, mesh: obstacles/box_prism.obj, position_m: [4, 0, 0]}
groups:
  - {name: fleet, leader: leader, members: [wing], shape: line, spacing_m: 1.0, target_m: [8, 0]}
bomb:
  a0: &a0 [x, x, x, x, x, x, x, x, x]
  a1: &a1 [*a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0]
  a2: &a2 [*a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1]
  a3: &a3 [*a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2]
  a4: &a4 [*a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3]
  a5: &a5 [*a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4]
  a6: &a6 [*a5, *a5, *a5, *a5, *a5, *a5, *a5, *a5, *a5]
  a7: &a7 [*a6, *a6, *a6, *a6, *a6, *a6, *a6, *a6, *a6]
  a8: &a8 [*a7, *a7, *a7, *a7, *a7, *a7, *a7, *a7, *a7]
  a9: &a9 [*a8, *a8, *a8, *a8, *a8, *a8, *a8, *a8, *a8]
