// URDF through vbc::sim::internal::load_urdf, the loader World uses for a scenario's arm.urdf
// (vbc sim, collect): urdfdom parses (Debian's, uninstrumented: nearly blind to the fuzzer),
// then vbc checks inertias, limits, mimic joints and meshes and builds the Simbody bodies.
// Meshes resolve against the file's folder, where the test mesh tetra.obj is copied.
// Documented: std::invalid_argument naming the file, link or joint.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>

#include "Simbody.h"
#include "fuzz_support.hpp"
#include "urdf_loader.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  vbc::fuzz::quiet_libraries();
  std::filesystem::copy_file(VBC_ASSETS_DIR "/testdata/sim/tetra.obj",
                             vbc::fuzz::scratch_dir() / "tetra.obj",
                             std::filesystem::copy_options::overwrite_existing);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = vbc::fuzz::write_input("arm.urdf", data, size);
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter(system);
  try {
    (void)vbc::sim::internal::load_urdf(path.string(), matter, SimTK::Transform());
  } catch (const std::invalid_argument&) {
    // The documented rejection of a bad URDF.
  } catch (const std::exception& e) {
    vbc::fuzz::unexpected_exception(e);
  }
  return 0;
}
