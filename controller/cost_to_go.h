// Obstacle-aware cost-to-go (Bellingham, Kuwata & How 2003; docs/robust_design.md §3): a
// visibility graph over the vertices of the inflated convex obstacles plus the target, with
// Dijkstra distances to the target. The MPC uses it so that the leader's terminal cost measures the
// way around the walls instead of the straight line through them (which makes it stall in front
// of a wall). Plain data in, plain data out; Eigen only; deterministic (indices, never pointers).
#pragma once

#include <Eigen/Dense>
#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

namespace skein::controller {

// One obstacle as the cost-to-go sees it: {p : A p ≤ b}, rows with unit 2-norm, A with `dims`
// columns, ALREADY INFLATED by the caller (r_v + b‖a_f‖₁ in §3, so every node is a valid hover
// point). Unbounded polyhedra (a half-plane, a wedge) are allowed: they block, and contribute the
// vertices they have.
struct CostToGoObstacle {
  int id = -1;  // the caller's label, only used in messages
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
};

// Per obstacle, a node's faces (CostToGoNode::clear_faces), immutable once made and shared by the
// copies of a node (with_target copies every node of a graph at each solve: a city's 800 nodes
// × 200 obstacles of small lists would be 160 000 allocations).
class FaceLists {
 public:
  FaceLists() = default;
  explicit FaceLists(std::vector<std::vector<int>> lists)
      : p_(std::make_shared<const std::vector<std::vector<int>>>(std::move(lists))) {}
  std::size_t size() const { return p_ ? p_->size() : 0; }
  const std::vector<int>& operator[](std::size_t k) const { return (*p_)[k]; }
  bool operator==(const FaceLists& o) const {
    return size() == o.size() && (size() == 0 || *p_ == *o.p_);
  }

 private:
  std::shared_ptr<const std::vector<std::vector<int>>> p_;
};

struct CostToGoNode {
  Eigen::VectorXd p;  // position (dims)
  double dist_m = 0;  // shortest-path length to the target; +inf if the target is unreachable
  // Index of the next node on the shortest path; -1 for the target itself (node 0) and for an
  // unreachable node (dist_m = +inf tells them apart).
  int next = -1;
  // Per obstacle (input order): the faces f, ascending, with a_f'p ≥ b_f − kCostToGoTolM, i.e. p on
  // their outer side. A point c on the same side of one of these faces as p, for every obstacle,
  // sees p (the MIQP's "c sees node n" rows). Never empty: no node is strictly inside an obstacle.
  FaceLists clear_faces;
};

// Geometric tolerance (metres): a segment "enters" an obstacle only if it goes deeper than this
// into it (the test clips against the polytope eroded by this much). So touching a face or a
// vertex, or running along a face, does not count, whatever the rounding.
inline constexpr double kCostToGoTolM = 1e-9;

class CostToGoGraph {
 public:
  // dims 2 or 3.
  // Nodes: node 0 is the target; then, obstacle by obstacle (input order), its vertices (2D: the
  // intersections of two face lines that satisfy every other face of the obstacle; 3D: of three
  // face planes; vertices where more faces meet are found once), each pushed outward by push_m
  // along the normalised sum of the normals of the faces active there (so it is strictly outside
  // its own obstacle, and a segment between two nodes along one face does not graze it), and
  // dropped if then strictly inside any obstacle. A right-angled corner pushed by push_m moves
  // push_m/√2 off each of its faces; tools/robust_study/cost_to_go.py moves its corners ε off
  // each face (box inflated by ε), which is push_m = ε·√2 here.
  // Edges: node pairs whose open segment enters no obstacle's interior (visible()).
  // Dijkstra from the target gives dist_m and next.
  // Cost: vertex enumeration O(F² · F) per 2D obstacle (F⁴ in 3D), edges O(V²) segment tests,
  // each over the obstacles of the grid cells the segment crosses (from 16 obstacles on; below,
  // over all), Dijkstra O(E log V).
  // Note on 3D: shortest paths around polyhedra pass through edge interiors, so a vertex graph
  // gives an upper bound of the true 3D geodesic (exact in 2D up to the push).
  // Throws std::invalid_argument naming the field and value: dims not 2/3, target of the wrong size
  // or non-finite, an obstacle with no faces, A not faces × dims, b not faces, non-finite data,
  // a row whose norm is not 1 (±1e-6), push_m negative or non-finite, the target strictly inside
  // an obstacle (deeper than kCostToGoTolM).
  static CostToGoGraph build(int dims, const Eigen::VectorXd& target,
                             const std::vector<CostToGoObstacle>& obstacles, double push_m = 0.05);

  // The same obstacles and vertex nodes (their edges are kept: they do not depend on the target)
  // with node 0 moved to `target`, its edges and every node's dist_m / next recomputed: O(V·ΣF +
  // V²) instead of build()'s O(V²·ΣF). For a target that moves every solve (a wingman's slot).
  // Equals build(dims, target, obstacles, push_m) node for node. Throws std::invalid_argument as
  // build() does for a target of the wrong size, non-finite, or strictly inside an obstacle.
  CostToGoGraph with_target(const Eigen::VectorXd& target) const;

  int dims() const { return dims_; }
  const std::vector<CostToGoNode>& nodes() const { return nodes_; }
  const std::vector<CostToGoObstacle>& obstacles() const;

  // True if the open segment (a, b) enters no obstacle's interior by more than kCostToGoTolM
  // (exact Cyrus–Beck clipping against each H-polytope). a == b: true unless a is inside.
  // Throws std::invalid_argument if a or b is not dims long or not finite (as for the queries
  // below).
  bool visible(const Eigen::VectorXd& a, const Eigen::VectorXd& b) const;

  // Up to `count` node indices (the target, node 0, included) visible from p with a finite
  // dist_m, sorted by ‖p − n‖₂ + dist_m(n) ascending, ties by index. count ≥ 0 (else throws).
  std::vector<int> best_visible(const Eigen::VectorXd& p, int count) const;

  // min over the visible nodes n of ‖p − n‖₂ + dist_m(n); +inf if p sees no node with finite dist.
  // Equals ‖p − target‖₂ when the target is visible (triangle inequality).
  double cost_to_go(const Eigen::VectorXd& p) const;

  // The first node of p's shortest path (the argmin of cost_to_go; the target, 0, when visible);
  // -1 if none.
  int carrot(const Eigen::VectorXd& p) const;

 private:
  // One obstacle, row-major faces for the inner loop of the clipping test, and its bounding box
  // when it is provably bounded (a segment whose box misses it cannot enter it: most pairs of a
  // large field are decided by a few comparisons).
  struct Faces {
    int count = 0;
    std::vector<double> a;  // count × dims, row-major
    std::vector<double> b;  // count
    bool has_box = false;
    double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  };

  // A uniform grid over the bounded obstacles' boxes, so that a segment tests only the obstacles
  // in the cells it crosses (a city of 200 buildings costs what its neighbourhood does, not 200
  // box tests per segment). Each obstacle is listed in every cell its box (grown by a millionth of
  // a cell) overlaps; the unbounded ones are tested by every segment. Only a speed-up: a segment
  // is blocked by an obstacle only inside the obstacle's box, every cell of that box lists it, and
  // the walk visits every cell the segment crosses, so the answer is the plain loop's.
  struct Grid {
    bool on = false;
    int n[3] = {1, 1, 1};
    double origin[3] = {0, 0, 0}, cell[3] = {1, 1, 1};
    std::vector<int> start;      // cell c's obstacles: items[start[c] .. start[c + 1])
    std::vector<int> items;      // obstacle indices
    std::vector<int> unbounded;  // obstacles without a box
  };

  void check_point(const Eigen::VectorXd& p, const char* name) const;
  void set_clear_faces(CostToGoNode& node) const;  // from node.p
  void shortest_paths();                           // dist_m, next (Dijkstra)
  static Grid make_grid(int dims, const std::vector<Faces>& faces);
  bool visible_unchecked(const double* a, const double* b) const;
  // whether the segment a + t (b − a), t in (0, 1), enters obstacle k (its box already known to
  // overlap the segment's box or not: `slo`, `shi` are the segment's box)
  bool enters(const Faces& F, const double* a, const double* d, const double* slo,
              const double* shi) const;

  // What does not depend on the target, built once by build() and shared read-only by the graphs
  // with_target makes from it (so a retargeted graph copies no matrix of V² lengths)
  struct Shared {
    std::vector<CostToGoObstacle> obstacles;
    std::vector<Faces> faces;
    Grid grid;
    // vertex node u's edges to the other vertex nodes (j ascending, with their lengths); node 0's
    // edges are the graph's own (len0_)
    std::vector<std::vector<std::pair<int, double>>> adj;
  };

  int dims_ = 2;
  std::shared_ptr<const Shared> s_;
  std::vector<CostToGoNode> nodes_;
  std::vector<double> len0_;  // node 0's (the target's) edge lengths, V
};

}  // namespace skein::controller
