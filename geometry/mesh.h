// Triangle meshes as plain data: what mesh files load into, what the convex hull and the
// renderer consume. Units are metres in the frame the mesh was authored in.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

namespace skein::geometry {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices_m;    // positions, metres
  std::vector<std::array<int, 3>> triangles;  // indices into vertices_m, counter-clockwise seen from outside
};

}  // namespace skein::geometry
