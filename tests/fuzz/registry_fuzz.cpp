// Scene registry YAML through vbc::app::load_registry_file (vbc detect --registry, run --scene,
// replay). Documented: std::invalid_argument.
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "vbc/app/io/registry_file.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  vbc::fuzz::quiet_libraries();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = vbc::fuzz::write_input("registry.yaml", data, size);
  try {
    (void)vbc::app::load_registry_file(path);
  } catch (const std::invalid_argument&) {
    // The documented rejection of a bad file.
  } catch (const std::exception& e) {
    vbc::fuzz::unexpected_exception(e);
  }
  return 0;
}
