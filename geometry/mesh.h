// Triangle meshes as plain data: what mesh files load into, what the convex hull and the
// renderer consume. Units are metres in the frame the mesh was authored in.
//
// Loading (OBJ, STL, PLY through assimp) validates the file once: finite coordinates (checked as
// read, before assimp joins vertices), at least
// four non-coplanar vertices, a vertex-count and extent limit. Obstacles must be convex (the MPC's
// face disjunction (25) and the FCL ground truth both need a convex polytope): a non-convex or
// non-watertight mesh is replaced by its convex hull and the report says so and by how much the
// volume grew. The library never prints; warnings are returned. Scale and pose are the caller's.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/input_error.h"
#include "core/stop.h"

namespace skein::geometry {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices_m;  // positions, metres
  std::vector<std::array<int, 3>>
      triangles;  // indices into vertices_m, counter-clockwise seen from outside
};

// A mesh file that cannot be used: the message names the file and the problem
// ("mesh file 'x.obj': vertex 3 has a non-finite coordinate (nan)").
class MeshLoadError : public skein::InputError {
 public:
  MeshLoadError(const std::string& path, const std::string& problem);
  const std::string& path() const { return path_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string path_;
  std::string problem_;
};

// Limits applied at load; defaults are generous for obstacles measured in metres.
struct MeshLoadOptions {
  // more than this many vertices is refused (a 1 M-triangle closed mesh has ~0.5 M)
  std::size_t max_vertices = 2000000;
  // a larger file is refused before it is read (a 1 M-triangle binary STL is 50 MB, OBJ ~60 MB)
  std::uintmax_t max_file_bytes = std::uintmax_t{1} << 30;
  double max_extent_m = 10000.0;  // largest bounding-box side allowed, metres
  // Relative tolerance for "the mesh already is its convex hull": volumes agree to this fraction
  // and every vertex lies on the hull within this fraction of the bounding-box diagonal.
  double convexity_rel_tol = 1e-6;
  // true: the returned `mesh` is convex (the hull if needed) — obstacles and collision bodies.
  // false: the mesh is returned as authored (render-only meshes such as the vehicle); the
  // convexity analysis is still done and reported.
  bool make_convex = true;
  // With make_convex: an open or inconsistently oriented surface (boundary edges, e.g. a truncated
  // file) is an error rather than hulled. Render-only meshes (make_convex = false) may be open.
  bool require_closed = true;
  // load_mesh_bodies: a file with more separate bodies than this is refused (each becomes an
  // obstacle piece, one disjunction of the MPC each)
  std::size_t max_bodies = 64;
  // Polled while the file is read and between the stages after it: a stop throws
  // skein::Interrupted naming the file (core/stop.h). Default: never stops.
  StopToken stop;
};

class ConvexPolytope;

struct MeshLoadResult {
  TriangleMesh mesh;  // convex mesh when options.make_convex, else as authored
  // The convex hull of the source's vertices in the file's frame (geometry/polytope.h), as
  // computed once here: a large mesh's placed polytope is its affine image, not a second hull.
  std::shared_ptr<const ConvexPolytope> hull;
  TriangleMesh source_mesh;       // the triangles as read from the file (vertices welded)
  bool source_was_convex = true;  // closed, consistently oriented, and equal to its own hull
  bool hulled = false;            // `mesh` is the convex hull of the source, not the source
  double source_volume_m3 = 0.0;  // enclosed volume of the source (0 when not watertight)
  double hull_volume_m3 = 0.0;    // volume of the convex hull of the source vertices
  // (hull_volume − source_volume) / source_volume; 0 for convex input, +inf if the source
  // encloses no volume (open surface).
  double volume_growth_fraction = 0.0;
  bool flipped_inwards = false;  // the source was oriented inwards and was flipped (also a warning)
  // Human-readable, each naming the file; volumes are the file's as authored (unscaled). When
  // `hulled`, the hull warning is warnings.back() (a loader printing placed volumes replaces it).
  std::vector<std::string> warnings;
};

// Volumes of a loaded mesh as placed in the world, p_W = p_WB + R_WB diag(scale) p_B (any
// rotation, per-axis scale). Volumes scale by |scale_x scale_y scale_z| (an affine map sends the
// hull of the points to the hull of the mapped points), so the growth fraction is unchanged.
struct PlacedVolumes {
  double source_volume_m3 = 0.0;        // the authored solid, as placed
  double hull_volume_m3 = 0.0;          // its convex hull (what the MPC and the ground truth use)
  double volume_growth_fraction = 0.0;  // (hull − source) / source, as MeshLoadResult
};
// Throws std::invalid_argument if a scale component is zero or not finite.
PlacedVolumes placed_volumes(const MeshLoadResult& loaded, const Eigen::Vector3d& scale);

// Reads, validates and (by default) convexifies a mesh file. Throws MeshLoadError (an
// std::invalid_argument) naming the file for: missing/unreadable/truncated file, no vertices,
// non-finite coordinates (the message names the vertex: OBJ by its 'v' line, STL by facet and
// corner, PLY by its index), fewer than 4 non-coplanar vertices (flat), limits exceeded, and (with
// make_convex and require_closed) a surface that is not closed. A closed surface whose triangles
// are wound both ways is re-oriented (a warning says how many were flipped).
MeshLoadResult load_mesh(const std::string& path, const MeshLoadOptions& options = {});

// The same for a file that may hold several separate bodies (two posts and a beam: a gate): each
// connected set of triangles is loaded as load_mesh loads a file (closed, oriented, convex or
// hulled, its messages naming "body k of n"), so a non-convex obstacle given as convex bodies
// stays exact. One body: exactly load_mesh's result. Throws MeshLoadError as load_mesh, and for
// more than options.max_bodies bodies.
std::vector<MeshLoadResult> load_mesh_bodies(const std::string& path,
                                             const MeshLoadOptions& options = {});

// Enclosed volume by the divergence theorem (positive for outward-facing triangles), m^3.
double mesh_volume(const TriangleMesh& mesh);

// Axis-aligned bounds of the vertices: {min, max}. Throws std::invalid_argument if empty.
std::array<Eigen::Vector3d, 2> mesh_bounds(const TriangleMesh& mesh);

// Every undirected edge is used by exactly two triangles, once in each direction.
bool mesh_is_closed_and_oriented(const TriangleMesh& mesh);

// p_W = p_WB + scale * R_WB * p_B for every vertex (triangle order kept; a negative scale throws).
TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Matrix3d& R_WB,
                         const Eigen::Vector3d& p_WB, double scale = 1.0);

}  // namespace skein::geometry
