# Scenario loading and validation, the co-simulation loop, metrics, logs and outputs.
# The only place where physics, controller and renderer meet.
skein_library(cosim
  PUBLIC_DEPS skein::geometry skein::sim skein::controller skein::render
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json)
# Default folder for mesh files named relative to assets/ (SKEIN_ASSETS_DIR overrides at run time).
target_compile_definitions(skein_cosim PRIVATE SKEIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The MPC behind controller/formation_controller.h lands after the loop; until its implementation
# exists the loop flies the `direct` baseline for every scheme and says so in every run's summary.
if(EXISTS ${PROJECT_SOURCE_DIR}/controller/formation_controller.cc)
  set(SKEIN_COSIM_WITH_MPC 1)
else()
  set(SKEIN_COSIM_WITH_MPC 0)
  message(STATUS "cosim: controller/formation_controller.cc not found: runs use the direct baseline")
endif()
target_compile_definitions(skein_cosim PUBLIC SKEIN_COSIM_WITH_MPC=${SKEIN_COSIM_WITH_MPC})
