# One enabled robot: fewer than the tiny scenario's two vehicles.
robots:
  cf1: {enabled: true, uri: radio://0/80/2M/E7E7E7E701, initial_position: [0.0, 0.0, 0.0], type: cf21}
  cf2: {enabled: false, uri: radio://0/80/2M/E7E7E7E702, initial_position: [0.0, -1.0, 0.0], type: cf21}
