# The run viewer and the sweep dashboard (docs/viewer.md): reads a run folder (or a sweep folder)
# and writes one self-contained HTML page. Reads files only: no physics, controller or renderer.
skein_library(view
  PUBLIC_DEPS skein::core
  PRIVATE_DEPS nlohmann_json::nlohmann_json
  PRIVATE_HEADERS embedded_assets.h)
# three.js (Debian: libjs-three, r111) and its OrbitControls are embedded into the library at build
# time, with the page's own script and style (page.js, page.css): the skein binary (and the
# installed library) then write a working viewer on a machine without the package, and nothing is
# fetched or read at view time. Without the package the build still succeeds; the viewer then
# refuses with a message naming the package (embedded_assets.h).
find_file(SKEIN_THREE_JS three.min.js PATHS /usr/share/javascript/three NO_DEFAULT_PATH)
find_file(SKEIN_THREE_ORBIT OrbitControls.js PATHS /usr/share/javascript/three/examples/js/controls
  NO_DEFAULT_PATH)
if(NOT SKEIN_THREE_JS OR NOT SKEIN_THREE_ORBIT)
  message(WARNING "skein: three.js not found (Debian package libjs-three, /usr/share/javascript/three): "
    "skein view and viewer.html will refuse until it is installed and CMake is re-run")
  set(three "")
  set(orbit "")
else()
  set(three ${SKEIN_THREE_JS})
  set(orbit ${SKEIN_THREE_ORBIT})
endif()
set(embedded ${CMAKE_CURRENT_BINARY_DIR}/embedded_assets.cc)
add_custom_command(OUTPUT ${embedded}
  COMMAND ${CMAKE_COMMAND} -DOUT=${embedded} "-DTHREE=${three}" "-DORBIT=${orbit}"
          -DPAGE_JS=${CMAKE_CURRENT_SOURCE_DIR}/page.js -DPAGE_CSS=${CMAKE_CURRENT_SOURCE_DIR}/page.css
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake ${CMAKE_CURRENT_SOURCE_DIR}/page.js
          ${CMAKE_CURRENT_SOURCE_DIR}/page.css ${three} ${orbit}
  COMMENT "Embedding three.js and the viewer's page into skein_view"
  VERBATIM)
target_sources(skein_view PRIVATE ${embedded})
target_include_directories(skein_view PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
