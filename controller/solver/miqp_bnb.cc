// Branch-and-bound over disjunctions with Clp node QPs (see miqp_bnb.h for the method).
#include "controller/solver/miqp_bnb.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <utility>

#include "controller/solver/qp_clp.h"
#include "controller/solver/qp_dense.h"

namespace skein::solver {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Node {
  std::vector<int> fixed;  // per disjunction: −1 undecided, else the alternative that must hold
  double bound = -kInf;    // lower bound on every point of the subtree
  int depth = 0;
  std::vector<int> warm;  // dense backend: the parent's active set (its optimum is dual feasible
                          // here, the child only adds rows), the start when the dense QP's
                          // current state is not (best-bound jumps)
};

// What a relaxed solution says about the undecided disjunctions.
struct Analysis {
  int branch_on = -1;             // −1: every undecided disjunction holds → feasible leaf
  std::vector<int> alt_order;     // alternatives of branch_on, cheapest first (possible ones only)
  std::vector<double> alt_raise;  // matching lower-bound raise ½v²/(a'H⁻¹a) (0 if H not PD)
};

class Search {
 public:
  Search(const MiqpProblem& p, const MiqpSettings& s)
      : p_(p), s_(s), qp_tol_(std::min(1e-9, 0.1 * s.feasibility_tol)) {
    const int D = static_cast<int>(p.disjunctions.size());
    clp_current_.assign(D, -1);
    dense_current_.assign(D, -1);
    // the dense QP is set up (H factored) once here and reused by every node; Clp's model only
    // when a node needs it (the Clp backend, or a dense failure), since its load costs ~17 µs
    if (s.node_qp == NodeQpBackend::dense) dense_ = std::make_unique<DenseNodeQp>(p, qp_tol_);
    // a'H⁻¹a per alternative row, for the child bounds (only if H is numerically definite)
    Eigen::LLT<Eigen::MatrixXd> llt(p.H);
    const double scale = std::max(1.0, p.H.cwiseAbs().maxCoeff());
    const bool pd = llt.info() == Eigen::Success &&
                    llt.matrixLLT().diagonal().minCoeff() > 1e-7 * std::sqrt(scale);
    // a'H⁻¹a is made when a bound first needs it (hinv): most alternatives of an MPC's problem
    // are never violated at a node (its obstacle faces far from the plan), and making all of them
    // here was most of a solve with many obstacles (measured, docs/benchmarks.md)
    if (pd) llt_ = std::move(llt);
    hinv_.resize(D);
    possible_.resize(D);
    hold_hint_.assign(static_cast<std::size_t>(D), 0);
    for (int d = 0; d < D; ++d) {
      const std::size_t K = p.disjunctions[d].alternatives.size();
      hinv_[d].resize(K);
      possible_[d].assign(K, kUnknown);  // made on first use (possible)
    }
  }

  MiqpResult run(const std::vector<int>& warm) {
    const int D = static_cast<int>(p_.disjunctions.size());
    for (int d = 0; d < D; ++d) {
      const int K = static_cast<int>(p_.disjunctions[d].alternatives.size());
      bool any = false;
      for (int a = 0; a < K && !any; ++a) any = possible(d, a);
      if (!any) {
        return finish(MiqpStatus::infeasible,
                      "disjunction " + std::to_string(d) + " cannot hold anywhere inside lb/ub");
      }
    }
    const bool dive = s_.search == MiqpSearch::depth_first_then_best_bound;
    if (!warm.empty() && std::any_of(warm.begin(), warm.end(), [](int c) { return c >= 0; })) {
      // Depth-first: the first dive follows the preferred alternatives (no extra QP; measured
      // 3% fewer nodes than cold on the campaign, where solving the preferred leaf separately
      // first cost 13% more). Best bound has no dive: there the preferred leaf is solved first.
      if (dive) {
        prefer_ = warm;
      } else if (!warm_dive(warm)) {
        return finish(MiqpStatus::error, error_);
      }
    }
    // open nodes: by id (dive = largest id, the cheapest child of the latest branching) and by
    // (bound, id) for best bound; ids make every choice deterministic
    std::map<int64_t, Node> open;
    std::set<std::pair<double, int64_t>> by_bound;
    int64_t next_id = 0;
    int64_t dive_next = -1;
    Node root;
    root.fixed.assign(D, -1);
    by_bound.insert({root.bound, next_id});
    open.emplace(next_id++, std::move(root));
    while (!open.empty()) {
      if (nodes_ >= s_.node_limit || s_.stop.requested()) break;
      // until an incumbent exists, dive: take the cheapest child of the node just branched;
      // when a dive ends (infeasible, pruned, leaf), restart from the best-bound node. A plain
      // depth-first backtrack was tried first: on an instance whose first dive ran into an
      // infeasible region it needed 96k nodes where this needs 13.
      int64_t id = by_bound.begin()->second;
      if (dive && !has_incumbent_ && dive_next >= 0 && open.count(dive_next)) id = dive_next;
      dive_next = -1;
      auto it = open.find(id);
      Node node = std::move(it->second);
      open.erase(it);
      by_bound.erase({node.bound, id});
      if (node.bound >= cutoff()) {
        pruned_bound_ = std::min(pruned_bound_, node.bound);
        continue;
      }
      Eigen::VectorXd z;
      double J = 0.0;
      const QpStatus st = evaluate(node.fixed, z, J, node.warm.empty() ? nullptr : &node.warm);
      if (st == QpStatus::infeasible) continue;
      if (st == QpStatus::unbounded) {
        return finish(MiqpStatus::error,
                      "a QP relaxation is unbounded below (H singular along a "
                      "direction the constraints leave open)");
      }
      if (st == QpStatus::failed) return finish(MiqpStatus::error, error_);
      if (J >= cutoff()) {
        pruned_bound_ = std::min(pruned_bound_, J);
        continue;
      }
      Analysis an = analyse(node.fixed, z, J);
      if (an.branch_on < 0) {
        accept(node.fixed, z, J);
        continue;
      }
      // while diving, the preferred alternative (warm start) goes first
      if (!has_incumbent_ && !prefer_.empty() && prefer_[an.branch_on] >= 0) {
        auto pos = std::find(an.alt_order.begin(), an.alt_order.end(), prefer_[an.branch_on]);
        if (pos != an.alt_order.end()) {
          const size_t k = static_cast<size_t>(pos - an.alt_order.begin());
          std::rotate(an.alt_order.begin(), pos, pos + 1);
          const double raise = an.alt_raise[k];
          std::rotate(an.alt_raise.begin(), an.alt_raise.begin() + k, an.alt_raise.begin() + k + 1);
          an.alt_raise.front() = raise;
        }
      }
      // children, most expensive first so the cheapest gets the largest id (dived into first)
      const double safety = 1e-7 * (1.0 + std::abs(J));
      for (int k = static_cast<int>(an.alt_order.size()) - 1; k >= 0; --k) {
        Node child;
        child.fixed = node.fixed;
        child.fixed[an.branch_on] = an.alt_order[k];
        child.depth = node.depth + 1;
        if (last_active_valid_) child.warm = last_active_;
        child.bound = std::max(J, J + an.alt_raise[k] - safety);
        if (child.bound >= cutoff()) {
          pruned_bound_ = std::min(pruned_bound_, child.bound);
          continue;
        }
        by_bound.insert({child.bound, next_id});
        dive_next = next_id;  // the last one pushed is the cheapest (or the preferred) child
        open.emplace(next_id++, std::move(child));
      }
    }
    if (!open.empty()) {
      open_bound_ = by_bound.begin()->first;
      return finish(
          has_incumbent_ ? MiqpStatus::node_limit : MiqpStatus::node_limit_no_feasible,
          (nodes_ < s_.node_limit
               ? std::string("stopped on request after ") + std::to_string(nodes_) + " nodes"
               : "node limit " + std::to_string(s_.node_limit) + " reached") +
              " with " + std::to_string(open.size()) + " open nodes");
    }
    return finish(has_incumbent_ ? MiqpStatus::optimal : MiqpStatus::infeasible, "");
  }

 private:
  double cutoff() const {
    if (!has_incumbent_) return kInf;
    return best_J_ - std::max(s_.absolute_gap, s_.relative_gap * std::abs(best_J_));
  }

  // Switch a backend's alternative rows to `fixed` (only the ones that differ).
  template <class Backend>
  static void switch_rows(Backend& qp, std::vector<int>& current, const std::vector<int>& fixed) {
    for (size_t d = 0; d < fixed.size(); ++d) {
      if (fixed[d] == current[d]) continue;
      if (current[d] >= 0) qp.set_alternative(static_cast<int>(d), current[d], false);
      if (fixed[d] >= 0) qp.set_alternative(static_cast<int>(d), fixed[d], true);
      current[d] = fixed[d];
    }
  }

  // Solve the node QP of `fixed`: dense (warm, see DenseNodeQp::solve) with Clp behind it, or
  // Clp alone. `warm` is the parent's active set (dense only). One node, one count, whichever
  // backend answers. After a dense optimum, last_active_ holds its active set for the children.
  QpStatus evaluate(const std::vector<int>& fixed, Eigen::VectorXd& z, double& J,
                    const std::vector<int>* warm = nullptr) {
    ++nodes_;
    ++qp_solves_;
    last_active_valid_ = false;
    if (dense_) {
      switch_rows(*dense_, dense_current_, fixed);
      const QpStatus st = dense_->solve(z, J, warm);
      if (st != QpStatus::failed) {
        if (st == QpStatus::optimal) {
          dense_->active_set(last_active_);
          last_active_valid_ = true;
        }
        return st;
      }
      ++fallbacks_;
    }
    if (!clp_) clp_ = std::make_unique<ClpNodeQp>(p_, qp_tol_);
    switch_rows(*clp_, clp_current_, fixed);
    const QpStatus st = clp_->solve(z, J);
    if (st == QpStatus::failed) {
      error_ = "a node QP failed in Clp (status " + std::to_string(clp_->last_clp_status()) +
               ", secondary " + std::to_string(clp_->last_clp_secondary_status()) + ", " +
               std::to_string(clp_->last_iterations()) + " iterations)";
      if (dense_)
        error_ += std::string(" after the dense QP failed: ") +
                  (dense_->usable() ? "iteration limit or breakdown" : dense_->why_unusable());
    }
    return st;
  }

  // Worst row violation of one alternative at z.
  double violation(int d, int a, const Eigen::VectorXd& z, double* raise) const {
    const LinearRows& alt = p_.disjunctions[d].alternatives[a];
    Eigen::VectorXd& r = residual_;  // a buffer: this runs for every alternative at every node
    r.noalias() = alt.A * z;
    r -= alt.b;
    double worst = -kInf, up = 0.0;
    for (Eigen::Index i = 0; i < r.size(); ++i) {
      worst = std::max(worst, r(i));
      if (!raise || !(r(i) > 0)) continue;
      const double w = hinv(d, a)(i);
      if (w > 0) up = std::max(up, 0.5 * r(i) * r(i) / w);
    }
    if (raise) *raise = up;
    return worst;
  }

  Analysis analyse(const std::vector<int>& fixed, const Eigen::VectorXd& z, double) const {
    Analysis an;
    double best_score = -kInf, best_viol = -kInf;
    const int D = static_cast<int>(fixed.size());
    for (int d = 0; d < D; ++d) {
      if (fixed[d] >= 0) continue;
      const int K = static_cast<int>(p_.disjunctions[d].alternatives.size());
      double min_viol = kInf, min_raise = kInf;
      // the alternative that held last time first (from one node to the next most disjunctions
      // hold by the same face), then the rest in order until one holds
      int& hint = hold_hint_[static_cast<std::size_t>(d)];
      if (hint < K && violation(d, hint, z, nullptr) <= s_.feasibility_tol) continue;
      for (int a = 0; a < K && min_viol > s_.feasibility_tol; ++a) {
        min_viol = std::min(min_viol, violation(d, a, z, nullptr));
        if (min_viol <= s_.feasibility_tol) hint = a;
      }
      if (min_viol <= s_.feasibility_tol) continue;  // holds already: no branching needed
      // the raises only for a disjunction that does not hold (most of an MPC's do)
      for (int a = 0; a < K; ++a) {
        if (!possible(d, a)) continue;
        double raise = 0.0;
        violation(d, a, z, &raise);
        min_raise = std::min(min_raise, raise);
      }
      // the disjunction whose cheapest repair costs most; ties → most violated, then lowest index
      if (min_raise > best_score || (min_raise == best_score && min_viol > best_viol)) {
        best_score = min_raise;
        best_viol = min_viol;
        an.branch_on = d;
      }
    }
    if (an.branch_on < 0) return an;
    const int d = an.branch_on;
    const int K = static_cast<int>(p_.disjunctions[d].alternatives.size());
    std::vector<std::pair<std::pair<double, double>, int>> order;  // ((raise, violation), a)
    for (int a = 0; a < K; ++a) {
      if (!possible(d, a)) continue;
      double raise = 0.0;
      const double v = violation(d, a, z, &raise);
      order.push_back({{raise, v}, a});
    }
    std::sort(order.begin(), order.end());
    for (const auto& o : order) {
      an.alt_order.push_back(o.second);
      an.alt_raise.push_back(o.first.first);
    }
    return an;
  }

  void accept(const std::vector<int>& fixed, const Eigen::VectorXd& z, double J) {
    // independent re-check: Clp's tolerance is tighter than ours, so this only trips on trouble
    const SolutionCheck c = check_solution(p_, z, s_.feasibility_tol);
    if (!c.feasible) {
      ++rejected_;
      return;
    }
    if (has_incumbent_ && J >= best_J_) return;
    has_incumbent_ = true;
    best_J_ = J;
    best_z_ = z;
    best_fixed_ = fixed;
  }

  // Greedy dive from the preferred alternatives; false only on a solver failure.
  bool warm_dive(const std::vector<int>& warm) {
    std::vector<int> fixed = warm;
    for (size_t d = 0; d < fixed.size(); ++d) {
      if (fixed[d] >= 0 && !possible(d, fixed[d])) fixed[d] = -1;
    }
    for (size_t step = 0; step <= fixed.size(); ++step) {
      if (nodes_ >= s_.node_limit || s_.stop.requested()) return true;
      Eigen::VectorXd z;
      double J = 0.0;
      const QpStatus st = evaluate(fixed, z, J);
      if (st == QpStatus::failed) return false;
      if (st != QpStatus::optimal) return true;  // preferred leaf infeasible: plain search
      const Analysis an = analyse(fixed, z, J);
      if (an.branch_on < 0) {
        accept(fixed, z, J);
        return true;
      }
      if (an.alt_order.empty()) return true;
      fixed[an.branch_on] = an.alt_order.front();
    }
    return true;
  }

  MiqpResult finish(MiqpStatus status, std::string message) {
    MiqpResult r;
    const int n = static_cast<int>(p_.f.size());
    const int D = static_cast<int>(p_.disjunctions.size());
    r.status = status;
    r.nodes = nodes_;
    r.qp_solves = qp_solves_;
    r.node_qp_fallbacks = fallbacks_;
    r.message = std::move(message);
    if (rejected_ > 0) {
      r.message += (r.message.empty() ? "" : "; ") + std::to_string(rejected_) +
                   " relaxed solutions failed the independent feasibility re-check";
    }
    if (has_solution(status)) {
      r.z = best_z_;
      r.objective = best_J_;
      r.best_bound = std::min({best_J_, pruned_bound_, open_bound_});
      r.chosen.assign(D, -1);
      for (int d = 0; d < D; ++d) {
        if (best_fixed_[d] >= 0) {
          r.chosen[d] = best_fixed_[d];
          continue;
        }
        // the first alternative that holds, else the least violated one
        double least = kInf;
        const int K = static_cast<int>(p_.disjunctions[d].alternatives.size());
        for (int a = 0; a < K; ++a) {
          const double v = violation(d, a, best_z_, nullptr);
          if (v <= s_.feasibility_tol) {
            r.chosen[d] = a;
            break;
          }
          if (v < least) {
            least = v;
            r.chosen[d] = a;
          }
        }
      }
    } else {
      r.z = Eigen::VectorXd::Zero(n);
      r.objective = kInf;
      r.chosen.assign(D, -1);
      r.best_bound = status == MiqpStatus::infeasible ? kInf : std::min(pruned_bound_, open_bound_);
      if (status == MiqpStatus::error) r.best_bound = -kInf;
    }
    return r;
  }

  const MiqpProblem& p_;
  const MiqpSettings& s_;
  double qp_tol_;
  std::unique_ptr<DenseNodeQp> dense_;            // node_qp = dense
  std::unique_ptr<ClpNodeQp> clp_;                // node_qp = clp, or made on a dense failure
  std::vector<int> dense_current_, clp_current_;  // alternative switched on per disjunction
  std::vector<int> last_active_;                  // dense active set of the last optimal node
  bool last_active_valid_ = false;
  int64_t fallbacks_ = 0;
  std::vector<int> prefer_;  // warm start: preferred alternatives
  // [d][a](row) = a'H⁻¹a (0: no bound), made on first use (hinv); llt_: H's factor, if H is
  // numerically definite
  const Eigen::VectorXd& hinv(int d, int a) const {
    Eigen::VectorXd& w = hinv_[d][a];
    if (w.size() == 0) {
      const LinearRows& alt = p_.disjunctions[d].alternatives[a];
      w = Eigen::VectorXd::Zero(alt.A.rows());
      if (llt_) {
        const Eigen::MatrixXd X = llt_->solve(alt.A.transpose());
        for (Eigen::Index r = 0; r < alt.A.rows(); ++r) w(r) = alt.A.row(r).dot(X.col(r));
      }
    }
    return w;
  }
  std::optional<Eigen::LLT<Eigen::MatrixXd>> llt_;
  mutable Eigen::VectorXd residual_;
  mutable std::vector<int>
      hold_hint_;  // per disjunction: the alternative analyse last found holding
  mutable std::vector<std::vector<Eigen::VectorXd>> hinv_;
  // [d][a]: whether the alternative can hold anywhere inside lb/ub (an alternative that cannot
  // is never branched into), made on first use: most are never asked
  static constexpr signed char kUnknown = -1;
  bool possible(int d, int a) const {
    signed char& known = possible_[d][a];
    if (known == kUnknown) {
      const LinearRows& alt = p_.disjunctions[d].alternatives[a];
      bool ok = true;
      for (Eigen::Index r = 0; r < alt.A.rows() && ok; ++r) {
        double lo = 0.0;
        for (Eigen::Index j = 0; j < alt.A.cols(); ++j) {
          const double c = alt.A(r, j);
          if (c > 0)
            lo += c * p_.lb(j);
          else if (c < 0)
            lo += c * p_.ub(j);
        }
        if (lo > alt.b(r) + s_.feasibility_tol) ok = false;  // lo is −inf when unbounded
      }
      known = ok ? 1 : 0;
    }
    return known == 1;
  }
  mutable std::vector<std::vector<signed char>> possible_;
  bool has_incumbent_ = false;
  double best_J_ = kInf;
  Eigen::VectorXd best_z_;
  std::vector<int> best_fixed_;
  double pruned_bound_ = kInf;  // smallest bound among nodes pruned against the incumbent
  double open_bound_ = kInf;    // smallest bound among nodes left open at the node limit
  int64_t nodes_ = 0;
  int64_t qp_solves_ = 0;
  int64_t rejected_ = 0;
  std::string error_;
};

}  // namespace

MiqpResult BranchAndBoundSolver::solve_validated(const MiqpProblem& problem,
                                                 const MiqpSettings& settings,
                                                 const std::vector<int>& warm_start_choices) {
  Search search(problem, settings);
  return search.run(warm_start_choices);
}

std::unique_ptr<MiqpSolver> make_branch_and_bound_solver() {
  return std::make_unique<BranchAndBoundSolver>();
}

}  // namespace skein::solver
