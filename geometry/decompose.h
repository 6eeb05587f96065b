// Exact convex decomposition of one closed, consistently oriented non-convex surface (an L, a U,
// a gate frame whose posts and beam are one surface) by plane cuts through its reflex edges
// (docs/geometry.md "Convex decomposition"). The solid is cut recursively, each cut by a plane
// through the deepest remaining reflex (concave) edge, until every part is convex or the piece
// limit is reached. The parts partition the solid and each piece is its part's convex hull, so
// the union of the pieces always contains the solid; when every part is convex (`complete`) the
// union is the solid: the pieces are exact.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/stop.h"
#include "geometry/mesh.h"

namespace skein::geometry {

class ConvexPolytope;

struct ConvexDecompositionOptions {
  // more parts than this: stop cutting and report complete = false (a caller refuses or hulls)
  std::size_t max_pieces = 32;
  // an edge is reflex when a corner of the triangle across it lies more than this above the
  // triangle's plane (metres; the same test as load_mesh's convexity check). 0: 1e-6 × diagonal.
  double reflex_tol_m = 0.0;
  // vertices within this distance of a cut plane are on it (metres). 0: 1e-7 × diagonal.
  double plane_tol_m = 0.0;
  // a part whose hull exceeds its volume by at most this fraction is convex (load_mesh's
  // convexity_rel_tol): shallow folds of a float-rounded file are not cut
  double volume_rel_tol = 1e-6;
  // false (exact decomposition): parts are cut in the order they were made (breadth first).
  // true (the conservative approximation of a body that cannot be cut exactly within the limit):
  // the part whose hull exceeds it by the most volume is cut next, so the limit is spent where
  // the hulls give away most (V-HACD's concavity order; the cuts themselves are the same)
  bool most_concave_first = false;
  // > 0: a part whose hull lies within this distance of it everywhere (pocket_depth below: no
  // point of the hull farther than this from the part) is not cut: it stays as its hull and the
  // decomposition is not complete (the concavity threshold of V-HACD and CoACD, as a distance).
  // A pocket narrower than a vehicle's radius is no room for one, and a cut costs the controller
  // a disjunction. 0: cut while a part has a reflex edge (an exact decomposition).
  double concavity_m = 0.0;
  // polled between cuts: a stop throws skein::Interrupted naming `stage`
  StopToken stop;
  std::string stage = "convex decomposition";
};

struct ConvexPiece {
  TriangleMesh part;                           // the part of the solid: closed, outward
  std::shared_ptr<const ConvexPolytope> hull;  // its convex hull (the piece)
  double part_volume_m3 = 0.0;
  double hull_volume_m3 = 0.0;
  // the part has no reflex edge, or its hull adds at most volume_rel_tol of its volume: the hull
  // is the part (to that tolerance)
  bool convex = false;
};

struct ConvexDecomposition {
  std::vector<ConvexPiece> pieces;  // in a deterministic order (the order parts were finished)
  // every part convex: the pieces' union is the solid (else it contains the solid)
  bool complete = false;
  // when complete, pieces.size(); otherwise the number of parts when the work stopped, a lower
  // bound on what an exact decomposition by these cuts would need
  std::size_t pieces_needed = 0;
  int cuts = 0;                   // planes applied
  double solid_volume_m3 = 0.0;   // the input's enclosed volume
  double pieces_volume_m3 = 0.0;  // sum of the pieces' hull volumes (>= the solid's)
  // why the work stopped short when !complete and the limit was not the reason (e.g. no cut
  // plane through a reflex edge split the part); empty otherwise
  std::string stopped_because;
  // parts left as their hulls by concavity_m (their pocket_depth at most it), and the deepest
  // pocket among them (metres, pocket_depth's estimate)
  int filled = 0;
  double filled_depth_m = 0.0;
};

// Grid cells along a hull's longest side that pocket_depth samples at most (the spacing grows
// past the one asked for on a hull this many times larger than it).
inline constexpr int kPocketMaxCells = 24;

struct PocketDepth {
  double depth_m = 0.0;    // the largest distance to the part of a grid point near the hull
  double spacing_m = 0.0;  // the grid's spacing (its largest cell side)
  int samples = 0;         // grid points outside the part and near the hull, measured
};

// The farthest a point of `hull` (a convex polytope containing the closed, outward surface
// `part`) lies from the part: h = max over p in hull \ part of dist(p, part), the one-sided
// Hausdorff distance from hull to part. h bounds the clearance the hull gives away anywhere
// (d(p, hull) >= d(p, part) - h for every point p), and no ball of radius above h fits between
// the part and its hull. Estimated on a grid over the hull's box with spacing `spacing_m` (coarser
// on a hull more than kPocketMaxCells spacings long), points inside the part left out (ray
// parity along each grid column) and the rest measured by FCL against a BVH of the part, then
// climbed from the deepest grid points inside the hull (a compass search up the distance,
// staying in the hull): the estimate is within spacing·√3/2 of h either way, and the climb
// usually closes most of that (the benchmark's 100 k-face torus to 1e-4 m of its analytic value,
// against 0.06 m from the grid alone at spacing 0.09 m). Returns as
// soon as the estimate passes `stop_above_m`. O(F log F + cells); polls `stop` once per grid row.
PocketDepth pocket_depth(const TriangleMesh& part, const ConvexPolytope& hull, double spacing_m,
                         double stop_above_m = std::numeric_limits<double>::infinity(),
                         const StopToken& stop = {}, const std::string& stage = "");

// Decomposes `solid` (closed, consistently oriented outwards, one body). Throws
// std::invalid_argument if the input is not closed and oriented or encloses no volume; never
// returns an incomplete decomposition with more than max_pieces parts' worth of work.
ConvexDecomposition decompose_convex(const TriangleMesh& solid,
                                     const ConvexDecompositionOptions& options = {});

// One convex piece of a mesh file: `load` is what load_mesh_bodies gives for a convex body (the
// piece's hull as `mesh` and `hull`, its part as `source_mesh`, not hulled), and for a piece cut
// from a non-convex body which one: `piece` (1-based) of `pieces`, of `body_label` ("body 2 of
// 3", "" for a one-body file), the body's enclosed volume, the sum of its pieces' volumes (equal
// up to rounding: the pieces are exact) and the number of plane cuts. pieces == 0: a body that
// was convex as authored, or (decompose = false) hulled.
struct MeshPiece {
  MeshLoadResult load;
  int piece = 0;
  int pieces = 0;
  std::string body_label;
  double body_volume_m3 = 0.0;
  double body_pieces_volume_m3 = 0.0;
  int body_cuts = 0;
  // a body kept as its hull because its exact decomposition failed (only with hull_if_not_exact):
  // why, as the refusal would have said it ("needs 40 convex pieces; the limit is 32 ..."); the
  // hull's own warning stays in load.warnings. Also set on the pieces of an approximate
  // decomposition (below), where it says why the pieces are not exact.
  std::string not_decomposed_because;
  // A piece of an approximate decomposition (hull_if_not_exact, a body that cannot be cut into
  // exact pieces within max_pieces): its hull `load.hull` contains its part `load.source_mesh`
  // (closed, outward, a sub-solid of the body) but is not equal to it. The parts partition the
  // body, so the union of the pieces contains the body and the union of the parts is the body:
  // the controller avoids the hulls (conservative), the ground truth checks the parts (exact).
  bool approximate = false;
  // for every piece of a decomposed body: the volume of the body's single hull
  double body_hull_volume_m3 = 0.0;
  // of an approximate decomposition: its parts left as their hulls by concavity_m, and the
  // deepest pocket among them (the file's units, pocket_depth's estimate)
  int body_filled = 0;
  double body_filled_depth = 0.0;
};

// The polytope's faces close up as FCL's Convex requires (every edge of the face lists in
// exactly two faces, every vertex in some face: fcl::Convex::ValidateTopology). A nearly flat
// hull (a sliver piece of a float-rounded file) can fail it, and FCL would then stop the run
// with an internal error; the loaders refuse such a piece by name instead.
bool faces_close(const ConvexPolytope& P);

// load_mesh_bodies, and then (decompose) every closed body that is not convex cut into exact
// convex pieces, in body order. A body whose exact decomposition fails (needs more than
// max_pieces, cannot be completed, or has a degenerate piece) is refused: MeshLoadError naming
// the file, the body, the count needed (the cutting looks on to twice the limit) and the limit;
// with hull_if_not_exact it is flown as the pieces of an approximate decomposition instead: the
// same plane cuts, most concave part first, up to max_pieces parts, each piece its part's hull
// (conservative: the pieces contain the body, and give away no more volume than the body's hull,
// since the cuts separate the parts' hulls); `approximate` marks the pieces whose part is not
// convex and `not_decomposed_because` says why the pieces are not exact — never a silent
// approximation. The approximation cuts no part whose pieces lie within concavity_m of it
// (ConvexDecompositionOptions::concavity_m; 0: cut to max_pieces): a large body first cut exactly
// is unaffected. If even that fails (a degenerate piece, no clean cut), the body is kept as its
// hull, with its hull warning.
// decompose = false: load_mesh_bodies as is (a non-convex body hulled, with its warning). A stop
// request throws skein::Interrupted.
std::vector<MeshPiece> load_mesh_pieces(const std::string& path, const MeshLoadOptions& options,
                                        bool decompose, std::size_t max_pieces = 32,
                                        bool hull_if_not_exact = false, double concavity_m = 0.0);

}  // namespace skein::geometry
