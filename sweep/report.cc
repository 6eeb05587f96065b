#include "sweep/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "render/figure.h"

namespace skein::sweep {
namespace fs = std::filesystem;
using nlohmann::json;

std::pair<double, double> wilson_interval(long k, long n, double z) {
  if (n <= 0) return {0.0, 1.0};
  const double p = static_cast<double>(k) / n, z2 = z * z, nn = static_cast<double>(n);
  const double centre = (p + z2 / (2 * nn)) / (1 + z2 / nn);
  const double half = z / (1 + z2 / nn) * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

namespace {

// Summary fields that are not a result of the run: prose, paths, per-pair detail.
bool skipped_field(const std::string& k) {
  return k == "min_clearance.pairs" || k == "min_clearance.note" || k == "robustness" ||
         k == "notes" || k == "disturbance_set" || k == "file" ||
         // already the row's own columns
         k == "seed" || k == "variant";
}
// Fields that measure the machine (they differ between two runs of the same seed).
bool timing_field(const std::string& k) {
  return k == "cpu_time_s" || k == "wall_time_s" || k == "real_time_factor" ||
         k == "real_time_factor_cpu" || k.rfind("solves.time_", 0) == 0;
}

std::string scalar_text(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_null()) return "";
  return v.dump();  // numbers: shortest text that reads back to the same double
}

void flatten(const json& j, const std::string& prefix,
             std::vector<std::pair<std::string, std::string>>* out) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) flatten(v, prefix.empty() ? k : prefix + "." + k, out);
  } else if (j.is_array()) {
    const bool scalars =
        std::all_of(j.begin(), j.end(), [](const json& e) { return !e.is_structured(); });
    if (skipped_field(prefix)) return;
    if (scalars) {
      std::string s;
      for (const auto& e : j)
        s += (s.empty() ? "" : prefix == "failures" ? "; " : " ") + scalar_text(e);
      out->emplace_back(prefix, s);
    } else {
      for (size_t i = 0; i < j.size(); ++i) flatten(j[i], prefix + "." + std::to_string(i), out);
    }
  } else if (!skipped_field(prefix)) {
    out->emplace_back(prefix, scalar_text(j));
  }
}

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// A run's summary as the numbers the report counts.
struct RunFacts {
  bool finished = false;
  bool collided = false, crashed = false, infeasible = false, missed = false;
  double clearance = NAN;  // min over vehicle-obstacle and vehicle-vehicle pairs
  bool clearance_exact = true;
  std::vector<double> target_s;  // per target, NAN if not reached
  double rtf = NAN;
};

double num(const json& j, const char* a, const char* b = nullptr) {
  const json* p = &j;
  if (!p->contains(a)) return NAN;
  p = &(*p)[a];
  if (b) {
    if (!p->contains(b)) return NAN;
    p = &(*p)[b];
  }
  return p->is_number() ? p->get<double>() : NAN;
}

RunFacts facts(const RunRecord& r) {
  RunFacts f;
  if (r.summary_json.empty()) return f;
  const json j = json::parse(r.summary_json);
  f.finished = true;
  f.collided = num(j, "collisions", "total") > 0;
  f.crashed = num(j, "crashes", "count") > 0;  // the solid world (summary.json "crashes")
  f.infeasible = num(j, "solves", "infeasible") > 0;
  f.missed = j.contains("all_targets_reached") && !j["all_targets_reached"].get<bool>();
  const double vo = num(j, "min_clearance", "vehicle_obstacle_m"),
               vv = num(j, "min_clearance", "vehicle_vehicle_m");
  if (std::isfinite(vo) || std::isfinite(vv)) {
    const bool vo_first = std::isfinite(vo) && (!std::isfinite(vv) || vo <= vv);
    f.clearance = vo_first ? vo : vv;
    const char* ex = vo_first ? "vehicle_obstacle_exact" : "vehicle_vehicle_exact";
    f.clearance_exact = !j["min_clearance"].contains(ex) || j["min_clearance"][ex].get<bool>();
  }
  if (j.contains("targets"))
    for (const auto& t : j["targets"])
      f.target_s.push_back(t.contains("reached_s") && t["reached_s"].is_number()
                               ? t["reached_s"].get<double>()
                               : NAN);
  f.rtf = num(j, "real_time_factor");
  return f;
}

// nearest-rank quantile of sorted values
double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return NAN;
  const size_t i = static_cast<size_t>(std::max(0.0, std::ceil(q * sorted.size()) - 1));
  return sorted[std::min(i, sorted.size() - 1)];
}

std::string fmt(double v, const char* f = "%.3f") {
  if (!std::isfinite(v)) return "–";
  char b[48];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}

std::string rate_cell(long k, long n) {
  if (n == 0) return "–";
  const auto [lo, hi] = wilson_interval(k, n);
  char b[96];
  std::snprintf(b, sizeof(b), "%ld (%.1f %%, %.1f–%.1f)", k, 100.0 * k / n, 100.0 * lo, 100.0 * hi);
  return b;
}

// One table row: a variant at a grid point.
struct Group {
  std::string label;  // "robust" or "robust, key=v"
  int variant = 0, grid_point = 0;
  long runs = 0, finished = 0, collided = 0, crashed = 0, infeasible = 0, missed = 0,
       not_finished = 0;
  std::vector<double> clearance;
  bool clearance_bound = false;  // some value is a lower bound (never within the broadphase cutoff)
  std::vector<std::vector<double>> target_s;
  std::vector<double> rtf;
};

const render::Rgba kPalette[] = {{0.12f, 0.47f, 0.71f, 1}, {0.84f, 0.15f, 0.16f, 1},
                                 {0.17f, 0.63f, 0.17f, 1}, {1.00f, 0.50f, 0.05f, 1},
                                 {0.58f, 0.40f, 0.74f, 1}, {0.55f, 0.34f, 0.29f, 1},
                                 {0.89f, 0.47f, 0.76f, 1}, {0.50f, 0.50f, 0.50f, 1}};

render::FigureSpec chart(const std::string& title, const std::string& xl, const std::string& yl,
                         double x0, double x1, double y0, double y1) {
  render::FigureSpec f;
  f.title = title;
  f.x_label = xl;
  f.y_label = yl;
  f.equal_axes = false;
  f.start_end_markers = false;
  f.width_px = 1200;
  f.height_px = 800;
  if (!(x1 > x0)) {
    x0 -= 0.5;
    x1 += 0.5;
  }
  f.extent_m = render::Box3{Eigen::Vector3d(x0, y0, 0), Eigen::Vector3d(x1, y1, 0)};
  return f;
}

// An empirical CDF as a staircase.
std::vector<Eigen::Vector3d> cdf_points(std::vector<double> v, double x_lo, double x_hi) {
  std::sort(v.begin(), v.end());
  std::vector<Eigen::Vector3d> p{Eigen::Vector3d(x_lo, 0, 0)};
  for (size_t i = 0; i < v.size(); ++i) {
    p.emplace_back(v[i], static_cast<double>(i) / v.size(), 0);
    p.emplace_back(v[i], static_cast<double>(i + 1) / v.size(), 0);
  }
  p.emplace_back(x_hi, v.empty() ? 0.0 : 1.0, 0);
  return p;
}

bool numeric(const std::string& s, double* v) {
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0' && std::isfinite(*v);
}

// --- the report's stages, in the order write_report runs them ---------------------------------

// sweep.csv (what the runs determine) and sweep_timing.csv (what measures the machine)
void write_tables(const SweepSpec& spec, const std::vector<RunRecord>& records) {
  std::vector<std::string> cols, tcols;
  std::set<std::string> seen, tseen;
  std::vector<std::map<std::string, std::string>> rows(records.size()), trows(records.size());
  for (size_t i = 0; i < records.size(); ++i) {
    if (records[i].summary_json.empty()) continue;
    std::vector<std::pair<std::string, std::string>> kv;
    flatten(json::parse(records[i].summary_json), "", &kv);
    for (auto& [k, v] : kv) {
      if (timing_field(k)) {
        if (tseen.insert(k).second) tcols.push_back(k);
        trows[i][k] = v;
      } else {
        if (seen.insert(k).second) cols.push_back(k);
        rows[i][k] = v;
      }
    }
  }
  std::ostringstream csv, tcsv;
  csv << "id,variant";
  for (const auto& a : spec.grid) csv << "," << csv_cell(a.key);
  csv << ",seed,status,exit_code,error";
  for (const auto& c : cols) csv << "," << csv_cell(c);
  csv << "\n";
  tcsv << "id,elapsed_s";
  for (const auto& c : tcols) tcsv << "," << csv_cell(c);
  tcsv << "\n";
  for (size_t i = 0; i < records.size(); ++i) {
    const RunRecord& r = records[i];
    csv << csv_cell(r.id) << "," << csv_cell(r.variant.empty() ? "base" : r.variant);
    for (const auto& g : r.grid) csv << "," << csv_cell(g.substr(g.find('=') + 1));
    csv << "," << r.seed << "," << to_string(r.status) << "," << r.exit_code << ","
        << csv_cell(r.error);
    for (const auto& c : cols) {
      auto it = rows[i].find(c);
      csv << "," << (it == rows[i].end() ? "" : csv_cell(it->second));
    }
    csv << "\n";
    tcsv << csv_cell(r.id) << "," << json(r.elapsed_s).dump();
    for (const auto& c : tcols) {
      auto it = trows[i].find(c);
      tcsv << "," << (it == trows[i].end() ? "" : csv_cell(it->second));
    }
    tcsv << "\n";
  }
  write_file_atomic(spec.out_dir / "sweep.csv", csv.str());
  write_file_atomic(spec.out_dir / "sweep_timing.csv", tcsv.str());
}

// The runs by (variant, grid point), counted and sorted for the tables and the charts.
std::vector<Group> make_groups(const SweepSpec& spec,
                               const std::vector<std::vector<std::string>>& points,
                               const std::vector<RunRecord>& records) {
  std::vector<Group> groups;
  for (size_t v = 0; v < spec.variants.size(); ++v)
    for (size_t g = 0; g < points.size(); ++g) {
      Group G;
      G.variant = static_cast<int>(v);
      G.grid_point = static_cast<int>(g);
      G.label = spec.variants[v].empty() ? "base" : spec.variants[v];
      for (const auto& kv : points[g]) G.label += ", " + kv;
      groups.push_back(G);
    }
  const auto runs = enumerate_runs(spec);
  std::map<std::string, const RunKey*> key_of;
  for (const auto& k : runs) key_of[run_id(spec, k)] = &k;
  for (const RunRecord& r : records) {
    const RunKey* k = key_of.at(r.id);
    Group& G = groups[static_cast<size_t>(k->variant) * points.size() + k->grid_point];
    ++G.runs;
    const RunFacts f = facts(r);
    if (!f.finished) {
      ++G.not_finished;
      continue;
    }
    ++G.finished;
    G.collided += f.collided;
    G.crashed += f.crashed;
    G.infeasible += f.infeasible;
    G.missed += f.missed;
    if (std::isfinite(f.clearance)) {
      G.clearance.push_back(f.clearance);
      G.clearance_bound = G.clearance_bound || !f.clearance_exact;
    }
    if (G.target_s.size() < f.target_s.size()) G.target_s.resize(f.target_s.size());
    for (size_t t = 0; t < f.target_s.size(); ++t)
      if (std::isfinite(f.target_s[t])) G.target_s[t].push_back(f.target_s[t]);
    if (std::isfinite(f.rtf)) G.rtf.push_back(f.rtf);
  }
  for (auto& G : groups) {
    std::sort(G.clearance.begin(), G.clearance.end());
    for (auto& t : G.target_s) std::sort(t.begin(), t.end());
    std::sort(G.rtf.begin(), G.rtf.end());
  }
  return groups;
}

// sweep.md's header and its two tables
void write_md_tables(std::ostringstream& md, const SweepSpec& spec,
                     const std::vector<RunRecord>& records, const ReportInfo& info,
                     const std::vector<Group>& groups) {
  md << "# Sweep of " << spec.scenario.filename().string() << "\n\n";
  md << "- scenario: `" << spec.scenario.string() << "`\n";
  md << "- variants: ";
  for (size_t v = 0; v < spec.variants.size(); ++v)
    md << (v ? ", " : "") << (spec.variants[v].empty() ? "base" : spec.variants[v]);
  md << "; seeds: " << spec.seeds.size() << " (" << spec.seeds.front() << " … " << spec.seeds.back()
     << ")";
  for (const auto& a : spec.grid) {
    md << "; grid " << a.key << " =";
    for (const auto& v : a.values) md << " " << v;
  }
  for (const auto& s : spec.sets) md << "; --set " << s;
  md << "\n- runs recorded: " << records.size() << " of " << info.total_runs;
  if (info.partial)
    md << " (**partial**: the sweep was interrupted; re-run the same command to finish it)";
  md << "\n";
  if (!info.engine.empty()) md << "- engine: " << info.engine << "\n";
  if (info.wall_s > 0)
    md << "- wall time of this invocation: " << fmt(info.wall_s, "%.1f") << " s\n";
  md << "\nCounts are runs; the rate follows with its 95 % Wilson interval. Collision: FCL "
        "reported "
        "a contact; crash: a vehicle hit something in the solid world and fell; infeasible: at "
        "least one MPC solve had no feasible point; missed: a success "
        "target not reached by its deadline. Not finished: the run errored, crashed or timed out "
        "(its record holds why) and is left out of the rates.\n\n";
  md << "| variant | runs | collision | crash | infeasible solve | missed target | not finished "
        "|\n|---|---|---|---|---|---|---|\n";
  for (const auto& G : groups)
    md << "| " << G.label << " | " << G.runs << " | " << rate_cell(G.collided, G.finished) << " | "
       << rate_cell(G.crashed, G.finished) << " | " << rate_cell(G.infeasible, G.finished) << " | "
       << rate_cell(G.missed, G.finished) << " | " << G.not_finished << " |\n";
  md << "\n| variant | clearance min / p1 / median (m) | time to target (median / max, s) | "
        "real-time factor (median) |\n|---|---|---|---|\n";
  for (const auto& G : groups) {
    std::string tt;
    for (size_t t = 0; t < G.target_s.size(); ++t)
      tt += (t ? "; " : "") + std::string("#") + std::to_string(t + 1) + " " +
            fmt(quantile(G.target_s[t], 0.5), "%.3f") + " / " +
            fmt(G.target_s[t].empty() ? NAN : G.target_s[t].back(), "%.3f") + " (" +
            std::to_string(G.target_s[t].size()) + " reached)";
    md << "| " << G.label << " | " << fmt(G.clearance.empty() ? NAN : G.clearance.front()) << " / "
       << fmt(quantile(G.clearance, 0.01)) << " / " << fmt(quantile(G.clearance, 0.5))
       << (G.clearance_bound ? " (≥: some pairs never came within the 1 m broadphase)" : "")
       << " | " << (tt.empty() ? "–" : tt) << " | " << fmt(quantile(G.rtf, 0.5), "%.1f") << " |\n";
  }
}

// clearance_cdf.png: the per-run minimum clearance's empirical CDF per group
void plot_clearance(const SweepSpec& spec, const std::vector<RunRecord>& records,
                    const std::vector<Group>& groups, std::vector<std::string>& plots) {
  double c_hi = 0.0;
  for (const auto& G : groups)
    if (!G.clearance.empty()) c_hi = std::max(c_hi, G.clearance.back());
  double c_lo = 0.0;
  for (const auto& G : groups)
    if (!G.clearance.empty()) c_lo = std::min(c_lo, G.clearance.front());
  c_hi = c_hi > c_lo ? c_hi * 1.05 + 0.01 : c_lo + 1.0;
  bool bound = false;
  for (const auto& G : groups) bound = bound || G.clearance_bound;
  auto f =
      chart("Minimum clearance per run (" + std::to_string(records.size()) + " runs" +
                (bound ? "; runs at 1 m never came within the 1 m broadphase" : "") + ")",
            "Minimum clearance over the run (m)", "Fraction of runs ≤ x", c_lo, c_hi, 0.0, 1.02);
  for (size_t i = 0; i < groups.size(); ++i) {
    render::Trajectory t;
    t.name = groups[i].label;
    t.color = kPalette[i % 8];
    t.positions_m = cdf_points(groups[i].clearance, c_lo, c_hi);
    f.trajectories.push_back(t);
  }
  f.lines.push_back({{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 1.02, 0)},
                     render::kObstacleRed,
                     1.5,
                     render::LineStyle::dashed});
  render::write_figure_png(f, spec.out_dir / "clearance_cdf.png");
  plots.push_back("clearance_cdf.png");
}

// target_time_cdf.png: time to each target; runs that missed it keep the curve below 1
void plot_target_times(const SweepSpec& spec, const std::vector<Group>& groups,
                       std::vector<std::string>& plots) {
  double t_hi = 0.0;
  size_t n_targets = 0;
  for (const auto& G : groups) {
    n_targets = std::max(n_targets, G.target_s.size());
    for (const auto& t : G.target_s)
      if (!t.empty()) t_hi = std::max(t_hi, t.back());
  }
  if (n_targets > 0 && t_hi > 0) {
    auto ft = chart("Time to each target (solid: target 1, dashed: 2, dotted: 3, …)",
                    "Time the target was reached (s)", "Fraction of runs ≤ x", 0.0, t_hi * 1.05,
                    0.0, 1.02);
    const render::LineStyle styles[] = {render::LineStyle::solid, render::LineStyle::dashed,
                                        render::LineStyle::dotted, render::LineStyle::dash_dot};
    for (size_t i = 0; i < groups.size(); ++i)
      for (size_t t = 0; t < groups[i].target_s.size(); ++t) {
        render::Trajectory tr;
        tr.name = groups[i].label + ", target " + std::to_string(t + 1);
        tr.in_legend = t == 0;
        if (tr.in_legend) tr.name = groups[i].label;
        tr.color = kPalette[i % 8];
        tr.style = styles[t % 4];
        // runs that missed the target count as never (the curve stays below 1)
        std::vector<double> v = groups[i].target_s[t];
        auto pts = cdf_points(v, 0.0, t_hi * 1.05);
        const double scale =
            groups[i].finished > 0 ? static_cast<double>(v.size()) / groups[i].finished : 0.0;
        for (auto& p : pts) p.y() *= scale;
        tr.positions_m = pts;
        ft.trajectories.push_back(tr);
      }
    render::write_figure_png(ft, spec.out_dir / "target_time_cdf.png");
    plots.push_back("target_time_cdf.png");
  }
}

// The rates a figure can show per (variant, grid point) group.
enum class Rate { collision, infeasible, missed };
long rate_count(const Group& G, Rate r) {
  return r == Rate::collision ? G.collided : r == Rate::infeasible ? G.infeasible : G.missed;
}
const char* rate_name(Rate r) {
  return r == Rate::collision ? "collision" : r == Rate::infeasible ? "infeasible" : "missed";
}

// rates_<key>.png for grid axis a when its values are numbers: collision, infeasible and
// missed-target rates with their Wilson intervals against the value, other axes pooled; and, for
// each other axis b with at most 6 values, rates_<key>_by_<other>.png: collision and missed rates,
// one line per (variant, value of b)
void plot_rates(const SweepSpec& spec, const std::vector<std::vector<std::string>>& points,
                const std::vector<Group>& groups, size_t a, std::vector<std::string>& plots) {
  std::vector<double> xs;
  for (const auto& v : spec.grid[a].values) {
    double x;
    if (!numeric(v, &x)) {
      xs.clear();
      break;
    }
    xs.push_back(x);
  }
  if (xs.empty()) return;
  const double x0 = *std::min_element(xs.begin(), xs.end()),
               x1 = *std::max_element(xs.begin(), xs.end());
  const double pad = x1 > x0 ? 0.05 * (x1 - x0) : 0.5;
  auto file_name = [](const std::string& key) {
    std::string n;
    for (char c : key) n += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
    return n;
  };
  // one line: rate r of variant v against axis a, optionally only where axis b has value bval
  auto line = [&](render::FigureSpec& fr, size_t v, Rate r, int b_axis, const std::string& bval,
                  render::Rgba color, render::LineStyle style, const std::string& name) {
    render::Trajectory tr;
    tr.name = name;
    tr.color = color;
    tr.style = style;
    for (size_t x = 0; x < xs.size(); ++x) {
      long k = 0, n = 0;
      const std::string want = spec.grid[a].key + "=" + spec.grid[a].values[x];
      for (const auto& G : groups) {
        if (G.variant != static_cast<int>(v) || points[G.grid_point][a] != want) continue;
        if (b_axis >= 0 && points[G.grid_point][static_cast<size_t>(b_axis)] != bval) continue;
        k += rate_count(G, r);
        n += G.finished;
      }
      if (n == 0) continue;
      tr.positions_m.emplace_back(xs[x], static_cast<double>(k) / n, 0);
      const auto [lo, hi] = wilson_interval(k, n);
      fr.lines.push_back({{Eigen::Vector3d(xs[x], lo, 0), Eigen::Vector3d(xs[x], hi, 0)},
                          color,
                          1.5,
                          render::LineStyle::solid});
    }
    std::sort(tr.positions_m.begin(), tr.positions_m.end(),
              [](const Eigen::Vector3d& l, const Eigen::Vector3d& r) { return l.x() < r.x(); });
    fr.trajectories.push_back(tr);
  };
  auto variant_name = [&](size_t v) {
    return spec.variants[v].empty() ? std::string("base") : spec.variants[v];
  };
  {
    auto fr =
        chart("Rates against " + spec.grid[a].key +
                  (spec.grid.size() > 1 ? " (other grid axes pooled)" : "") +
                  "; bars: 95 % Wilson intervals",
              spec.grid[a].key,
              "Fraction of runs (solid: collision, dashed: infeasible, dotted: missed target)",
              x0 - pad, x1 + pad, 0.0, 1.02);
    const render::LineStyle styles[] = {render::LineStyle::solid, render::LineStyle::dashed,
                                        render::LineStyle::dotted};
    for (size_t v = 0; v < spec.variants.size(); ++v)
      for (Rate r : {Rate::collision, Rate::infeasible, Rate::missed})
        line(fr, v, r, -1, "", kPalette[v % 8], styles[static_cast<int>(r)],
             variant_name(v) + ": " + rate_name(r));
    render::write_figure_png(fr, spec.out_dir / ("rates_" + file_name(spec.grid[a].key) + ".png"));
    plots.push_back("rates_" + file_name(spec.grid[a].key) + ".png");
  }
  for (size_t b = 0; b < spec.grid.size(); ++b) {
    if (b == a || spec.grid[b].values.size() > 6) continue;
    auto fr = chart("Rates against " + spec.grid[a].key + ", one line per " + spec.grid[b].key +
                        (spec.grid.size() > 2 ? " (other grid axes pooled)" : "") +
                        "; bars: 95 % Wilson intervals",
                    spec.grid[a].key, "Fraction of runs (solid: collision, dashed: missed target)",
                    x0 - pad, x1 + pad, 0.0, 1.02);
    size_t colour = 0;
    for (size_t v = 0; v < spec.variants.size(); ++v)
      for (const std::string& bv : spec.grid[b].values) {
        const std::string bval = spec.grid[b].key + "=" + bv;
        const std::string name = variant_name(v) + ", " + bval;
        const render::Rgba c = kPalette[colour++ % 8];
        line(fr, v, Rate::collision, static_cast<int>(b), bval, c, render::LineStyle::solid,
             name + ": collision");
        line(fr, v, Rate::missed, static_cast<int>(b), bval, c, render::LineStyle::dashed,
             name + ": missed");
      }
    const std::string f =
        "rates_" + file_name(spec.grid[a].key) + "_by_" + file_name(spec.grid[b].key) + ".png";
    render::write_figure_png(fr, spec.out_dir / f);
    plots.push_back(f);
  }
}

// sweep_report.json: sweep.md's numbers (the same groups, counts and Wilson intervals) and the
// per-run values of its distributions, for the dashboard of `skein view` (view/viewer.h), so
// that it shows these very figures instead of computing its own.
void write_report_json(const SweepSpec& spec, const std::vector<RunRecord>& records,
                       const ReportInfo& info, const std::vector<Group>& groups) {
  auto rate = [](long k, long n) {
    const auto [lo, hi] = wilson_interval(k, n);
    return json{{"count", k},
                {"of", n},
                {"rate", n > 0 ? json(static_cast<double>(k) / static_cast<double>(n)) : json()},
                {"lo", lo},
                {"hi", hi}};
  };
  json j;
  j["format"] = "skein-sweep-report";
  j["version"] = 1;
  j["scenario"] = spec.scenario.string();
  j["total_runs"] = info.total_runs;
  j["runs_recorded"] = records.size();
  j["partial"] = info.partial;
  j["keep_runs"] = to_string(spec.keep_runs);
  j["groups"] = json::array();
  for (const auto& G : groups) {
    json g;
    g["label"] = G.label;
    g["runs"] = G.runs;
    g["finished"] = G.finished;
    g["not_finished"] = G.not_finished;
    g["collision"] = rate(G.collided, G.finished);
    g["crash"] = rate(G.crashed, G.finished);
    g["infeasible"] = rate(G.infeasible, G.finished);
    g["missed_target"] = rate(G.missed, G.finished);
    g["clearance_m"] = G.clearance;
    g["clearance_lower_bound"] = G.clearance_bound;
    g["target_s"] = G.target_s;
    j["groups"].push_back(g);
  }
  j["runs"] = json::array();
  for (const RunRecord& r : records) {
    const RunFacts f = facts(r);
    j["runs"].push_back({{"id", r.id},
                         {"status", to_string(r.status)},
                         {"seed", r.seed},
                         {"variant", r.variant},
                         {"collided", f.collided},
                         {"crashed", f.crashed},
                         {"infeasible", f.infeasible},
                         {"missed", f.missed}});
  }
  write_file_atomic(spec.out_dir / "sweep_report.json",
                    j.dump(1, ' ', false, json::error_handler_t::replace) + "\n");
}

}  // namespace

std::vector<RunRecord> records_in_order(const SweepSpec& spec) {
  auto by_id = load_records(spec.out_dir);
  std::vector<RunRecord> out;
  for (const auto& k : enumerate_runs(spec)) {
    auto it = by_id.find(run_id(spec, k));
    if (it != by_id.end()) out.push_back(it->second);
  }
  return out;
}

std::string write_report(const SweepSpec& spec, const std::vector<RunRecord>& records,
                         const ReportInfo& info) {
  const auto points = grid_points(spec);
  write_tables(spec, records);
  const std::vector<Group> groups = make_groups(spec, points, records);
  write_report_json(spec, records, info, groups);
  std::ostringstream md;
  write_md_tables(md, spec, records, info, groups);
  std::vector<std::string> plots;
  std::string plot_error;
  if (spec.plots && !records.empty()) {
    try {
      plot_clearance(spec, records, groups, plots);
      plot_target_times(spec, groups, plots);
      for (size_t a = 0; a < spec.grid.size(); ++a) plot_rates(spec, points, groups, a, plots);
    } catch (const std::exception& e) {
      plot_error = e.what();
    }
  }
  md << "\n";
  if (!plots.empty()) {
    md << "Figures:";
    for (const auto& p : plots) md << " `" << p << "`";
    md << "\n\n";
    for (const auto& p : plots) md << "![" << p << "](" << p << ")\n";
  }
  if (!spec.plots) md << "Figures: not drawn (--no-plots).\n";
  if (!plot_error.empty()) md << "Figures: could not be drawn: " << plot_error << "\n";
  write_file_atomic(spec.out_dir / "sweep.md", md.str());
  return md.str();
}

}  // namespace skein::sweep
