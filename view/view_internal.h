// Internal to view/ (not installed): what the run viewer (viewer.cc) and the sweep dashboard
// (dashboard.cc) share.
#pragma once

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace skein::view {

struct RunData;
struct ViewerInfo;
// the page of a run already read (run_data_internal.h) into `out`
ViewerInfo write_viewer(const RunData& run, const std::filesystem::path& out);
// InputError naming libjs-three when this build has no three.js embedded
void require_three_js();

std::string base64(const void* data, std::size_t bytes);
// JSON text safe inside a <script> element ("</" written "<\/")
std::string script_safe_json(const nlohmann::json& j);
std::string html_escape(const std::string& s);
// `text` into `out` through a temp file and a rename; InputError naming `out` on failure
void write_page(const std::filesystem::path& out, const std::string& text);

}  // namespace skein::view
