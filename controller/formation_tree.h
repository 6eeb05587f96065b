// Groups, formation shapes and the formation tree (P4, P12; controller.md §5, §9).
// A group is a leader plus wingmen; the formation gives every wingman a parent (another member)
// and a separation vector L = p_wingman − p_parent (15). The parent relation must be a tree rooted
// at the leader: every wingman has a path to its leader (Sec. 4's controllability assumption).
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

namespace skein::controller {

// How a formation is given. Named shapes are laid out in the world frame relative to the
// direction of travel `heading_rad` (about +z, 0 = +x): "forward" f = (cos h, sin h), "right"
// r = (sin h, −cos h). Wingmen are the group's members after the leader, in the given order.
//   line    — abreast to the right, a chain:  w_k's parent w_{k−1} (w_1's the leader), L = s·r
//             (Case 5: heading 0, spacing 3 → wingmen at (0,−3), (0,−6)).
//   column  — in trail, a chain: L = −s·f.
//   V       — two chained arms, odd wingmen on the left, even on the right: L = −s·f ± s·r·(∓1)
//             (w_1 left of the leader, w_2 right, w_3 left of w_1, ...).
//   wedge   — the same slots as V, but every wingman's parent is the leader (a star tree):
//             w at arm depth n has L = n(−s·f ± s·r).
//   custom  — `parents` and `separations_m` given per wingman (same order as members[1..]);
//             the scenario file's custom shape gives offsets from the leader (parent = leader).
// In 3D (dims = 3) named shapes lie in the horizontal plane (L_z = 0).
enum class FormationShape { line, column, v, wedge, custom };
const char* to_string(FormationShape shape);

struct FormationSpec {
  FormationShape shape = FormationShape::line;
  double spacing_m = 1.0;  // s > 0 for named shapes
  double heading_rad = 0.0;
  std::vector<int> parents;  // custom only: vehicle index of each wingman's parent
  std::vector<Eigen::VectorXd> separations_m;  // custom only: L per wingman (dims entries)
};

struct GroupSpec {
  std::string name;
  std::vector<int> members;  // vehicle indices; members[0] is the leader
  Eigen::VectorXd target_m;  // the leader's target p_f (dims entries)
  FormationSpec formation;
};

// The resolved formation of one group: per member its parent (−1 for the leader) and L.
struct FormationTree {
  std::string group;
  int leader = -1;
  std::vector<int> members;
  std::vector<int> parent;                    // parallel to members
  std::vector<Eigen::VectorXd> separation_m;  // parallel to members (zero for the leader)
  Eigen::VectorXd target_m;
  int parent_of(int vehicle) const;  // −1 if leader or not a member
  Eigen::VectorXd separation_of(int vehicle) const;
  // The member's slot relative to the leader: the separations summed along its parent chain
  // (zero for the leader and for a vehicle that is not a member).
  Eigen::VectorXd offset_from_leader(int vehicle) const;
  bool contains(int vehicle) const;
};

// Resolve a group's formation into a tree and check it: members distinct and in [0, vehicle_count),
// target of size dims and finite, spacing > 0, custom parents members of the group,
// and every wingman reaches the leader by following parents (no cycles, no cut-off wingman).
// Throws std::invalid_argument naming the group, the field and the bad value.
FormationTree build_formation_tree(const GroupSpec& group, int dims, int vehicle_count);

// All groups together: every vehicle in exactly one group (throws otherwise, naming the vehicle).
std::vector<FormationTree> build_formation(const std::vector<GroupSpec>& groups, int dims,
                                           int vehicle_count);

}  // namespace skein::controller
