#include "cosim/monodromy.h"

#include <complex>
#include <cstdio>
#include <sstream>

#include "controller/formation_system.h"

namespace skein::cosim {

MonodromySummary monodromy_report(const Scenario& sc) {
  MonodromySummary out;
  std::ostringstream o;
  const int d = sc.dims;
  std::vector<controller::AutopilotModel> models;
  for (const auto& v : sc.vehicles) {
    controller::AutopilotModel m;
    m.kp_per_s2 = v.model_kp;
    m.kd_per_s = v.model_kd;
    m.dims = d;
    models.push_back(m);
  }
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(2 * d, 2 * d);
  Q.topLeftCorner(d, d) = sc.controller.q_target * Eigen::MatrixXd::Identity(d, d);
  Eigen::MatrixXd R = sc.controller.r * Eigen::MatrixXd::Identity(d, d);

  std::vector<std::pair<std::string, std::vector<std::vector<std::string>>>> seqs;
  seqs.push_back({"initial", sc.controller.update_sequence});
  for (const auto& t : sc.timeline)
    if (t.kind == TaskKind::set_sequence) {
      char buf[64];
      std::snprintf(buf, sizeof(buf), "from t = %g s", t.at_s);
      seqs.push_back({buf, t.sequence});
    }
  o << "scenario " << sc.name << (sc.variant.empty() ? "" : " [variant " + sc.variant + "]")
    << ": formation as the periodic system (9), tick " << sc.controller.tick_s << " s, " << sc.vehicles.size()
    << " vehicles, Q = diag(" << sc.controller.q_target << " I, 0), R = " << sc.controller.r << " I\n";
  if (sc.controller.scheme != SchemeKind::multiplexed)
    o << "note: scheme " << to_string(sc.controller.scheme)
      << " updates every vehicle together every L ticks; the spectrum below is that of the multiplexed sequence\n";
  out.stable = true;
  for (const auto& [label, seq] : seqs) {
    controller::UpdateSequence idx;
    std::string text;
    for (std::size_t k = 0; k < seq.size(); ++k) {
      std::vector<int> g;
      text += k ? "," : "";
      if (seq[k].size() > 1) text += "{";
      for (std::size_t j = 0; j < seq[k].size(); ++j) {
        g.push_back(sc.vehicle_index(seq[k][j]));
        if (j) text += ' ';
        text += std::to_string(g.back() + 1);
      }
      if (seq[k].size() > 1) text += "}";
      idx.push_back(g);
    }
    controller::MonodromyReport rep = controller::formation_monodromy(models, sc.controller.tick_s, idx, Q, R);
    o << "\nsequence (" << text << ") [" << label << "], period L = " << seq.size() << " ticks = "
      << sc.controller.tick_s * static_cast<double>(seq.size()) << " s\n";
    for (std::size_t i = 0; i < sc.vehicles.size(); ++i) {
      std::vector<int> gaps = controller::update_gaps_ticks(idx, static_cast<int>(i));
      o << "  " << i + 1 << " " << sc.vehicles[i].name << ": prediction steps";
      for (int g : gaps) o << " " << g * sc.controller.tick_s << " s";
      o << "\n";
    }
    o << "  periodic Riccati: " << (rep.converged ? "converged" : "NOT converged") << " after " << rep.iterations
      << " sweeps (residual " << rep.residual << ")\n";
    o << "  monodromy Psi = Phi_L ... Phi_1 (" << rep.Psi.rows() << "x" << rep.Psi.cols() << "), eigenvalues by modulus:\n";
    std::vector<std::complex<double>> ev(rep.eigenvalues.data(), rep.eigenvalues.data() + rep.eigenvalues.size());
    std::sort(ev.begin(), ev.end(), [](auto a, auto b) { return std::abs(a) > std::abs(b); });
    int shown = 0;
    for (const auto& e : ev) {
      if (shown >= 12) {
        o << "    ... (" << ev.size() - 12 << " more)\n";
        break;
      }
      char buf[96];
      std::snprintf(buf, sizeof(buf), "    |%.6f|  %+.6f %+.6fi\n", std::abs(e), e.real(), e.imag());
      o << buf;
      ++shown;
    }
    char buf[128];
    std::snprintf(buf, sizeof(buf), "  spectral radius %.6f: %s\n", rep.spectral_radius,
                  rep.stable ? "stable (< 1)" : "NOT stable (>= 1)");
    o << buf;
    if (label == "initial") out.spectral_radius = rep.spectral_radius;
    out.stable = out.stable && rep.stable;
  }
  out.text = o.str();
  return out;
}

}  // namespace skein::cosim
