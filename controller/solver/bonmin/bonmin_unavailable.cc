// Built instead of bonmin_solver.cc when Bonmin is not installed (it is optional: only tests and
// benchmarks use it). The solver reports itself unavailable and every solve returns status error.
#include <limits>

#include "controller/solver/bonmin/bonmin_solver.h"

namespace skein::solver {
namespace {

class UnavailableBonmin final : public MiqpSolver {
 public:
  std::string name() const override { return "bonmin (not built)"; }
  bool available() const override { return false; }
  MiqpResult solve(const MiqpProblem& problem, const MiqpSettings& settings,
                   const std::vector<int>& warm_start_choices) override {
    validate(problem, warm_start_choices);
    validate(settings);
    MiqpResult r;
    r.status = MiqpStatus::error;
    r.z = Eigen::VectorXd::Zero(problem.H.rows());
    r.objective = std::numeric_limits<double>::infinity();
    r.best_bound = r.objective;
    r.message = "built without Bonmin (install coinor-libbonmin-dev and reconfigure)";
    return r;
  }
};

}  // namespace

bool bonmin_available() { return false; }

std::unique_ptr<MiqpSolver> make_bonmin_solver(const BonminOptions&) {
  return std::make_unique<UnavailableBonmin>();
}

}  // namespace skein::solver
