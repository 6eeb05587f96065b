// CGAL's exact convex decomposition (Debian libcgal-dev: Nef_polyhedron_3 and
// convex_decomposition_3) on a closed OBJ: pieces and time. A measurement for docs/geometry.md,
// not part of the build:
//   g++ -O2 -std=c++17 tools/decompose_compare/cgal_compare.cc -lgmp -lmpfr -o /tmp/cgal_compare
//   /tmp/cgal_compare assets/gate_fused.obj
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Nef_polyhedron_3.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polyhedron_3.h>
#include <CGAL/convex_decomposition_3.h>

#include <chrono>
#include <cstdio>

#include "common.h"

using K = CGAL::Exact_predicates_exact_constructions_kernel;
using Poly = CGAL::Polyhedron_3<K>;
using Nef = CGAL::Nef_polyhedron_3<K>;

int main(int, char** argv) {
  const Obj o = read_obj(argv[1]);
  std::vector<K::Point_3> pts;
  for (const auto& p : o.v) pts.emplace_back(p[0], p[1], p[2]);
  std::vector<std::vector<std::size_t>> faces;
  for (const auto& t : o.f)
    faces.push_back({std::size_t(t[0]), std::size_t(t[1]), std::size_t(t[2])});
  Poly P;
  CGAL::Polygon_mesh_processing::polygon_soup_to_polygon_mesh(pts, faces, P);
  const auto t0 = std::chrono::steady_clock::now();
  Nef N(P);
  const auto t1 = std::chrono::steady_clock::now();
  CGAL::convex_decomposition_3(N);
  const auto t2 = std::chrono::steady_clock::now();
  int pieces = 0;
  for (auto c = ++N.volumes_begin(); c != N.volumes_end(); ++c)
    if (c->mark()) ++pieces;
  std::printf(
      "CGAL: %zu triangles: Nef built in %.3f s, decomposed in %.3f s into %d convex pieces\n",
      o.f.size(), std::chrono::duration<double>(t1 - t0).count(),
      std::chrono::duration<double>(t2 - t1).count(), pieces);
}
