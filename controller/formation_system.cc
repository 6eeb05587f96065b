#include "controller/formation_system.h"
#include "controller/errors.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>

namespace skein::controller {
FormationPeriodicSystem formation_periodic_system(const std::vector<AutopilotModel>& vehicles,
                                                  double tick_s, const UpdateSequence& sequence) {
  if (!(tick_s > 0.0) || !std::isfinite(tick_s)) {
    std::ostringstream os;
    os << tick_s;
    throw_invalid("tick_s", os.str(), "must be finite and > 0");
  }
  const int m = static_cast<int>(vehicles.size());
  if (m < 1) throw_invalid("vehicles.size()", "0", "need at least one vehicle");
  if (sequence.vehicle_count() != m)
    throw_invalid("sequence.vehicle_count()", std::to_string(sequence.vehicle_count()),
                  "the sequence was built for another fleet (" + std::to_string(m) + " vehicles here)");

  FormationPeriodicSystem sys;
  std::vector<LinearModel> per_vehicle;
  int off = 0;
  for (int i = 0; i < m; ++i) {
    per_vehicle.push_back(discretize(vehicles[i], tick_s));
    sys.state_offset.push_back(off);
    sys.dims.push_back(vehicles[i].dims);
    off += 3 * vehicles[i].dims;  // x_i (2d) then the held command c_i (d)
  }
  sys.state_dim = off;
  const int n = off;
  for (const auto& group : sequence.entries()) {
    int mu = 0;
    for (int v : group) mu += sys.dims[v];
    LinearModel ph;
    ph.A = Eigen::MatrixXd::Zero(n, n);
    ph.B = Eigen::MatrixXd::Zero(n, mu);
    ph.step_s = tick_s;
    for (int i = 0; i < m; ++i) {
      const int d = sys.dims[i], o = sys.state_offset[i];
      const auto col = std::find(group.begin(), group.end(), i);
      ph.A.block(o, o, 2 * d, 2 * d) = per_vehicle[i].A;
      if (col == group.end()) {
        // held: the autopilot keeps tracking c_i, which stays
        ph.A.block(o, o + 2 * d, 2 * d, d) = per_vehicle[i].B;
        ph.A.block(o + 2 * d, o + 2 * d, d, d).setIdentity();
      } else {
        int uo = 0;
        for (auto it = group.begin(); it != col; ++it) uo += sys.dims[*it];
        ph.B.block(o, uo, 2 * d, d) = per_vehicle[i].B;
        ph.B.block(o + 2 * d, uo, d, d).setIdentity();  // the new command is stored
      }
    }
    sys.phases.push_back(std::move(ph));
  }
  return sys;
}

MonodromyReport formation_monodromy(const std::vector<AutopilotModel>& vehicles, double tick_s,
                                    const UpdateSequence& sequence, const Eigen::MatrixXd& Q_vehicle,
                                    const Eigen::MatrixXd& R_vehicle,
                                    const PeriodicLqSettings& settings) {
  MonodromyReport rep;
  rep.system = formation_periodic_system(vehicles, tick_s, sequence);
  const auto& sys = rep.system;
  const int d = sys.dims[0];
  for (size_t i = 0; i < sys.dims.size(); ++i)
    if (sys.dims[i] != d)
      throw_invalid("vehicles[" + std::to_string(i) + "].dims", std::to_string(sys.dims[i]),
          "all vehicles must share dims for common Q_vehicle/R_vehicle (vehicle 0 has " +
              std::to_string(d) + ")");
  if (Q_vehicle.rows() != 2 * d || Q_vehicle.cols() != 2 * d)
    throw_invalid("Q_vehicle.rows()", std::to_string(Q_vehicle.rows()), "must be 2 d = " + std::to_string(2 * d));
  if (R_vehicle.rows() != d || R_vehicle.cols() != d)
    throw_invalid("R_vehicle.rows()", std::to_string(R_vehicle.rows()), "must be d = " + std::to_string(d));
  const int n = sys.state_dim;
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(n, n);
  for (size_t i = 0; i < sys.dims.size(); ++i)
    Q.block(sys.state_offset[i], sys.state_offset[i], 2 * d, 2 * d) = Q_vehicle;
  std::vector<Eigen::MatrixXd> Qs(static_cast<size_t>(sequence.period()), Q), Rs;
  for (const auto& group : sequence.entries()) {
    const int g = static_cast<int>(group.size());
    Eigen::MatrixXd R = Eigen::MatrixXd::Zero(g * d, g * d);
    for (int a = 0; a < g; ++a) R.block(a * d, a * d, d, d) = R_vehicle;
    Rs.push_back(R);
  }
  rep.lq = solve_periodic_lq(sys.phases, Qs, Rs, {}, settings);
  rep.Psi = rep.lq.monodromy;
  rep.eigenvalues = Eigen::EigenSolver<Eigen::MatrixXd>(rep.Psi, false).eigenvalues();
  rep.spectral_radius = rep.eigenvalues.cwiseAbs().maxCoeff();
  rep.stable = rep.spectral_radius < 1.0;
  rep.iterations = rep.lq.iterations;
  rep.residual = rep.lq.residual;
  rep.converged = rep.lq.converged;
  return rep;
}

std::string describe(const MonodromyReport& r, const UpdateSequence& sequence) {
  std::ostringstream os;
  os << "update sequence (" << sequence.text() << "), period L = " << sequence.period()
     << ", formation state dimension " << r.system.state_dim << "\n";
  os << "periodic Riccati: " << (r.converged ? "converged" : "NOT converged") << " in " << r.iterations
     << " sweeps, residual " << r.residual << "\n";
  os << "monodromy spectral radius " << r.spectral_radius << (r.stable ? " < 1: stable" : " >= 1: UNSTABLE")
     << "\neigenvalues:";
  for (int i = 0; i < r.eigenvalues.size(); ++i) {
    const auto l = r.eigenvalues(i);
    os << (i % 4 == 0 ? "\n  " : "  ") << l.real() << (l.imag() < 0 ? " - " : " + ") << std::abs(l.imag())
       << "i";
  }
  os << "\n";
  return os.str();
}

}  // namespace skein::controller
