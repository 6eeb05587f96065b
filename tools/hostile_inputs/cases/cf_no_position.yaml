# An enabled robot without initial_position.
robots:
  cf1: {enabled: true, initial_position: [0.0, 0.0, 0.0]}
  cf3: {enabled: true, uri: radio://0/80/2M/E7E7E7E703, type: cf21}
