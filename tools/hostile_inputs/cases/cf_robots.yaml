# A Crazyswarm2 robots file (crazyflie/config/crazyflies.yaml layout) for the vehicles_from cases:
# two enabled robots on the ground, one disabled.
fileversion: 3
robots:
  cf1:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E701
    initial_position: [0.0, 0.0, 0.0]
    type: cf21
  cf2:
    enabled: false
    uri: radio://0/80/2M/E7E7E7E702
    initial_position: [3.0, 3.0, 0.0]
    type: cf21
  cf3:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E703
    initial_position: [0.0, -1.0, 0.0]
    type: cf21
