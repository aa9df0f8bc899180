#include "vbc/app/io/assets.hpp"

#include <cstdlib>
#include <stdexcept>
#include <string>
#include <system_error>

namespace vbc::app {

namespace fs = std::filesystem;

fs::path assets_dir() {
  if (const char* env = std::getenv("VBC_ASSETS"); env != nullptr && *env != '\0') {
    if (!fs::is_directory(env)) {
      throw std::runtime_error(std::string("VBC_ASSETS = '") + env + "' is not a folder");
    }
    return fs::path(env);
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path beside = ec ? fs::path() : exe.parent_path().parent_path() / "share" / "vbc" / "assets";
  if (!beside.empty() && fs::is_directory(beside)) return beside;
  throw std::runtime_error("cannot find vbc's assets: VBC_ASSETS is not set and '" + beside.string() +
                           "' does not exist (set VBC_ASSETS to the assets folder)");
}

std::string asset_path(const fs::path& relative) {
  try {
    return (assets_dir() / relative).string();
  } catch (const std::runtime_error&) {
    return relative.string();  // a CLI default only; using it names the missing file
  }
}

}  // namespace vbc::app
