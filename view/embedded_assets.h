// Internal to view/ (not installed): the text embedded at build time (view/CMakeLists.txt,
// embed.cmake) — three.js and OrbitControls from Debian's libjs-three, the page's script and style.
#pragma once

#include <string>

namespace skein::view {

struct EmbeddedAssets {
  std::string three_js;        // three.min.js (r111); empty: the package was missing at build time
  std::string orbit_controls;  // examples/js/controls/OrbitControls.js (UMD: THREE.OrbitControls)
  std::string page_js;         // view/page.js
  std::string page_css;        // view/page.css
};

// Built once on first use, then constant (a function-local constant, not mutable state).
const EmbeddedAssets& embedded_assets();

}  // namespace skein::view
