# Scenario loading and validation, the co-simulation loop, metrics, logs and outputs.
# The only place where physics, controller and renderer meet.
skein_library(cosim
  PUBLIC_DEPS skein::geometry skein::sim skein::controller skein::render
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json skein::view
  PRIVATE_HEADERS yaml_reader.h scenario_loader.h cosim_impl.h cosim_metrics.h fault_injector.h
    log_sink.h run_internal.h)
# Default folder for mesh files named relative to assets/ (SKEIN_ASSETS_DIR overrides at run time).
target_compile_definitions(skein_cosim PRIVATE SKEIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
