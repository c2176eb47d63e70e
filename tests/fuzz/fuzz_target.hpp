#pragma once
// Shared by the fuzz targets (SR-14): each tests/fuzz/fuzz_<name>.cpp defines
//   extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
// and is built twice: with libFuzzer (preset `fuzz`, clang, -fsanitize=fuzzer,address,undefined;
// tests/fuzz/run.sh), and with replay_main.cpp in every other build, where CTest runs it over
// the target's seed corpus and its regression inputs (tests/fuzz/corpus/<name>,
// tests/fuzz/regressions/<name>). A violated property aborts, so the fuzzer reports it as a crash.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace cellguard::fuzz {

/// A property of the code under test does not hold: report and abort (a "crash" to libFuzzer).
[[noreturn]] inline void fail(const char* what) {
  std::fprintf(stderr, "cellguard fuzz: property violated: %s\n", what);
  std::abort();
}
#define CELLGUARD_FUZZ_CHECK(cond) \
  do {                             \
    if (!(cond)) ::cellguard::fuzz::fail(#cond); \
  } while (0)

/// A private scratch folder of this process (tmpfs when available), made once.
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    std::filesystem::path base = std::filesystem::exists("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path();
    std::filesystem::path d = base / ("cellguard-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

/// Writes bytes to a file in the scratch folder; returns its path.
inline std::string write_file(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path p = scratch() / name;
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p.string();
}

}  // namespace cellguard::fuzz
