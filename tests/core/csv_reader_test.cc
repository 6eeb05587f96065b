// The shared reader of a run folder's CSV files (core/csv_reader.h): a good file read field by
// field, and every bad input refused with a message that names the file, the line, the column
// and the text found, worded the same for every caller; a file whose last line has no newline
// refused as cut short.
#include "core/csv_reader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "core/input_error.h"
#include "tests/cli_support.h"

namespace skein {
namespace {

namespace fs = std::filesystem;

class CsvReaderTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::scratch_dir("csv_reader"); }
  void TearDown() override { fs::remove_all(dir_); }

  // `text` written as dir/name, byte for byte; its path
  fs::path write(const std::string& name, const std::string& text) const {
    fs::path f = dir_ / name;
    std::ofstream(f, std::ios::binary) << text;
    return f;
  }

  fs::path dir_;
};

// The InputError's message of `read`, or a note that nothing (or something else) was thrown.
std::string refusal(const std::function<void()>& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("(not an InputError: ") + e.what() + ")";
  }
  return "(no error)";
}

// every field of every row, read to the end
void read_all(CsvReader& r) {
  while (r.next_row())
    for (std::size_t c = 0; c < r.header().size(); ++c) r.number(c);
}

TEST_F(CsvReaderTest, ReadsRowsByNameAndPositionWithTheirLines) {
  const fs::path f =
      write("t.csv", "tick,time_s,name,x_m\r\n0,0.5,leader,-1.25\n7,1e-3,wing,nan\n");
  CsvReader r(f, "a test file");
  r.expect_columns({"tick", "time_s", "name", "x_m"});
  EXPECT_EQ(r.column("name"), 2u);
  ASSERT_TRUE(r.next_row());
  EXPECT_EQ(r.line(), 2);
  EXPECT_EQ(r.integer(0), 0);
  EXPECT_EQ(r.number(1), 0.5);
  EXPECT_EQ(r.text(2), "leader");
  EXPECT_EQ(r.number(3), -1.25);
  EXPECT_EQ(r.where(), f.string() + " line 2");
  EXPECT_EQ(r.where(3), f.string() + " line 2: field 'x_m'");
  ASSERT_TRUE(r.next_row());
  EXPECT_EQ(r.line(), 3);
  EXPECT_EQ(r.integer(0), 7);
  EXPECT_EQ(r.number(1), 1e-3);
  EXPECT_TRUE(std::isnan(r.number(3, /*finite_only=*/false)));
  EXPECT_FALSE(r.next_row());
  EXPECT_FALSE(r.next_row());
}

TEST_F(CsvReaderTest, MissingFileNamesTheFileAndWhyItIsNeeded) {
  const fs::path f = dir_ / "plans.csv";
  EXPECT_EQ(refusal([&] { CsvReader(f, "every run writes it"); }),
            f.string() + ": missing (every run writes it)");
  EXPECT_EQ(refusal([&] { read_text_file(f, "the summary"); }),
            f.string() + ": missing (the summary)");
  // a folder where the file should be
  fs::create_directories(f);
  EXPECT_EQ(refusal([&] { CsvReader(f, "every run writes it"); }),
            f.string() + ": not a regular file");
}

TEST_F(CsvReaderTest, EmptyFileOrEmptyHeaderNamesTheFile) {
  const fs::path f = write("empty.csv", "");
  EXPECT_EQ(refusal([&] { CsvReader(f, "x"); }), f.string() + ": empty (no header line)");
  // an empty first line: no header to find a column in, nor the expected columns
  const fs::path g = write("blank_header.csv", "\n1,2\n");
  EXPECT_EQ(refusal([&] { CsvReader(g, "x").column("x_m"); }),
            g.string() + " line 1: no header row");
  EXPECT_EQ(refusal([&] {
              CsvReader(g, "x").expect_columns({"x_m", "y_m"});
            }),
            g.string() + " line 1: header has 1 columns, expected 2 (x_m,y_m)");
}

TEST_F(CsvReaderTest, MissingColumnNamesTheFileTheColumnAndTheHeader) {
  const fs::path f = write("t.csv", "step,time_s,x_m,y_m\n0,0,0,0\n");
  EXPECT_EQ(refusal([&] { CsvReader(f, "x").column("z_m"); }),
            f.string() + " line 1: no column 'z_m' (header: step,time_s,x_m,y_m)");
  // a long header is quoted cut to 160 characters
  std::string wide = "c0";
  for (int c = 1; c < 60; ++c) wide += ",c" + std::to_string(c);
  const fs::path g = write("wide.csv", wide + "\n");
  const std::string e = refusal([&] { CsvReader(g, "x").column("z_m"); });
  EXPECT_NE(e.find(g.string() + " line 1: no column 'z_m' (header: c0,c1,"), std::string::npos)
      << e;
  EXPECT_NE(e.find("...)"), std::string::npos) << e;
  EXPECT_LT(e.size(), g.string().size() + 220) << e;
}

TEST_F(CsvReaderTest, HeaderNotTheExpectedColumnsNamesTheColumn) {
  const fs::path f = write("t.csv", "step,time,x_m\n0,0,0\n");
  CsvReader r(f, "x");
  EXPECT_EQ(refusal([&] {
              r.expect_columns({"step", "time_s", "x_m"});
            }),
            f.string() + " line 1: column 2 is 'time', expected 'time_s'");
  EXPECT_EQ(refusal([&] {
              r.expect_columns({"step", "time", "x_m", "y_m"});
            }),
            f.string() + " line 1: header has 3 columns, expected 4 (step,time,x_m,y_m)");
}

TEST_F(CsvReaderTest, NonNumericValueNamesTheFileLineColumnAndValue) {
  const fs::path f = write("t.csv", "step,x_m\n0,0.5\n1,abc\n");
  {
    CsvReader r(f, "x");
    EXPECT_EQ(refusal([&] { read_all(r); }),
              f.string() + " line 3: field 'x_m': 'abc' is not a number");
  }
  // an empty field, a number with trailing text, two signs: not numbers either
  for (const std::string bad : {"", "1.5m", "--1"}) {
    const fs::path g = write("g.csv", "x_m,y_m\n" + bad + ",0\n");
    CsvReader r(g, "x");
    ASSERT_TRUE(r.next_row());
    EXPECT_EQ(refusal([&] { r.number(0); }),
              g.string() + " line 2: field 'x_m': '" + bad + "' is not a number");
  }
}

TEST_F(CsvReaderTest, NonFiniteAndNonWholeValuesNameTheColumnAndValue) {
  const fs::path f = write("t.csv", "vehicle,x_m\n1.5,inf\n");
  CsvReader r(f, "x");
  ASSERT_TRUE(r.next_row());
  EXPECT_EQ(refusal([&] { r.number(1); }),
            f.string() + " line 2: field 'x_m': inf is not a finite number");
  EXPECT_TRUE(std::isinf(r.number(1, /*finite_only=*/false)));
  EXPECT_EQ(refusal([&] { r.integer(0); }),
            f.string() + " line 2: field 'vehicle': '1.5' is not a whole number");
  // beyond long long
  const fs::path g = write("big.csv", "tick\n99999999999999999999\n");
  CsvReader b(g, "x");
  ASSERT_TRUE(b.next_row());
  EXPECT_EQ(refusal([&] { b.integer(0); }),
            g.string() + " line 2: field 'tick': '99999999999999999999' is not a whole number");
}

TEST_F(CsvReaderTest, RaggedRowNamesTheFileLineAndFieldCounts) {
  const fs::path f = write("t.csv", "step,x_m,y_m\n0,1,2\n1,3\n");
  {
    CsvReader r(f, "x");
    EXPECT_EQ(refusal([&] { read_all(r); }),
              f.string() + " line 3: 2 fields, expected 3 (step,x_m,y_m)");
  }
  // a row with too many fields
  const fs::path g = write("g.csv", "step,x_m\n0,1,2\n");
  CsvReader r(g, "x");
  EXPECT_EQ(refusal([&] { read_all(r); }), g.string() + " line 2: 3 fields, expected 2 (step,x_m)");
}

// A last line without its newline was cut short: refused before any row, naming the file and
// the cut line, whether it has too few fields, all of them (its last one perhaps cut: "0.25" cut
// to "0.2"), or is the header itself.
TEST_F(CsvReaderTest, FileCutMidLineIsRefusedNamingTheLine) {
  const std::string cut =
      " line 3: the line is cut short (no newline at the end of the file: the file is truncated)";
  const fs::path f = write("t.csv", "step,x_m,y_m\n0,1,2\n1,3");
  EXPECT_EQ(refusal([&] { CsvReader(f, "x"); }), f.string() + cut);
  const fs::path g = write("g.csv", "step,x_m,wz_m\n0,1,2\n1,3,0.2");
  EXPECT_EQ(refusal([&] { CsvReader(g, "x"); }), g.string() + cut);
  const fs::path h = write("h.csv", "step,x_m");
  EXPECT_EQ(refusal([&] { CsvReader(h, "x"); }),
            h.string() +
                " line 1: the line is cut short (no newline at the end of the file: the file is "
                "truncated)");
  // a '\r' is not a newline
  const fs::path k = write("k.csv", "step,x_m\r\n0,1\r");
  EXPECT_EQ(refusal([&] { CsvReader(k, "x"); }),
            k.string() +
                " line 2: the line is cut short (no newline at the end of the file: the file is "
                "truncated)");
}

// A run writes no empty line (cosim/run_logs.cc): one is refused wherever it is, the end of the
// file included.
TEST_F(CsvReaderTest, EmptyLinesAreRefused) {
  const fs::path f = write("t.csv", "step,x_m\n0,1\n\n1,2\n");
  CsvReader r(f, "x");
  EXPECT_EQ(refusal([&] { read_all(r); }), f.string() + " line 3: empty line");
  const fs::path g = write("g.csv", "step,x_m\n0,1\n\n");
  CsvReader e(g, "x");
  ASSERT_TRUE(e.next_row());
  EXPECT_EQ(refusal([&] { e.next_row(); }), g.string() + " line 3: empty line");
  const fs::path h = write("h.csv", "step,x_m\r\n0,1\r\n\r\n");
  CsvReader c(h, "x");
  ASSERT_TRUE(c.next_row());
  EXPECT_EQ(refusal([&] { c.next_row(); }), h.string() + " line 3: empty line");
}

}  // namespace
}  // namespace skein
