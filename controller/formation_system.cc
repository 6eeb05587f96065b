#include "controller/formation_system.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>

#include "controller/errors.h"

namespace skein::controller {

namespace {

// The checks both the dense and the per-vehicle analysis make first (same order, same messages).
int checked_fleet_size(const std::vector<AutopilotModel>& vehicles, double tick_s,
                       const UpdateSequence& sequence) {
  if (!(tick_s > 0.0) || !std::isfinite(tick_s)) {
    std::ostringstream os;
    os << tick_s;
    throw_invalid("tick_s", os.str(), "must be finite and > 0");
  }
  const int m = static_cast<int>(vehicles.size());
  if (m < 1) throw_invalid("vehicles.size()", "0", "need at least one vehicle");
  if (sequence.vehicle_count() != m)
    throw_invalid(
        "sequence.vehicle_count()", std::to_string(sequence.vehicle_count()),
        "the sequence was built for another fleet (" + std::to_string(m) + " vehicles here)");
  return m;
}

// Both analyses weight every vehicle with one Q_vehicle/R_vehicle: all must share dims.
int checked_common_dims(const std::vector<AutopilotModel>& vehicles,
                        const Eigen::MatrixXd& Q_vehicle, const Eigen::MatrixXd& R_vehicle) {
  const int d = vehicles[0].dims, nx = vehicles[0].state_size();
  for (size_t i = 0; i < vehicles.size(); ++i)
    if (vehicles[i].dims != d || vehicles[i].state_size() != nx)
      throw_invalid("vehicles[" + std::to_string(i) + "].dims", std::to_string(vehicles[i].dims),
                    "all vehicles must share dims and the state layout for common "
                    "Q_vehicle/R_vehicle (vehicle 0 has " +
                        std::to_string(d) + " dims, state size " + std::to_string(nx) + ")");
  if (Q_vehicle.rows() != nx || Q_vehicle.cols() != nx)
    throw_invalid("Q_vehicle.rows()", std::to_string(Q_vehicle.rows()),
                  "must be the state size " + std::to_string(nx));
  if (R_vehicle.rows() != d || R_vehicle.cols() != d)
    throw_invalid("R_vehicle.rows()", std::to_string(R_vehicle.rows()),
                  "must be d = " + std::to_string(d));
  return d;
}

}  // namespace

FormationPeriodicSystem formation_periodic_system(const std::vector<AutopilotModel>& vehicles,
                                                  double tick_s, const UpdateSequence& sequence) {
  const int m = checked_fleet_size(vehicles, tick_s, sequence);

  FormationPeriodicSystem sys;
  std::vector<LinearModel> per_vehicle;
  int off = 0;
  for (int i = 0; i < m; ++i) {
    per_vehicle.push_back(discretize(vehicles[i], tick_s));
    sys.state_offset.push_back(off);
    sys.dims.push_back(vehicles[i].dims);
    off += vehicles[i].state_size() + vehicles[i].dims;  // x_i then the held command c_i (d)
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
      const int d = sys.dims[i], o = sys.state_offset[i], nx = vehicles[i].state_size();
      const auto col = std::find(group.begin(), group.end(), i);
      ph.A.block(o, o, nx, nx) = per_vehicle[i].A;
      if (col == group.end()) {
        // held: the autopilot keeps tracking c_i, which stays
        ph.A.block(o, o + nx, nx, d) = per_vehicle[i].B;
        ph.A.block(o + nx, o + nx, d, d).setIdentity();
      } else {
        int uo = 0;
        for (auto it = group.begin(); it != col; ++it) uo += sys.dims[*it];
        ph.B.block(o, uo, nx, d) = per_vehicle[i].B;
        ph.B.block(o + nx, uo, d, d).setIdentity();  // the new command is stored
      }
    }
    sys.phases.push_back(std::move(ph));
  }
  return sys;
}

MonodromyReport formation_monodromy(const std::vector<AutopilotModel>& vehicles, double tick_s,
                                    const UpdateSequence& sequence,
                                    const Eigen::MatrixXd& Q_vehicle,
                                    const Eigen::MatrixXd& R_vehicle,
                                    const PeriodicLqSettings& settings) {
  MonodromyReport rep;
  rep.system = formation_periodic_system(vehicles, tick_s, sequence);
  const auto& sys = rep.system;
  const int d = checked_common_dims(vehicles, Q_vehicle, R_vehicle);
  const int n = sys.state_dim;
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(n, n);
  for (size_t i = 0; i < sys.dims.size(); ++i)
    Q.block(sys.state_offset[i], sys.state_offset[i], Q_vehicle.rows(), Q_vehicle.cols()) =
        Q_vehicle;
  std::vector<Eigen::MatrixXd> Qs(static_cast<size_t>(sequence.period()), Q), Rs;
  for (const auto& group : sequence.entries()) {
    const int g = static_cast<int>(group.size());
    const Eigen::Index gd = static_cast<Eigen::Index>(g) * d;
    Eigen::MatrixXd R = Eigen::MatrixXd::Zero(gd, gd);
    for (Eigen::Index a = 0; a < g; ++a) R.block(a * d, a * d, d, d) = R_vehicle;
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

BlockMonodromyReport formation_monodromy_blocks(const std::vector<AutopilotModel>& vehicles,
                                                double tick_s, const UpdateSequence& sequence,
                                                const Eigen::MatrixXd& Q_vehicle,
                                                const Eigen::MatrixXd& R_vehicle,
                                                const PeriodicLqSettings& settings) {
  const int m = checked_fleet_size(vehicles, tick_s, sequence);
  const int d = checked_common_dims(vehicles, Q_vehicle, R_vehicle);

  BlockMonodromyReport rep;
  const int L = sequence.period();
  rep.blocks.resize(static_cast<size_t>(m));
  for (int i = 0; i < m; ++i) rep.blocks[static_cast<size_t>(i)].vehicle = i;
  for (int j = 0; j < L; ++j)
    for (int v : sequence.entries()[static_cast<size_t>(j)])
      rep.blocks[static_cast<size_t>(v)].update_phases.push_back(j);
  const int nx = vehicles[0].state_size(), nz = nx + d;  // z_i = [x_i; c_i]
  rep.state_dim = nz * m;

  // vehicle i's own periodic problem, z_i = [x_i; c_i]; one solve per distinct key
  using Key = std::tuple<double, double, double, std::vector<int>>;
  std::map<Key, int> solved;
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(nz, nz);
  Q.topLeftCorner(nx, nx) = Q_vehicle;
  for (int i = 0; i < m; ++i) {
    VehicleMonodromyBlock& b = rep.blocks[static_cast<size_t>(i)];
    const AutopilotModel& am = vehicles[static_cast<size_t>(i)];
    const Key key{am.kp_per_s2, am.kd_per_s, am.lag_s, b.update_phases};
    auto it = solved.find(key);
    if (it != solved.end()) {
      b.solution = it->second;
      continue;
    }
    const LinearModel tau = discretize(am, tick_s);
    std::vector<LinearModel> phases(static_cast<size_t>(L));
    for (int j = 0; j < L; ++j) {
      LinearModel& ph = phases[static_cast<size_t>(j)];
      ph.step_s = tick_s;
      ph.A = Eigen::MatrixXd::Zero(nz, nz);
      ph.B = Eigen::MatrixXd::Zero(nz, d);
      ph.A.topLeftCorner(nx, nx) = tau.A;
      if (std::find(b.update_phases.begin(), b.update_phases.end(), j) != b.update_phases.end()) {
        ph.B.topRows(nx) = tau.B;
        ph.B.bottomRows(d).setIdentity();  // the new command is stored
      } else {
        // held: tracks c_i, which stays; B = 0 (with R > 0 the gain is exactly 0)
        ph.A.block(0, nx, nx, d) = tau.B;
        ph.A.bottomRightCorner(d, d).setIdentity();
      }
    }
    const PeriodicLqResult lq = solve_periodic_lq(
        phases, std::vector<Eigen::MatrixXd>(static_cast<size_t>(L), Q),
        std::vector<Eigen::MatrixXd>(static_cast<size_t>(L), R_vehicle), {}, settings);
    VehicleMonodromySolution s;
    s.Psi = lq.monodromy;
    s.eigenvalues = Eigen::EigenSolver<Eigen::MatrixXd>(s.Psi, false).eigenvalues();
    s.spectral_radius = s.eigenvalues.cwiseAbs().maxCoeff();
    s.iterations = lq.iterations;
    s.residual = lq.residual;
    s.converged = lq.converged;
    b.solution = static_cast<int>(rep.solutions.size());
    solved.emplace(key, b.solution);
    rep.solutions.push_back(std::move(s));
  }

  // the report: union of the spectra, max of the radii
  rep.eigenvalues.resize(rep.state_dim);
  rep.converged = true;
  rep.spectral_radius = -1.0;
  for (int i = 0; i < m; ++i) {
    const VehicleMonodromySolution& s =
        rep.solutions[static_cast<size_t>(rep.blocks[static_cast<size_t>(i)].solution)];
    rep.eigenvalues.segment(static_cast<Eigen::Index>(nz) * i, nz) = s.eigenvalues;
    if (s.spectral_radius > rep.spectral_radius) {
      rep.spectral_radius = s.spectral_radius;
      rep.worst_vehicle = i;
    }
  }
  for (const auto& s : rep.solutions) {
    rep.iterations = std::max(rep.iterations, s.iterations);
    rep.residual = std::max(rep.residual, s.residual);
    rep.converged = rep.converged && s.converged;
  }
  rep.stable = rep.spectral_radius < 1.0;
  return rep;
}

const Eigen::MatrixXd& block_psi(const BlockMonodromyReport& report, int vehicle) {
  return report
      .solutions[static_cast<size_t>(report.blocks.at(static_cast<size_t>(vehicle)).solution)]
      .Psi;
}

std::string describe(const MonodromyReport& r, const UpdateSequence& sequence) {
  std::ostringstream os;
  os << "update sequence (" << sequence.text() << "), period L = " << sequence.period()
     << ", formation state dimension " << r.system.state_dim << "\n";
  os << "periodic Riccati: " << (r.converged ? "converged" : "NOT converged") << " in "
     << r.iterations << " sweeps, residual " << r.residual << "\n";
  os << "monodromy spectral radius " << r.spectral_radius
     << (r.stable ? " < 1: stable" : " >= 1: UNSTABLE") << "\neigenvalues:";
  for (int i = 0; i < r.eigenvalues.size(); ++i) {
    const auto l = r.eigenvalues(i);
    os << (i % 4 == 0 ? "\n  " : "  ") << l.real() << (l.imag() < 0 ? " - " : " + ")
       << std::abs(l.imag()) << "i";
  }
  os << "\n";
  return os.str();
}

}  // namespace skein::controller
