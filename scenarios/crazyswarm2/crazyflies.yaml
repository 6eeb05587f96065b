# A Crazyswarm2 robots file, in the layout of IMRCLab/crazyswarm2's crazyflie/config/crazyflies.yaml
# (fileversion 3): three robots on the ground of a lab arena, one of them disabled. Read by
# scenarios/crazyflies_lab.yaml (`vehicles_from:`): Skein reads `enabled` and `initial_position`
# only; the other keys are Crazyswarm2's. Kept in a subfolder: it is not a scenario.
fileversion: 3

robots:
  cf231:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E7E7
    initial_position: [-1.5, 0.0, 0.0]
    type: cf21
  cf5:
    enabled: false   # on the charger: Crazyswarm2 leaves it out, so does Skein
    uri: radio://0/80/2M/E7E7E7E705
    initial_position: [0.0, -0.5, 0.0]
    type: cf21
  cf6:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E706
    initial_position: [-2.0, 0.6, 0.0]
    type: cf21
  cf7:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E707
    initial_position: [-2.0, -0.6, 0.0]
    type: cf21

robot_types:
  cf21:
    motion_capture:
      tracking: "librigidbodytracker"
      marker: default_single_marker
      dynamics: default
    big_quad: false
