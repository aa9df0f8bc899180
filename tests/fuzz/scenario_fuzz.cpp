// Scenario YAML through vbc::app::load_scenario (vbc sim, collect, run), which parses with yaml-cpp
// and validates into sim's config structs (SimConfig::validate). Documented: std::invalid_argument.
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "vbc/app/io/scenario_file.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  vbc::fuzz::quiet_libraries();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = vbc::fuzz::write_input("scenario.yaml", data, size);
  try {
    (void)vbc::app::load_scenario(path.string());
  } catch (const std::invalid_argument&) {
    // The documented rejection of a bad file.
  } catch (const std::exception& e) {
    vbc::fuzz::unexpected_exception(e);
  }
  return 0;
}
