#include "tests/fuzz/fuzz_support.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <system_error>

namespace skein::fuzz {
namespace {

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    std::string templ = (std::filesystem::temp_directory_path() / "skein-fuzz-XXXXXX").string();
    if (!mkdtemp(templ.data()))
      throw std::runtime_error("mkdtemp(" + templ + "): " + std::strerror(errno));
    path = templ;
  }
  ~TempDir() {
    std::error_code ec;  // never throw from here; a leftover folder in /tmp is harmless
    std::filesystem::remove_all(path, ec);
  }
};

}  // namespace

const std::filesystem::path& private_temp_dir() {
  // A function-local static, not a global the rest of the project could see: the fuzzing
  // process reuses one folder for every input instead of creating millions.
  static const TempDir dir;
  return dir.path;
}

std::filesystem::path write_temp_file(const std::string& name, std::string_view bytes) {
  const std::filesystem::path p = private_temp_dir() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) throw std::runtime_error("cannot write fuzz input to " + p.string());
  return p;
}

std::vector<uint8_t> read_file_bytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void note(const char* what, const std::string& message) {
  const char* v = std::getenv("SKEIN_FUZZ_VERBOSE");
  if (v && std::string(v) == "1") std::fprintf(stderr, "  %s: %s\n", what, message.c_str());
}

}  // namespace skein::fuzz
