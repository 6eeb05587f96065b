// Shared by the fuzz targets and the regression driver: a private temp folder for the files the
// loaders need (they take paths, not bytes), and the entry points every target defines.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

// The libFuzzer entry point; each *_fuzz.cc defines it. Returns 0. An input that is refused the
// expected way (std::invalid_argument) returns normally; anything else escapes and is a finding.
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace skein::fuzz {

// A seed file (scenarios/*.yaml, assets/**) turned into this target's input format. Each target
// defines it (the mesh target prepends the byte that selects the extension).
std::vector<uint8_t> seed_to_input(const std::filesystem::path& seed_file);

// A folder made with mkdtemp under the system temp dir, removed when the process exits normally
// (a crashed run leaves it behind: it holds the input that crashed, which is what you want).
// One per process because libFuzzer calls the entry point millions of times in one process.
const std::filesystem::path& private_temp_dir();

// Writes `bytes` to private_temp_dir()/name (truncating) and returns the path.
// Throws std::runtime_error if the write fails: that is the harness, not the input.
std::filesystem::path write_temp_file(const std::string& name, std::string_view bytes);

std::vector<uint8_t> read_file_bytes(const std::filesystem::path& file);

// With SKEIN_FUZZ_VERBOSE=1 in the environment, prints "<what>: <message>" to stderr (to see
// why a seed or a regression input is refused); silent otherwise, as fuzzing needs.
void note(const char* what, const std::string& message);

}  // namespace skein::fuzz
