// The sweep dashboard (viewer.h): index.html from the sweep's own report (sweep_report.json,
// sweep/report.h: the same groups, counts and Wilson intervals as sweep.md), with inline SVG
// charts of the clearance and target-time distributions and a link to the viewer of every kept
// run, each checked to be a run of this sweep before anything is written.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/input_error.h"
#include "run_data_internal.h"
#include "view/viewer.h"
#include "view_internal.h"

namespace skein::view {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

json read_json_file(const fs::path& file, const std::string& why) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw skein::InputError(file.string() + ": missing (" + why + ")");
  std::ifstream f(file, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  try {
    return json::parse(s.str());
  } catch (const json::parse_error& e) {
    throw skein::InputError(file.string() + ": not valid JSON at byte " + std::to_string(e.byte));
  }
}

std::string fmt(double v, const char* f = "%.3f") {
  if (!std::isfinite(v)) return "–";
  char b[64];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}

const char* const kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};

// An empirical CDF chart: one step line per series (values sorted), the x range over all series
// (and 0 when `zero_line`), y the fraction of `of[i]` runs (a series below 1 at its end: runs
// without a value, e.g. a target missed).
std::string cdf_svg(const std::string& xlabel, const std::vector<std::string>& names,
                    const std::vector<std::vector<double>>& values, const std::vector<double>& of,
                    bool zero_line) {
  const double W = 560, H = 300, L = 56, R = 16, T = 12, B = 40;
  double lo = zero_line ? 0.0 : INFINITY, hi = zero_line ? 0.0 : -INFINITY;
  for (const auto& v : values)
    for (double x : v) {
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  if (!std::isfinite(lo)) return "<p>(no values)</p>";
  if (hi - lo < 1e-9) {
    lo -= 0.5;
    hi += 0.5;
  }
  const double pad = 0.04 * (hi - lo);
  lo -= pad;
  hi += pad;
  auto X = [&](double x) { return L + (x - lo) / (hi - lo) * (W - L - R); };
  auto Y = [&](double y) { return T + (1.0 - y) * (H - T - B); };
  std::ostringstream s;
  s << "<svg class=\"chart\" viewBox=\"0 0 " << W << " " << H << "\" width=\"" << W
    << "\" height=\"" << H << "\">";
  s << "<rect x=\"" << L << "\" y=\"" << T << "\" width=\"" << W - L - R << "\" height=\""
    << H - T - B << "\" fill=\"none\" stroke=\"#999\"/>";
  for (int k = 0; k <= 4; ++k) {
    const double y = k / 4.0, x = lo + (hi - lo) * k / 4.0;
    s << "<text x=\"" << L - 6 << "\" y=\"" << Y(y) + 4 << "\" text-anchor=\"end\">"
      << fmt(y, "%.2f") << "</text>";
    s << "<text x=\"" << X(x) << "\" y=\"" << H - B + 16 << "\" text-anchor=\"middle\">"
      << fmt(x, "%.2f") << "</text>";
  }
  s << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 6 << "\" text-anchor=\"middle\">"
    << html_escape(xlabel) << "</text>";
  if (zero_line)
    s << "<line x1=\"" << X(0) << "\" x2=\"" << X(0) << "\" y1=\"" << T << "\" y2=\"" << H - B
      << "\" stroke=\"#444\" stroke-dasharray=\"4 3\"/>";
  for (std::size_t i = 0; i < values.size(); ++i) {
    const auto& v = values[i];
    if (v.empty() || of[i] <= 0) continue;
    std::ostringstream d;
    d << "M" << X(lo) << "," << Y(0);
    for (std::size_t k = 0; k < v.size(); ++k) {
      d << " L" << X(v[k]) << "," << Y(static_cast<double>(k) / of[i]);
      d << " L" << X(v[k]) << "," << Y(static_cast<double>(k + 1) / of[i]);
    }
    d << " L" << X(hi) << "," << Y(static_cast<double>(v.size()) / of[i]);
    s << "<path d=\"" << d.str() << "\" fill=\"none\" stroke-width=\"2\" stroke=\""
      << kPalette[i % 8] << "\"><title>" << html_escape(names[i]) << "</title></path>";
    s << "<text x=\"" << L + 8 << "\" y=\"" << T + 16 + 15 * static_cast<double>(i) << "\" fill=\""
      << kPalette[i % 8] << "\">" << html_escape(names[i]) << "</text>";
  }
  s << "</svg>";
  return s.str();
}

// "k (r %, lo–hi %)" and a bar: the rate and its 95 % Wilson interval on [0, 1]
std::string rate_cell(const json& r) {
  const long n = r.value("of", 0L), k = r.value("count", 0L);
  if (n == 0) return "<td>–</td>";
  const double lo = r.value("lo", 0.0), hi = r.value("hi", 1.0),
               p = static_cast<double>(k) / static_cast<double>(n);
  std::ostringstream s;
  s << "<td>" << k << " (" << fmt(100 * p, "%.1f") << " %, " << fmt(100 * lo, "%.1f") << "–"
    << fmt(100 * hi, "%.1f") << ")<br><svg width=\"120\" height=\"10\"><rect x=\"0\" y=\"4\" "
    << "width=\"120\" height=\"2\" fill=\"#ddd\"/><rect x=\"" << 120 * lo << "\" y=\"1\" width=\""
    << std::max(1.0, 120 * (hi - lo)) << "\" height=\"8\" fill=\"#9ab\"/><rect x=\"" << 120 * p - 1
    << "\" y=\"0\" width=\"2\" height=\"10\" fill=\"#c00\"/></svg></td>";
  return s.str();
}

// the kept run folder checked against its record: the same run, not a foreign one
void check_kept_run(const fs::path& sweep, const fs::path& kept, const json& record_or_null) {
  const std::string id = kept.filename().string();
  if (record_or_null.is_null())
    throw skein::InputError(kept.string() + ": no record " +
                            (sweep / "runs" / (id + ".json")).string() +
                            " for it: not a run of this sweep (remove it, or view it alone with "
                            "skein view " +
                            kept.string() + ")");
  const fs::path summary = kept / "summary.json";
  const json s = read_json_file(summary, "a kept run folder holds the run's files");
  const json& rs = record_or_null.contains("summary") ? record_or_null["summary"] : json();
  for (const char* f : {"trajectory_hash", "scenario", "seed"}) {
    const json a = s.contains(f) ? s[f] : json(),
               b = rs.is_object() && rs.contains(f) ? rs[f] : json();
    if (a != b)
      throw skein::InputError(summary.string() + ": field '" + f + "' is " + a.dump() + " but " +
                              (sweep / "runs" / (id + ".json")).string() + " records " + b.dump() +
                              ": a foreign run in the sweep folder");
  }
}

}  // namespace

DashboardInfo write_sweep_dashboard(const fs::path& dir, const fs::path& out_arg) {
  require_three_js();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw skein::InputError(dir.string() + ": no such folder");
  const json def = read_json_file(dir / "sweep.json", "the sweep's definition");
  const json rep = read_json_file(dir / "sweep_report.json",
                                  "the report's numbers, written at the end of every skein sweep "
                                  "since the dashboard exists: re-run the same skein sweep command "
                                  "(finished runs are not run again) to write it");
  if (rep.value("format", std::string()) != "skein-sweep-report")
    throw skein::InputError((dir / "sweep_report.json").string() +
                            ": field 'format' is not \"skein-sweep-report\"");
  if (!rep.contains("groups") || !rep["groups"].is_array())
    throw skein::InputError((dir / "sweep_report.json").string() + ": field 'groups' is missing");

  // every kept run: its record, the same run, readable: checked before anything is written
  std::vector<fs::path> kept;
  if (fs::is_directory(dir / "kept", ec))
    for (const auto& e : fs::directory_iterator(dir / "kept", ec))
      if (e.is_directory(ec)) kept.push_back(e.path());
  std::sort(kept.begin(), kept.end());
  std::vector<RunData> runs;
  std::vector<json> records;
  for (const auto& k : kept) {
    const fs::path rec = dir / "runs" / (k.filename().string() + ".json");
    const json r = fs::exists(rec, ec) ? read_json_file(rec, "") : json();
    check_kept_run(dir, k, r);
    runs.push_back(read_run(k));
    records.push_back(r);
  }

  DashboardInfo info;
  for (const auto& r : runs) info.run_viewers.push_back(write_viewer(r, r.dir / "viewer.html"));

  const std::string scenario = def.value("scenario", rep.value("scenario", std::string()));
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Sweep of "
    << html_escape(scenario) << " — skein</title><style>"
    << "body{font:14px/1.4 system-ui,sans-serif;margin:20px;color:#222}table{border-collapse:"
       "collapse}td,th{border:1px solid #ccc;padding:4px 8px;text-align:left;vertical-align:top}"
       "th{background:#f0f1f4}.chart text{font-size:11px}.charts{display:flex;flex-wrap:wrap;"
       "gap:24px}.bad{color:#c00}"
    << "</style></head><body>\n<h1>Sweep of " << html_escape(fs::path(scenario).filename().string())
    << "</h1>\n<p>" << html_escape(scenario) << ": " << rep.value("runs_recorded", 0) << " of "
    << rep.value("total_runs", 0) << " runs recorded"
    << (rep.value("partial", false) ? " (<b>partial</b>: interrupted; re-run the same command)"
                                    : "")
    << "; kept run folders: " << html_escape(rep.value("keep_runs", std::string("?")))
    << ". Rates are of finished runs, with their 95 % Wilson interval (the bar: the interval, "
       "red: the rate), as in sweep.md.</p>\n";
  h << "<table id=\"rates\"><tr><th>variant</th><th>runs</th><th>collision</th><th>crash</th>"
       "<th>infeasible solve</th><th>missed target</th><th>not finished</th><th>clearance min / "
       "median (m)</th></tr>\n";
  std::vector<std::string> names;
  std::vector<std::vector<double>> clear;
  std::vector<double> of_clear;
  std::vector<std::string> tnames;
  std::vector<std::vector<double>> tvals;
  std::vector<double> of_t;
  for (const auto& g : rep["groups"]) {
    const std::string label = g.value("label", std::string());
    std::vector<double> c = g.value("clearance_m", std::vector<double>());
    h << "<tr><td>" << html_escape(label) << "</td><td>" << g.value("runs", 0) << "</td>"
      << rate_cell(g.value("collision", json::object()))
      << rate_cell(g.value("crash", json::object()))
      << rate_cell(g.value("infeasible", json::object()))
      << rate_cell(g.value("missed_target", json::object())) << "<td>" << g.value("not_finished", 0)
      << "</td><td>" << (c.empty() ? "–" : fmt(c.front()) + " / " + fmt(c[(c.size() - 1) / 2]))
      << (g.value("clearance_lower_bound", false) ? " (≥)" : "") << "</td></tr>\n";
    names.push_back(label);
    clear.push_back(c);
    of_clear.push_back(static_cast<double>(c.size()));
    const auto ts = g.value("target_s", std::vector<std::vector<double>>());
    for (std::size_t t = 0; t < ts.size(); ++t) {
      tnames.push_back(label + ", target " + std::to_string(t + 1));
      tvals.push_back(ts[t]);
      of_t.push_back(static_cast<double>(g.value("finished", 0)));
    }
    ++info.groups;
  }
  h << "</table>\n<div class=\"charts\"><div><h2>Minimum clearance per run</h2>"
    << cdf_svg("min clearance (m), FCL, vehicle–obstacle and vehicle–vehicle", names, clear,
               of_clear, true)
    << "</div><div><h2>Time to each target</h2>"
    << cdf_svg("time to target (s); a curve below 1 at its end: runs that missed it", tnames, tvals,
               of_t, false)
    << "</div></div>\n<h2>Kept runs</h2>\n";
  if (runs.empty()) {
    h << "<p>No run folder was kept (--keep-runs "
      << html_escape(rep.value("keep_runs", std::string())) << ", or every run succeeded).</p>\n";
  } else {
    h << "<table id=\"kept\"><tr><th>run</th><th>status</th><th>what went "
         "wrong</th><th>summary</th></tr>\n";
    for (std::size_t i = 0; i < runs.size(); ++i) {
      const std::string id = kept[i].filename().string();
      std::string what;
      for (const auto& r : rep.value("runs", json::array()))
        if (r.value("id", std::string()) == id)
          for (const char* f : {"collided", "crashed", "infeasible", "missed"})
            if (r.value(f, false)) what += std::string(what.empty() ? "" : ", ") + f;
      h << "<tr><td><a class=\"viewer\" href=\"kept/" << html_escape(id) << "/viewer.html\">"
        << html_escape(id) << "</a></td><td>"
        << html_escape(records[i].value("status", std::string())) << "</td><td class=\"bad\">"
        << html_escape(what) << "</td><td>" << html_escape(runs[i].summary_line) << "</td></tr>\n";
    }
    h << "</table>\n";
  }
  json st = {{"ready", true},
             {"groups", info.groups},
             {"kept_runs", runs.size()},
             {"viewer_links", runs.size()}};
  h << "<pre id=\"skein-state\" hidden>" << html_escape(st.dump()) << "</pre>\n</body></html>\n";
  const fs::path out = out_arg.empty() ? dir / "index.html" : out_arg;
  const std::string text = h.str();
  write_page(out, text);
  info.file = out;
  info.bytes = text.size();
  return info;
}

}  // namespace skein::view
