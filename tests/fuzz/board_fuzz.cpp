// Board spec YAML through vbc::app::parse_board_argument (vbc calibrate --board FILE.yaml), which
// reads it with load_board_file and validates the spec. Documented: std::invalid_argument.
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "vbc/app/io/board_file.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  vbc::fuzz::quiet_libraries();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = vbc::fuzz::write_input("board.yaml", data, size);
  try {
    (void)vbc::app::parse_board_argument(path.string());
  } catch (const std::invalid_argument&) {
    // The documented rejection of a bad file.
  } catch (const std::exception& e) {
    vbc::fuzz::unexpected_exception(e);
  }
  return 0;
}
