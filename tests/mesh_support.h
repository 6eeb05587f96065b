// Test meshes made in code (issue 24's tests in geometry/, controller/ and cosim/): points on an
// ellipsoid (a Fibonacci lattice), a UV sphere (convex, fast to make at 10⁶ triangles) and a binary
// STL writer. Header only; plain Eigen.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace skein::test {

// n points on the ellipsoid centre + diag(semi_axes) · unit sphere, each coordinate rounded to
// float when `as_float` (what a binary STL stores).
inline std::vector<Eigen::Vector3d> ellipsoid_points(int n, const Eigen::Vector3d& semi_axes,
                                                     const Eigen::Vector3d& centre,
                                                     bool as_float = true) {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n;
    const double r = std::sqrt(1.0 - z * z);
    const double phi = M_PI * (1.0 + std::sqrt(5.0)) * (i + 0.5);
    Eigen::Vector3d q =
        centre + Eigen::Vector3d(r * std::cos(phi), r * std::sin(phi), z).cwiseProduct(semi_axes);
    if (as_float) q = q.cast<float>().cast<double>();
    p.push_back(q);
  }
  return p;
}

// A UV sphere of radius 0.5 m (rings × segments, convex: the vertices lie on one sphere and every
// quad between two rings is planar): about 2·rings·segments triangles, outward.
inline void uv_sphere(int rings, int segments, std::vector<Eigen::Vector3d>& v,
                      std::vector<std::array<int, 3>>& t) {
  v.assign(1, Eigen::Vector3d(0, 0, 0.5));
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double th = M_PI * i / rings, ph = 2 * M_PI * j / segments;
      v.emplace_back(0.5 * std::sin(th) * std::cos(ph), 0.5 * std::sin(th) * std::sin(ph),
                     0.5 * std::cos(th));
    }
  v.emplace_back(0, 0, -0.5);
  const int south = static_cast<int>(v.size()) - 1;
  auto at = [&](int i, int j) { return 1 + (i - 1) * segments + (j % segments); };
  t.clear();
  for (int j = 0; j < segments; ++j) {
    t.push_back({0, at(1, j), at(1, j + 1)});
    t.push_back({south, at(rings - 1, j + 1), at(rings - 1, j)});
  }
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      t.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      t.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
}

// A binary STL of the triangles (float coordinates, zero normals); with `alternate_winding` every
// other triangle is written reversed (a CAD export whose faces are not consistently wound).
inline void write_binary_stl(const std::filesystem::path& file,
                             const std::vector<Eigen::Vector3d>& v,
                             const std::vector<std::array<int, 3>>& t,
                             bool alternate_winding = false) {
  std::ofstream f(file, std::ios::binary);
  const std::string header(80, ' ');
  f.write(header.data(), 80);
  const auto n = static_cast<uint32_t>(t.size());
  f.write(reinterpret_cast<const char*>(&n), 4);
  std::vector<char> buf(t.size() * 50, 0);
  char* p = buf.data();
  for (std::size_t k = 0; k < t.size(); ++k) {
    std::array<int, 3> tr = t[k];
    if (alternate_winding && k % 2 == 1) std::swap(tr[1], tr[2]);
    float rec[12] = {0, 0, 0};
    for (int c = 0; c < 3; ++c)
      for (int d = 0; d < 3; ++d)
        rec[3 + 3 * c + d] = static_cast<float>(v[static_cast<std::size_t>(tr[c])](d));
    std::memcpy(p, rec, sizeof rec);
    p += 50;  // 48 bytes of floats, 2 attribute bytes (zero)
  }
  f.write(buf.data(), static_cast<std::streamsize>(buf.size()));
}

}  // namespace skein::test
