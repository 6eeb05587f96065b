// The CSV files of a run folder read back (trajectory.csv, plans.csv, clearances.csv, ...: what
// cosim/run_logs.cc writes) by the tools that read run folders without the simulation (view/,
// exporter/). One reader, so that a file is split, checked and refused the same way wherever it
// is read: a header line, then rows of fields separated by ',' (no quoting: a run writes none),
// a '\r' before the '\n' dropped, every row with as many fields as the header, numbers parsed
// whole. Every refusal is a skein::InputError naming the file, the line and, for a field, its
// column and the text found there.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace skein {

// How the refusals are worded. The viewer and the exporter each worded theirs before they
// shared this reader, and their tests and documentation quote them (docs/viewer.md,
// docs/export.md); both name the same things: the file, the line, the column, the text found.
enum class CsvWording {
  field,   // "<file> line 3: field 'x_m': 'abc' is not a number"   (skein view)
  column,  // "<file>: line 3, column x_m: not a number, got 'abc'" (skein export)
};

struct CsvOptions {
  CsvWording wording = CsvWording::field;
  // true: every line ends with '\n' and every line is a row, as a run writes them; a file whose
  // last line has no '\n' was cut short and is refused as such. false (a file that may have been
  // edited by hand): a last line without '\n' is read as a row (if it has too few fields, the
  // refusal says the file ends mid-line), an empty last line is ignored, an empty line elsewhere
  // refused.
  bool whole_lines = true;
};

// The bytes of `file`. Refused when it does not exist (`why_needed` says why it should be
// there), is not a regular file or cannot be read.
std::string read_text_file(const std::filesystem::path& file, const std::string& why_needed,
                           CsvWording wording = CsvWording::field);

// One CSV file, read row by row: construction reads the file (read_text_file) and its header
// line; next_row() moves to the next row and checks its field count; the accessors read the
// current row's fields.
class CsvReader {
 public:
  CsvReader(std::filesystem::path file, const std::string& why_needed, CsvOptions options = {});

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

  // Where the current row is, in the reader's wording, to begin a caller's own refusal with:
  // "<file> line 3" / "<file>: line 3"; with a column, "<file> line 3: field 'x_m'" /
  // "<file>: line 3, column x_m".
  std::string where() const;
  std::string where(std::size_t c) const;

 private:
  bool next_line();
  std::string place(int line) const;
  // the refusal in the reader's wording: `field_text` or `column_text`
  [[noreturn]] void refuse(const std::string& field_text, const std::string& column_text) const;

  std::filesystem::path file_;
  CsvOptions options_;
  std::string text_;
  std::size_t pos_ = 0;       // where the next line starts in text_
  int line_ = 0;              // the line last read
  bool line_empty_ = false;   // it was empty (after its '\r')
  bool line_no_eol_ = false;  // it ended the file without '\n'
  std::vector<std::string> header_, fields_;
};

}  // namespace skein
