#include "controller/formation_system.h"
#include "controller/errors.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>

namespace skein::controller {
namespace {

std::string seq_str(const UpdateSequence& s) {
  std::ostringstream os;
  os << "(";
  for (size_t j = 0; j < s.size(); ++j) {
    if (j) os << ",";
    if (s[j].size() == 1) {
      os << s[j][0];
    } else {
      os << "{";
      for (size_t i = 0; i < s[j].size(); ++i) os << (i ? "," : "") << s[j][i];
      os << "}";
    }
  }
  os << ")";
  return os.str();
}

void validate_sequence(const UpdateSequence& sequence, int vehicles) {
  if (sequence.empty()) throw_invalid("sequence", "()", "must have at least one entry");
  std::vector<int> count(vehicles, 0);
  for (size_t j = 0; j < sequence.size(); ++j) {
    const auto& group = sequence[j];
    if (group.empty()) throw_invalid("sequence[" + std::to_string(j) + "]", "{}", "empty group");
    for (size_t a = 0; a < group.size(); ++a) {
      const int v = group[a];
      if (v < 0 || v >= vehicles)
        throw_invalid("sequence[" + std::to_string(j) + "]", std::to_string(v),
            "vehicle index out of range 0.." + std::to_string(vehicles - 1));
      for (size_t b = 0; b < a; ++b)
        if (group[b] == v)
          throw_invalid("sequence[" + std::to_string(j) + "]", std::to_string(v), "vehicle repeated in group");
      ++count[v];
    }
  }
  for (int v = 0; v < vehicles; ++v)
    if (count[v] == 0)
      throw_invalid("sequence", seq_str(sequence), "never updates vehicle " + std::to_string(v));
}

}  // namespace

int first_update_tick(const UpdateSequence& sequence, int vehicle) {
  for (size_t j = 0; j < sequence.size(); ++j)
    if (std::find(sequence[j].begin(), sequence[j].end(), vehicle) != sequence[j].end())
      return static_cast<int>(j);
  throw_invalid("sequence", seq_str(sequence), "never updates vehicle " + std::to_string(vehicle));
}

std::vector<int> update_gaps_ticks(const UpdateSequence& sequence, int vehicle) {
  const int L = static_cast<int>(sequence.size());
  std::vector<int> ticks;
  for (int j = 0; j < L; ++j)
    if (std::find(sequence[j].begin(), sequence[j].end(), vehicle) != sequence[j].end())
      ticks.push_back(j);
  if (ticks.empty())
    throw_invalid("sequence", seq_str(sequence), "never updates vehicle " + std::to_string(vehicle));
  std::vector<int> gaps;
  for (size_t i = 0; i < ticks.size(); ++i) {
    const int next = (i + 1 < ticks.size()) ? ticks[i + 1] : ticks[0] + L;
    gaps.push_back(next - ticks[i]);
  }
  return gaps;
}

FormationPeriodicSystem formation_periodic_system(const std::vector<AutopilotModel>& vehicles,
                                                  double tick_s, const UpdateSequence& sequence) {
  if (!(tick_s > 0.0) || !std::isfinite(tick_s)) {
    std::ostringstream os;
    os << tick_s;
    throw_invalid("tick_s", os.str(), "must be finite and > 0");
  }
  const int m = static_cast<int>(vehicles.size());
  if (m < 1) throw_invalid("vehicles.size()", "0", "need at least one vehicle");
  validate_sequence(sequence, m);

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
  for (const auto& group : sequence) {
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
  std::vector<Eigen::MatrixXd> Qs(sequence.size(), Q), Rs;
  for (const auto& group : sequence) {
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
  // 1-based in the text, as the paper writes sequences
  UpdateSequence one_based = sequence;
  for (auto& g : one_based)
    for (int& v : g) ++v;
  os << "update sequence " << seq_str(one_based) << ", period L = " << sequence.size()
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
