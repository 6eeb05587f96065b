#include "core/csv_reader.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string_view>
#include <utility>

#include "core/input_error.h"

namespace skein {

namespace fs = std::filesystem;

namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ",") + n;
  return s;
}

}  // namespace

std::string read_text_file(const fs::path& file, const std::string& why_needed) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw InputError(file.string() + ": missing (" + why_needed + ")");
  if (!fs::is_regular_file(file, ec)) throw InputError(file.string() + ": not a regular file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot be read");
  std::ostringstream s;
  s << in.rdbuf();
  if (!in && !in.eof()) throw InputError(file.string() + ": cannot be read");
  return s.str();
}

CsvReader::CsvReader(fs::path file, const std::string& why_needed) : file_(std::move(file)) {
  text_ = read_text_file(file_, why_needed);
  if (text_.empty()) throw InputError(file_.string() + ": empty (no header line)");
  if (text_.back() != '\n') {
    // a run always ends its lines with a newline: the last line was cut short, perhaps inside
    // its last field, whose value would be read as whole
    const auto lines = std::count(text_.begin(), text_.end(), '\n');
    throw InputError(place(static_cast<int>(lines) + 1) +
                     ": the line is cut short (no newline at the end of the file: the file is "
                     "truncated)");
  }
  next_line();  // there is one: the text is not empty
  header_ = fields_;
}

void CsvReader::expect_columns(const std::vector<std::string>& columns) const {
  const std::string at = place(1);
  if (header_.size() != columns.size()) {
    const std::string s = at + ": header has " + std::to_string(header_.size()) +
                          " columns, expected " + std::to_string(columns.size()) + " (" +
                          joined(columns) + ")";
    throw InputError(s);
  }
  for (std::size_t c = 0; c < columns.size(); ++c)
    if (header_[c] != columns[c]) {
      const std::string s = at + ": column " + std::to_string(c + 1) + " is '" + header_[c] +
                            "', expected '" + columns[c] + "'";
      throw InputError(s);
    }
}

std::size_t CsvReader::column(const std::string& name) const {
  // (expect_columns says what the first line should have been instead)
  if (header_[0].empty()) throw InputError(place(1) + ": no header row");
  const auto it = std::find(header_.begin(), header_.end(), name);
  if (it == header_.end()) {
    std::string h = joined(header_);
    if (h.size() > 160) h = h.substr(0, 157) + "...";
    const std::string s = place(1) + ": no column '" + name + "' (header: " + h + ")";
    throw InputError(s);
  }
  return static_cast<std::size_t>(it - header_.begin());
}

bool CsvReader::next_row() {
  if (!next_line()) return false;
  // a run writes no empty line, not even at the end of a file
  if (line_empty_) throw InputError(where() + ": empty line");
  if (fields_.size() != header_.size())
    throw InputError(where() + ": " + std::to_string(fields_.size()) + " fields, expected " +
                     std::to_string(header_.size()) + " (" + joined(header_) + ")");
  return true;
}

double CsvReader::number(std::size_t c, bool finite_only) const {
  const std::string& s = fields_[c];
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size())
    throw InputError(where(c) + ": '" + s + "' is not a number");
  if (finite_only && !std::isfinite(v))
    throw InputError(where(c) + ": " + s + " is not a finite number");
  return v;
}

long long CsvReader::integer(std::size_t c) const {
  const std::string& s = fields_[c];
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
    throw InputError(where(c) + ": '" + s + "' is not a whole number");
  return v;
}

std::string CsvReader::where() const { return place(line_); }

std::string CsvReader::where(std::size_t c) const {
  return place(line_) + ": field '" + header_[c] + "'";
}

bool CsvReader::next_line() {
  if (pos_ >= text_.size()) return false;
  std::size_t eol = text_.find('\n', pos_);
  if (eol == std::string::npos) eol = text_.size();  // (refused by the constructor)
  std::string_view line(text_.data() + pos_, eol - pos_);
  pos_ = eol + 1;
  ++line_;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  line_empty_ = line.empty();
  fields_.clear();
  std::size_t a = 0;
  for (;;) {
    const std::size_t b = line.find(',', a);
    fields_.emplace_back(line.substr(a, b == std::string_view::npos ? line.size() - a : b - a));
    if (b == std::string_view::npos) break;
    a = b + 1;
  }
  return true;
}

std::string CsvReader::place(int line) const {
  return file_.string() + " line " + std::to_string(line);
}

}  // namespace skein
