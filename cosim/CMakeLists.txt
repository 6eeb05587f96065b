# Scenario loading and validation, the co-simulation loop, metrics, logs and outputs.
# The only place where physics, controller and renderer meet.
skein_library(cosim
  PUBLIC_DEPS skein::geometry skein::sim skein::controller skein::render
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json)
