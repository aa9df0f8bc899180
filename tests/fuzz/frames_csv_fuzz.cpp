// An episode's frames.csv through vbc::policy::read_frames_csv (vbc train, dataset info, export).
// Documented: std::runtime_error naming file and line.
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "vbc/policy/dataset.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  vbc::fuzz::quiet_libraries();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = vbc::fuzz::write_input("frames.csv", data, size);
  try {
    (void)vbc::policy::read_frames_csv(path);
  } catch (const std::runtime_error&) {
    // The documented rejection of a bad file.
  } catch (const std::exception& e) {
    vbc::fuzz::unexpected_exception(e);
  }
  return 0;
}
