// Formation shapes and the formation tree (controller.md §5, §9).
#include "controller/formation_tree.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "controller/errors.h"

namespace skein::controller {
namespace {

// "group 'g'.field = value: why" (errors.h)
[[noreturn]] void bad(const GroupSpec& g, const std::string& field, const std::string& value,
                      const std::string& why) {
  throw_invalid("group '" + g.name + "'." + field, value, why);
}

Eigen::VectorXd planar(double x, double y, int dims) {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(dims);
  v(0) = x;
  if (dims > 1) v(1) = y;
  return v;
}

}  // namespace

const char* to_string(FormationShape shape) {
  switch (shape) {
    case FormationShape::line:
      return "line";
    case FormationShape::column:
      return "column";
    case FormationShape::v:
      return "v";
    case FormationShape::wedge:
      return "wedge";
    case FormationShape::custom:
      return "custom";
  }
  return "unknown";
}

int FormationTree::parent_of(int vehicle) const {
  for (size_t k = 0; k < members.size(); ++k)
    if (members[k] == vehicle) return parent[k];
  return -1;
}

Eigen::VectorXd FormationTree::separation_of(int vehicle) const {
  for (size_t k = 0; k < members.size(); ++k)
    if (members[k] == vehicle) return separation_m[k];
  return Eigen::VectorXd::Zero(target_m.size());
}

Eigen::VectorXd FormationTree::offset_from_leader(int vehicle) const {
  Eigen::VectorXd off = Eigen::VectorXd::Zero(target_m.size());
  int v = vehicle;
  for (size_t hops = 0; v >= 0 && v != leader && hops <= members.size(); ++hops) {
    off += separation_of(v);
    v = parent_of(v);
  }
  return off;
}

bool FormationTree::contains(int vehicle) const {
  return std::find(members.begin(), members.end(), vehicle) != members.end();
}

FormationTree build_formation_tree(const GroupSpec& g, int dims, int vehicle_count) {
  if (g.members.empty()) bad(g, "members", "[]", "a group needs its leader");
  for (size_t a = 0; a < g.members.size(); ++a) {
    if (g.members[a] < 0 || g.members[a] >= vehicle_count)
      bad(g, "members[" + std::to_string(a) + "]", std::to_string(g.members[a]),
          "is not a vehicle (fleet has " + std::to_string(vehicle_count) + ")");
    for (size_t b = 0; b < a; ++b)
      if (g.members[a] == g.members[b])
        bad(g, "members[" + std::to_string(a) + "]", std::to_string(g.members[a]),
            "repeats a member");
  }
  if (g.target_m.size() != dims || !g.target_m.allFinite())
    bad(g, "target_m", std::to_string(g.target_m.size()) + " entries",
        "must have " + std::to_string(dims) + " finite entries");
  const auto& f = g.formation;
  FormationTree t;
  t.group = g.name;
  t.leader = g.members.front();
  t.members = g.members;
  t.target_m = g.target_m;
  const size_t m = g.members.size();
  t.parent.assign(m, -1);
  t.separation_m.assign(m, Eigen::VectorXd::Zero(dims));
  if (f.shape != FormationShape::custom) {
    if (!(f.spacing_m > 0.0) || !std::isfinite(f.spacing_m))
      bad(g, "formation.spacing_m", num_text(f.spacing_m), "must be > 0");
    if (!std::isfinite(f.heading_rad))
      bad(g, "formation.heading_rad", num_text(f.heading_rad), "must be finite");
    const double s = f.spacing_m;
    const double fx = std::cos(f.heading_rad), fy = std::sin(f.heading_rad);
    const double rx = fy, ry = -fx;  // right of the direction of travel
    for (size_t k = 1; k < m; ++k) {
      if (f.shape == FormationShape::line || f.shape == FormationShape::column) {
        t.parent[k] = g.members[k - 1];
        t.separation_m[k] = f.shape == FormationShape::line ? planar(s * rx, s * ry, dims)
                                                            : planar(-s * fx, -s * fy, dims);
      } else {
        // V / wedge slots: odd wingmen left, even right, at depth n = ceil(k/2)
        const bool left = (k % 2) == 1;
        const double side = left ? -1.0 : 1.0;  // −r is left
        const Eigen::VectorXd step = planar(-s * fx + side * s * rx, -s * fy + side * s * ry, dims);
        if (f.shape == FormationShape::v) {
          t.parent[k] = k <= 2 ? g.members[0] : g.members[k - 2];
          t.separation_m[k] = step;
        } else {
          const double depth = static_cast<double>((k + 1) / 2);
          t.parent[k] = g.members[0];
          t.separation_m[k] = depth * step;
        }
      }
    }
  } else {
    if (f.parents.size() != m - 1 || f.separations_m.size() != m - 1)
      bad(g, "formation.parents/separations_m",
          std::to_string(f.parents.size()) + ", " + std::to_string(f.separations_m.size()) +
              " entries",
          "a custom formation needs " + std::to_string(m - 1) + " of each (one per wingman)");
    for (size_t k = 1; k < m; ++k) {
      const int p = f.parents[k - 1];
      if (!t.contains(p) || p == g.members[k])
        bad(g, "formation.parents[" + std::to_string(k - 1) + "]", std::to_string(p),
            "is not another member");
      if (f.separations_m[k - 1].size() != dims || !f.separations_m[k - 1].allFinite())
        bad(g, "formation.separations_m[" + std::to_string(k - 1) + "]",
            std::to_string(f.separations_m[k - 1].size()) + " entries",
            "must have " + std::to_string(dims) + " finite entries");
      t.parent[k] = p;
      t.separation_m[k] = f.separations_m[k - 1];
    }
  }
  // every wingman reaches the leader by following parents (no cycle, no cut-off wingman)
  for (size_t k = 1; k < m; ++k) {
    int v = g.members[k];
    size_t hops = 0;
    while (v != t.leader && hops <= m) {
      v = t.parent_of(v);
      ++hops;
      if (v < 0) break;
    }
    if (v != t.leader)
      bad(g, "formation.parents", "wingman " + std::to_string(g.members[k]),
          "has no path to leader " + std::to_string(t.leader) +
              " through the formation parents (cut off or in a cycle)");
  }
  return t;
}

std::vector<FormationTree> build_formation(const std::vector<GroupSpec>& groups, int dims,
                                           int vehicle_count) {
  std::vector<FormationTree> out;
  std::vector<int> owner(static_cast<size_t>(std::max(vehicle_count, 0)), -1);
  for (size_t gi = 0; gi < groups.size(); ++gi) {
    for (size_t gj = 0; gj < gi; ++gj)
      if (groups[gi].name == groups[gj].name)
        throw std::invalid_argument("groups: name '" + groups[gi].name + "' used twice");
    out.push_back(build_formation_tree(groups[gi], dims, vehicle_count));
    for (int v : groups[gi].members) {
      if (owner[static_cast<size_t>(v)] >= 0)
        throw std::invalid_argument(
            "vehicle " + std::to_string(v) + " is in groups '" +
            groups[static_cast<size_t>(owner[static_cast<size_t>(v)])].name + "' and '" +
            groups[gi].name + "'");
      owner[static_cast<size_t>(v)] = static_cast<int>(gi);
    }
  }
  for (int v = 0; v < vehicle_count; ++v)
    if (owner[static_cast<size_t>(v)] < 0)
      throw std::invalid_argument("vehicle " + std::to_string(v) + " is in no group");
  return out;
}

}  // namespace skein::controller
