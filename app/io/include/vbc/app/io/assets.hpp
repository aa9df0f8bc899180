#pragma once
/// @file
/// Where vbc's bundled assets are (arm URDF, scenarios, the demo, the default model): no source
/// path is compiled in, so an installed vbc works with the source tree gone.
///
/// In this order: the folder named by the environment variable VBC_ASSETS; else
/// `<prefix>/share/vbc/assets` beside the running executable `<prefix>/bin/vbc` (an installed
/// prefix, or the build tree, where CMake links `share/vbc/assets` to the sources).

#include <filesystem>

namespace vbc::app {

/// The assets folder. @throws std::runtime_error naming the places looked in when none exists.
std::filesystem::path assets_dir();

/// assets_dir() / relative, as a string (for CLI defaults).
std::string asset_path(const std::filesystem::path& relative);

}  // namespace vbc::app
