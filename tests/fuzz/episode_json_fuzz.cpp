// An episode's episode.json through vbc::policy::read_episode_info (vbc collect's resume, train,
// dataset merge). Documented (as read_dataset_info's): std::runtime_error.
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
  const auto path = vbc::fuzz::write_input("episode.json", data, size);
  try {
    (void)vbc::policy::read_episode_info(path);
  } catch (const std::runtime_error&) {
    // The documented rejection of a bad file.
  } catch (const std::exception& e) {
    vbc::fuzz::unexpected_exception(e);
  }
  return 0;
}
