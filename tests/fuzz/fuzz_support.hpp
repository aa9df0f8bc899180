#pragma once
// What every fuzz target of tests/fuzz shares: a scratch folder in /dev/shm for the loaders that
// only open files by path (which is all of vbc's), quiet libraries, and the rule that an
// exception of a type the loader does not document is a finding, not a rejected input.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <typeinfo>

namespace vbc::fuzz {

/// /dev/shm/vbc-fuzz-<pid>/ (created on first use, removed at a normal exit): one per process,
/// so that several fuzzers, or -jobs workers, never share input files. RAM-backed, since every
/// execution writes its input there.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    std::filesystem::path d = "/dev/shm/vbc-fuzz-" + std::to_string(::getpid());
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all("/dev/shm/vbc-fuzz-" + std::to_string(::getpid()), ec);
    });
    return d;
  }();
  return dir;
}

/// Writes the input to `scratch_dir()/name` (replacing it) and returns that path.
inline std::filesystem::path write_input(const std::string& name, const std::uint8_t* data,
                                         std::size_t size) {
  const std::filesystem::path path = scratch_dir() / name;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

/// Called for an exception the loader does not document: prints its type and message and
/// aborts, which libFuzzer reports as a crash (and saves the input).
[[noreturn]] inline void unexpected_exception(const std::exception& e) {
  std::fprintf(stderr, "fuzz: undocumented exception %s: %s\n", typeid(e).name(), e.what());
  std::abort();
}

/// Quiets what the loaders' libraries print and pins them to one thread, so that a fuzzer's
/// output is libFuzzer's and one execution is one core's work. For LLVMFuzzerInitialize.
void quiet_libraries();

}  // namespace vbc::fuzz
