// The CSV files of a run folder read back (trajectory.csv, plans.csv, clearances.csv, ...: what
// cosim/run_logs.cc writes) by the tools that read run folders without the simulation (view/,
// exporter/). One reader, so that a file is split, checked and refused the same way wherever it
// is read: a header line, then rows of fields separated by ',' (no quoting: a run writes none),
// a '\r' before the '\n' dropped, every row with as many fields as the header, numbers parsed
// whole. Every refusal is a skein::InputError naming the file, the line and, for a field, its
// column and the text found there, worded the same for every caller:
// "<file> line 3: field 'x_m': 'abc' is not a number".
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace skein {

// The bytes of `file`. Refused when it does not exist (`why_needed` says why it should be
// there), is not a regular file or cannot be read.
std::string read_text_file(const std::filesystem::path& file, const std::string& why_needed);

// One CSV file, read row by row: construction reads the file (read_text_file) and its header
// line; next_row() moves to the next row and checks its field count; the accessors read the
// current row's fields. Every line ends with '\n', as a run writes them (cosim/run_logs.cc): a
// file whose last line has no '\n' was cut short and is refused as such, naming the file and that
// line, before any row is read (so a value cut inside the last field is never read as whole). An
// empty line is refused wherever it is, the end of the file included: a run writes none.
class CsvReader {
 public:
  CsvReader(std::filesystem::path file, const std::string& why_needed);

  const std::filesystem::path& file() const { return file_; }
  const std::vector<std::string>& header() const { return header_; }
  // The header must be exactly `columns`, in this order.
  void expect_columns(const std::vector<std::string>& columns) const;
  // The index of the column named `name`; refused, quoting the header, when there is none (and
  // when the first line is empty or starts with ',': no header row).
  std::size_t column(const std::string& name) const;

  // Moves to the next row; false at the end of the file.
  bool next_row();
  int line() const { return line_; }  // the current row's line in the file (1: the header)
  const std::string& text(std::size_t c) const { return fields_[c]; }
  // The field of column `c` parsed whole by strtod; refused when it is not a number or, with
  // `finite_only`, when it is NaN or infinite.
  double number(std::size_t c, bool finite_only = true) const;
  // The field of column `c` as a decimal whole number (an optional sign, digits, within
  // long long); refused otherwise.
  long long integer(std::size_t c) const;

  // Where the current row is, to begin a caller's own refusal with: "<file> line 3"; with a
  // column, "<file> line 3: field 'x_m'".
  std::string where() const;
  std::string where(std::size_t c) const;

 private:
  bool next_line();
  std::string place(int line) const;

  std::filesystem::path file_;
  std::string text_;
  std::size_t pos_ = 0;      // where the next line starts in text_
  int line_ = 0;             // the line last read
  bool line_empty_ = false;  // it was empty (after its '\r')
  std::vector<std::string> header_, fields_;
};

}  // namespace skein
