// The whole formation as the periodic system (9) (paper Sec. 3.2, App. B; controller.md §1, §4).
//
// Modelled exactly at the tick tau: the formation state is z = [x_1; c_1; ...; x_m; c_m], where
// c_i is vehicle i's held command (the autopilot setpoint it keeps between its updates). At tick j
// the vehicles in sigma(j) get a new command u (the input) and store it; the others keep c_i:
//   updated:   x_i+ = A_tau x_i + B_tau u_i,   c_i+ = u_i
//   held:      x_i+ = A_tau x_i + B_tau c_i,   c_i+ = c_i
// so z+ = A_j z + B_j u_sigma(j), a linear periodic system with period L = |sigma|.
// Vehicle indices in sigma are 0-based.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <vector>

#include "controller/periodic_lq.h"
#include "controller/schedule.h"
#include "controller/vehicle_model.h"

namespace skein::controller {

struct FormationPeriodicSystem {
  std::vector<LinearModel> phases;  // (A_j, B_j), j = 0..L-1, step_s = tau
  std::vector<int> state_offset;    // per vehicle, start of x_i in z; c_i follows at + 2 d_i
  std::vector<int> dims;            // d_i
  int state_dim = 0;
};

// Throws std::invalid_argument for tick_s <= 0 or a sequence built for another fleet size (the
// sequence itself is validated when it is made: controller/schedule.h).
FormationPeriodicSystem formation_periodic_system(const std::vector<AutopilotModel>& vehicles,
                                                  double tick_s, const UpdateSequence& sequence);

struct MonodromyReport {
  FormationPeriodicSystem system;
  PeriodicLqResult lq;  // on the formation system, weights Q, R per vehicle
  Eigen::MatrixXd Psi;  // Phi_{L-1} ... Phi_0, Phi_j = A_j + B_j K_j   (B.6)-(B.7)
  Eigen::VectorXcd eigenvalues;
  double spectral_radius = 0.0;
  bool stable = false;  // spectral_radius < 1
  int iterations = 0;   // Riccati sweeps
  double residual = 0.0;
  bool converged = false;
};

// Q_vehicle (2d x 2d) weights each vehicle's x at every tick (its held command is not weighted);
// R_vehicle (d x d) weights the new command of each updated vehicle. All vehicles must share d.
MonodromyReport formation_monodromy(const std::vector<AutopilotModel>& vehicles, double tick_s,
                                    const UpdateSequence& sequence,
                                    const Eigen::MatrixXd& Q_vehicle,
                                    const Eigen::MatrixXd& R_vehicle,
                                    const PeriodicLqSettings& settings = {});

// Human-readable summary for the CLI: sequence, sweeps, residual, spectral radius, eigenvalues.
std::string describe(const MonodromyReport& report, const UpdateSequence& sequence);

// ---- the same analysis per vehicle (what scales)
//
// In (9) vehicle i's [x_i; c_i] evolves on its own: the phase matrices are block diagonal over
// the vehicles (A_j) and B_j's columns for vehicle i touch only i's rows; Q and R are block
// diagonal per vehicle. So the periodic Riccati solution stays block diagonal (induction over
// the backward sweep: R + B'PB is block diagonal over the group's vehicles), the gains K_j act
// per vehicle, and Psi = blockdiag(Psi_1, ..., Psi_m), Psi_i the monodromy of vehicle i's own
// periodic problem: at phase j, if i is in sigma(j), x+ = A x + B u, c+ = u (input weighted by
// R); else x+ = A x + B c, c+ = c (no input: a zero B column block, so K_j = 0). Checked against
// the dense formation_monodromy in tests/controller/formation_monodromy_test.cc.
// Vehicles with the same model and the same update phases share one solve.
struct VehicleMonodromyBlock {
  int vehicle = -1;
  std::vector<int> update_phases;  // the phases j with i in sigma(j)
  int solution = -1;               // index into BlockMonodromyReport::solutions
};

struct VehicleMonodromySolution {
  Eigen::MatrixXd Psi;  // 3d x 3d, over [x_i; c_i] at phase 0
  Eigen::VectorXcd eigenvalues;
  double spectral_radius = 0.0;
  int iterations = 0;
  double residual = 0.0;
  bool converged = false;
};

struct BlockMonodromyReport {
  std::vector<VehicleMonodromyBlock> blocks;        // one per vehicle, in vehicle order
  std::vector<VehicleMonodromySolution> solutions;  // one per distinct (model, update phases)
  int state_dim = 0;                                // sum of 3 d_i, as the dense system's
  Eigen::VectorXcd eigenvalues;  // the union over the vehicles' blocks, in vehicle order
  double spectral_radius = 0.0;  // max over the blocks
  int worst_vehicle = -1;        // a vehicle whose block attains it
  bool stable = false;           // spectral_radius < 1
  int iterations = 0;            // max Riccati sweeps over the solves
  double residual = 0.0;         // max residual
  bool converged = false;        // every solve converged
};

// Same arguments, same validation and errors as formation_monodromy; memory and time linear in
// the number of vehicles (times the distinct update patterns' period).
BlockMonodromyReport formation_monodromy_blocks(const std::vector<AutopilotModel>& vehicles,
                                                double tick_s, const UpdateSequence& sequence,
                                                const Eigen::MatrixXd& Q_vehicle,
                                                const Eigen::MatrixXd& R_vehicle,
                                                const PeriodicLqSettings& settings = {});

// Vehicle i's block of the dense Psi (for comparisons with the dense report).
const Eigen::MatrixXd& block_psi(const BlockMonodromyReport& report, int vehicle);

}  // namespace skein::controller
