// ROS camera_info / OpenCV calibration YAML through vbc::app::load_camera_file (vbc detect,
// run, calibrate --camera X.yaml). Documented: std::invalid_argument.
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "vbc/app/io/camera_file.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  vbc::fuzz::quiet_libraries();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = vbc::fuzz::write_input("camera.yaml", data, size);
  try {
    (void)vbc::app::load_camera_file(path);
  } catch (const std::invalid_argument&) {
    // The documented rejection of a bad file.
  } catch (const std::exception& e) {
    vbc::fuzz::unexpected_exception(e);
  }
  return 0;
}
