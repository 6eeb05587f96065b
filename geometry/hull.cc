// Qhull wrapper: every Qhull call in the project goes through here, with Qhull's own printing
// redirected into a string (the library never prints) and its errors turned into exceptions.
#include <libqhullcpp/Qhull.h>
#include <libqhullcpp/QhullError.h>
#include <libqhullcpp/QhullFacet.h>
#include <libqhullcpp/QhullFacetList.h>
#include <libqhullcpp/QhullVertex.h>
#include <libqhullcpp/QhullVertexSet.h>

#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "geometry/hull_internal.h"

namespace skein::geometry::internal {

RawHull qhull_3d(const std::vector<Eigen::Vector3d>& points) {
  std::vector<double> coords;
  coords.reserve(points.size() * 3);
  for (const auto& p : points) {
    coords.push_back(p.x());
    coords.push_back(p.y());
    coords.push_back(p.z());
  }
  std::ostringstream qhull_messages;
  RawHull out;
  try {
    orgQhull::Qhull qh;
    qh.setOutputStream(&qhull_messages);
    qh.setErrorStream(&qhull_messages);
    // Default options: Qhull merges facets that are coplanar within its precision, so a cube
    // comes back with 6 facets, not 12 triangles.
    qh.runQhull("skein", 3, static_cast<int>(points.size()), coords.data(), "");
    // vertex ids are Qhull's own (not the input order); map them to positions in `vertices`
    std::unordered_map<unsigned, int> index;
    for (const auto& vertex : qh.vertexList()) {
      const double* c = vertex.point().coordinates();
      index.emplace(vertex.id(), static_cast<int>(out.vertices.size()));
      out.vertices.emplace_back(c[0], c[1], c[2]);
    }
    for (const auto& facet : qh.facetList()) {
      const auto plane = facet.hyperplane();
      const double* n = plane.coordinates();
      out.normals.emplace_back(n[0], n[1], n[2]);
      // Qhull: n'x + offset <= 0 inside.
      out.offsets.push_back(-plane.offset());
      std::vector<int> on;
      for (const auto& vertex : facet.vertices()) on.push_back(index.at(vertex.id()));
      out.facet_vertices.push_back(std::move(on));
    }
  } catch (const orgQhull::QhullError& e) {
    throw std::invalid_argument(std::string("convex hull failed (Qhull): ") + e.what());
  }
  return out;
}

}  // namespace skein::geometry::internal
