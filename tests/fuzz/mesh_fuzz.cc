// Fuzz target: the mesh loader (geometry/mesh.h, assimp underneath) and the convex polytope
// the scenario loader builds from a loaded obstacle (cosim/scenario.cc, load_obstacle_mesh).
//
// Input: the first byte picks the file extension (byte % 3: 0 obj, 1 stl, 2 ply; the seeds use
// '0', '1', '2'), the remaining bytes are the file. std::invalid_argument (MeshLoadError is one)
// is the documented refusal; anything else that escapes, a crash or a sanitizer report is a
// finding.
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/mesh.h"
#include "geometry/polytope.h"
#include "tests/fuzz/fuzz_support.h"

namespace {
constexpr std::array<const char*, 3> kExtensions = {"obj", "stl", "ply"};
}

namespace skein::fuzz {
std::vector<uint8_t> seed_to_input(const std::filesystem::path& seed_file) {
  const std::string ext = seed_file.extension().string();
  char selector = '0';
  if (ext == ".stl" || ext == ".STL") selector = '1';
  if (ext == ".ply" || ext == ".PLY") selector = '2';
  std::vector<uint8_t> input = read_file_bytes(seed_file);
  input.insert(input.begin(), static_cast<uint8_t>(selector));
  return input;
}
}  // namespace skein::fuzz

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string name = std::string("mesh.") + kExtensions[data[0] % kExtensions.size()];
  const std::filesystem::path file = skein::fuzz::write_temp_file(
      name, std::string_view(reinterpret_cast<const char*>(data) + 1, size - 1));
  skein::geometry::MeshLoadResult res;
  try {
    res = skein::geometry::load_mesh(file.string());
  } catch (const std::invalid_argument& e) {
    skein::fuzz::note("refused", e.what());
    return 0;
  }
  // the scenario loader's next steps, at the identity pose and unit scale
  try {
    const auto P = skein::geometry::ConvexPolytope::from_points(res.mesh.vertices_m);
    (void)P.is_vertical_prism(1e-6);
    (void)P.bounding_box();
    skein::fuzz::note("loaded", std::to_string(res.mesh.vertices_m.size()) + " vertices, " +
                                    std::to_string(P.num_faces()) + " faces");
  } catch (const std::invalid_argument& e) {
    skein::fuzz::note("no polytope", e.what());
  }
  return 0;
}
