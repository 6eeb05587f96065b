// The run viewer's page (viewer.h): the run folder read and checked (run_reader.cc), its data
// packed as little-endian Float32/Uint32 arrays in base64 inside one JSON script element, three.js
// and the page's script and style inlined (embedded_assets.h). The page is written only once
// everything has been read, to a temp file renamed into place.
#include "view/viewer.h"

#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/input_error.h"
#include "embedded_assets.h"
#include "run_data_internal.h"
#include "view_internal.h"

namespace skein::view {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

}  // namespace

std::string base64(const void* data, std::size_t bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((bytes + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes; i += 3) {
    const std::uint32_t v = (p[i] << 16) | (p[i + 1] << 8) | p[i + 2];
    for (int s = 18; s >= 0; s -= 6) out += kAlphabet[(v >> s) & 63];
  }
  if (i < bytes) {
    std::uint32_t v = p[i] << 16;
    if (i + 1 < bytes) v |= p[i + 1] << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

namespace {

// The page decodes with a Float32Array / Uint32Array view of the bytes: little-endian
static_assert(std::endian::native == std::endian::little, "the page's arrays are little-endian");

std::string b64(const std::vector<float>& v) { return base64(v.data(), v.size() * sizeof(float)); }
std::string b64(const std::vector<std::uint32_t>& v) {
  return base64(v.data(), v.size() * sizeof(std::uint32_t));
}

json page_data(const RunData& r) {
  json j;
  j["title"] = r.scenario + (r.variant.empty() ? "" : " [" + r.variant + "]") + " — " + r.scheme +
               (r.robust ? ", robust" : ", nominal");
  j["summary"] = r.summary_line;
  j["dims"] = r.dims;
  j["altitude_m"] = r.altitude_m;
  j["tick_s"] = r.tick_s;
  j["duration_s"] = r.duration_s;
  j["workspace_min_m"] = r.workspace_min_m;
  j["workspace_max_m"] = r.workspace_max_m;
  j["vehicles"] = r.vehicle_names;
  j["radius_m"] = r.vehicle_radius_m;
  j["targets_m"] = r.targets_m;
  j["obstacles"] = json::array();
  for (const auto& o : r.obstacles)
    j["obstacles"].push_back({{"name", o.name},
                              {"popup", !o.known_in_advance},
                              {"detected_s", o.detected_s},
                              {"drawn_as", o.drawn_as},
                              {"vertices", b64(o.vertices_m)},
                              {"triangles", b64(o.triangles)}});
  std::vector<float> times(r.times_s.begin(), r.times_s.end());
  j["arrays"] = {{"times", b64(times)},
                 {"positions", b64(r.positions_m)},
                 {"clearance", b64(r.clearance_m)},
                 {"formation_error", b64(r.formation_error_m)},
                 {"solve_at", b64(r.solve_at_s)},
                 {"solve_vehicle", b64(r.solve_vehicle)},
                 {"solve_time", b64(r.solve_time_s)},
                 {"solve_ok", b64(r.solve_ok)},
                 {"plan_at", b64(r.plan_at_s)},
                 {"plan_vehicle", b64(r.plan_vehicle)},
                 {"plan_first", b64(r.plan_first)},
                 {"plan_count", b64(r.plan_count)},
                 {"plan_hover", b64(r.plan_hover_box_m)},
                 {"plan_points", b64(r.plan_points_m)},
                 {"plan_t", b64(r.plan_point_t_s)},
                 {"kick_at", b64(r.kick_at_s)},
                 {"kick_vehicle", b64(r.kick_vehicle)},
                 {"kick", b64(r.kick_m)}};
  j["marks"] = json::array();
  for (const auto& m : r.marks)
    j["marks"].push_back(
        {{"kind", m.kind}, {"vehicle", m.vehicle}, {"with", m.with}, {"time_s", m.time_s}});
  return j;
}

}  // namespace

std::string script_safe_json(const json& j) {
  std::string s = j.dump(-1, ' ', false, json::error_handler_t::replace);
  // "</" would end the script element: "<\/" is the same JSON string
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    out += s[i];
    if (s[i] == '<' && i + 1 < s.size() && s[i + 1] == '/') out += '\\';
  }
  return out;
}

std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '&':
        o += "&amp;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

void write_page(const fs::path& out, const std::string& text) {
  const fs::path tmp = out.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    f << text;
    if (!f) throw skein::InputError(out.string() + ": cannot be written");
  }
  std::error_code ec;
  fs::rename(tmp, out, ec);
  if (ec) throw skein::InputError(out.string() + ": cannot be written: " + ec.message());
}

void require_three_js() {
  const EmbeddedAssets& a = embedded_assets();
  if (a.three_js.empty() || a.orbit_controls.empty())
    throw skein::InputError(
        "viewer.html: this skein was built without three.js (Debian package libjs-three: "
        "apt-get install libjs-three, then re-run CMake and rebuild)");
}

ViewerInfo write_run_viewer(const fs::path& run_dir, const fs::path& out_arg) {
  require_three_js();
  const RunData r = read_run(run_dir);
  return write_viewer(r, out_arg.empty() ? run_dir / "viewer.html" : out_arg);
}

ViewerInfo write_viewer(const RunData& r, const fs::path& out) {
  require_three_js();
  const EmbeddedAssets& a = embedded_assets();
  const json data = page_data(r);
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>"
    << html_escape(data["title"].get<std::string>()) << " — skein viewer</title>\n<style>"
    << a.page_css << "</style></head>\n<body>\n"
    << "<div id=\"view\"></div>\n"
    << "<div id=\"hud\"><div id=\"title\">" << html_escape(data["title"].get<std::string>())
    << "</div><div id=\"summary\">" << html_escape(r.summary_line) << "</div>\n"
    << "<div id=\"controls\"><button id=\"play\">play</button>"
    << "<input id=\"slider\" type=\"range\" min=\"0\" max=\"1\" step=\"0.0001\" value=\"0\">"
    << "<span id=\"time\"></span> speed <select id=\"speed\"><option>0.25</option>"
    << "<option>0.5</option><option selected>1</option><option>2</option><option>4</option>"
    << "<option>8</option></select> view <button data-view=\"orbit\">orbit</button>"
    << "<button data-view=\"top\">top</button><button data-view=\"side\">side</button>"
    << " <label><input id=\"showplans\" type=\"checkbox\" checked>plans</label>"
    << "<label><input id=\"showtrails\" type=\"checkbox\" checked>trails</label></div>\n"
    << "<div id=\"legend\"></div></div>\n"
    << "<div id=\"table\"></div>\n"
    << "<pre id=\"skein-state\" hidden>{\"ready\": false}</pre>\n"
    << "<noscript>This page needs JavaScript (and WebGL) to show the run.</noscript>\n"
    << "<script id=\"skein-data\" type=\"application/json\">" << script_safe_json(data)
    << "</script>\n<script>" << a.three_js << "</script>\n<script>" << a.orbit_controls
    << "</script>\n<script>" << a.page_js << "</script>\n</body></html>\n";
  const std::string text = h.str();
  write_page(out, text);
  ViewerInfo info;
  info.file = out;
  info.bytes = text.size();
  info.vehicles = static_cast<int>(r.vehicle_names.size());
  info.obstacles = static_cast<int>(r.obstacles.size());
  info.samples = r.times_s.size();
  info.plans = r.plan_at_s.size();
  for (const auto& m : r.marks) (m.kind == "crash" ? info.crashes : info.collisions) += 1;
  info.kicks = static_cast<int>(r.kick_at_s.size());
  info.t_begin_s = r.times_s.front();
  info.t_end_s = r.times_s.back();
  return info;
}

bool is_sweep_folder(const fs::path& dir) {
  std::error_code ec;
  return fs::exists(dir / "sweep.json", ec);
}

}  // namespace skein::view
