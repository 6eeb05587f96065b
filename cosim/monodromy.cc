#include "cosim/monodromy.h"

#include <algorithm>
#include <complex>
#include <cstdio>
#include <sstream>

#include "controller/formation_system.h"

namespace skein::cosim {

MonodromySummary monodromy_report(const Scenario& sc) {
  MonodromySummary out;
  std::ostringstream o;
  const int d = sc.dims;
  const auto& c = sc.controller;
  std::vector<controller::AutopilotModel> models;
  for (const auto& v : sc.vehicles) models.push_back(v.controller.model);
  // the same weights as the vehicles' own MPCs (controller_config.h)
  const int nx = models.empty() ? 2 * d : models.front().state_size();
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(nx, nx);
  Q.topLeftCorner(d, d) = controller::target_weight(c);
  const Eigen::MatrixXd R = controller::input_weight(c);

  std::vector<std::pair<std::string, controller::UpdateSequence>> seqs;
  seqs.push_back({"initial", c.update_sequence});
  for (const auto& t : c.timeline)
    if (t.kind == controller::TaskKind::set_sequence) {
      char buf[64];
      std::snprintf(buf, sizeof(buf), "from t = %g s", static_cast<double>(t.tick) * c.tick_s);
      seqs.push_back({buf, t.update_sequence});
    }
  o << "scenario " << sc.name << (sc.variant.empty() ? "" : " [variant " + sc.variant + "]")
    << ": formation as the periodic system (9), tick " << c.tick_s << " s, " << sc.vehicles.size()
    << " vehicles, Q = diag(" << Q(0, 0) << " I, 0), R = " << R(0, 0) << " I\n";
  if (c.scheme != controller::Scheme::multiplexed)
    o << "note: scheme " << controller::to_string(c.scheme)
      << " updates every vehicle together every L ticks; the spectrum below is that of the "
         "multiplexed sequence\n";
  out.stable = true;
  for (const auto& [label, seq] : seqs) {
    // per vehicle: Psi of (9) is block diagonal (controller/formation_system.h), so the analysis
    // is linear in the fleet; the dense formation_monodromy stays the reference in the tests
    controller::BlockMonodromyReport rep =
        controller::formation_monodromy_blocks(models, c.tick_s, seq, Q, R);
    o << "\nsequence (" << seq.text() << ") [" << label << "], period L = " << seq.period()
      << " ticks = " << c.tick_s * static_cast<double>(seq.period()) << " s\n";
    constexpr std::size_t kListed = 24;  // beyond this, the vehicles' gaps are summarised
    for (std::size_t i = 0; i < sc.vehicles.size() && i < kListed; ++i) {
      o << "  " << i + 1 << " " << sc.vehicles[i].name << ": prediction steps";
      for (int64_t g : seq.gaps(static_cast<int>(i)))
        o << " " << static_cast<double>(g) * c.tick_s << " s";
      o << "\n";
    }
    if (sc.vehicles.size() > kListed)
      o << "  ... (" << sc.vehicles.size() - kListed << " more vehicles)\n";
    o << "  periodic Riccati per vehicle (" << rep.solutions.size()
      << " distinct update patterns): " << (rep.converged ? "converged" : "NOT converged")
      << " after at most " << rep.iterations << " sweeps (residual " << rep.residual << ")\n";
    o << "  monodromy Psi = Phi_L ... Phi_1 (" << rep.state_dim << "x" << rep.state_dim
      << ", block diagonal: " << rep.blocks.size() << " blocks of " << nx + d << "x" << nx + d
      << "), eigenvalues by modulus:\n";
    std::vector<std::complex<double>> ev(rep.eigenvalues.data(),
                                         rep.eigenvalues.data() + rep.eigenvalues.size());
    std::sort(ev.begin(), ev.end(), [](auto a, auto b) { return std::abs(a) > std::abs(b); });
    int shown = 0;
    for (const auto& e : ev) {
      if (shown >= 12) {
        o << "    ... (" << ev.size() - 12 << " more)\n";
        break;
      }
      char buf[96];
      std::snprintf(buf, sizeof(buf), "    |%.6f|  %+.6f %+.6fi\n", std::abs(e), e.real(),
                    e.imag());
      o << buf;
      ++shown;
    }
    char buf[160];
    std::snprintf(buf, sizeof(buf), "  spectral radius %.6f (vehicle %d's block): %s\n",
                  rep.spectral_radius, rep.worst_vehicle + 1,
                  rep.stable ? "stable (< 1)" : "NOT stable (>= 1)");
    o << buf;
    if (label == "initial") out.spectral_radius = rep.spectral_radius;
    out.stable = out.stable && rep.stable;
  }
  out.text = o.str();
  return out;
}

}  // namespace skein::cosim
