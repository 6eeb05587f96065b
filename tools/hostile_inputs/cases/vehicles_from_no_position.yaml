# tiny.yaml with its starts from a Crazyswarm2 robots file (vehicles_from): a robot without initial_position
name: tiny
dims: 2
altitude_m: 1.0
workspace: {min_m: [-5, -5, 0], max_m: [10, 5, 5]}
physics: {step_s: 0.0025}
duration_s: 2
vehicles_from: {file: cf_no_position.yaml, takeoff_height_m: 1.0}
vehicles:
  - {name: leader}
  - {name: wing}
controller:
  update_sequence: [leader, wing]
  tick_s: 0.1
  horizon: 3
obstacles:
  - {name: block, mesh: obstacles/box_prism.obj, position_m: [4, 0, 0]}
groups:
  - {name: fleet, leader: leader, members: [wing], shape: line, spacing_m: 1.0, target_m: [8, 0]}
