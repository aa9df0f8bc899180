// A model directory's model.json through vbc::policy::read_model_info (what PolicyModel and vbc
// demo read before the network). Documented: std::runtime_error naming the bad field.
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "vbc/policy/model_info.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  vbc::fuzz::quiet_libraries();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = vbc::fuzz::write_input("model/model.json", data, size);
  try {
    (void)vbc::policy::read_model_info(path.parent_path());
  } catch (const std::runtime_error&) {
    // The documented rejection of a bad file.
  } catch (const std::exception& e) {
    vbc::fuzz::unexpected_exception(e);
  }
  return 0;
}
