# An enabled robot whose initial position holds a NaN.
robots:
  cf1: {enabled: true, initial_position: [0.0, 0.0, 0.0]}
  cf3: {enabled: true, initial_position: [0.0, .nan, 0.0]}
