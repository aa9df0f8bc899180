// Loads the training module on first use and forwards trainer.hpp's LibTorch functions to it.
#include "training_module.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#ifndef VBC_TORCH_MODULE_RELPATH
#error "VBC_TORCH_MODULE_RELPATH: the module's path relative to the executable's folder"
#endif
#ifndef VBC_TORCH_MODULE_NAME
#error "VBC_TORCH_MODULE_NAME: the module's file name"
#endif

namespace vbc::policy {

namespace fs = std::filesystem;

namespace detail {

namespace {

using EntryFn = const TrainingEntryPoints* (*)();
constexpr const char* kEntrySymbol = "vbc_policy_torch_entry_points";

const TrainingEntryPoints* checked(EntryFn entry, const std::string& where) {
  const TrainingEntryPoints* points = entry();
  if (points == nullptr || points->abi_version != kTrainingAbiVersion) {
    throw std::runtime_error("the training module " + where + " is of another vbc version (ABI " +
                             std::to_string(points ? points->abi_version : -1) + ", this vbc " +
                             std::to_string(kTrainingAbiVersion) + ")");
  }
  return points;
}

fs::path executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

const TrainingEntryPoints* load() {
  // Already in the process (linked, or loaded by someone else): no second copy.
  if (auto entry = reinterpret_cast<EntryFn>(dlsym(RTLD_DEFAULT, kEntrySymbol))) {
    return checked(entry, "linked into this program");
  }
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("VBC_TORCH_MODULE"); env && *env) candidates.emplace_back(env);
  if (const fs::path dir = executable_dir(); !dir.empty()) {
    candidates.push_back((dir / VBC_TORCH_MODULE_RELPATH).lexically_normal().string());
  }
  candidates.emplace_back(VBC_TORCH_MODULE_NAME);  // the library search path
  std::string tried;
  for (const std::string& file : candidates) {
    // RTLD_LOCAL: LibTorch's many symbols stay out of the global scope.
    if (void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL)) {
      if (auto entry = reinterpret_cast<EntryFn>(dlsym(handle, kEntrySymbol))) return checked(entry, "'" + file + "'");
      tried += "\n  " + file + ": no symbol " + kEntrySymbol;
      dlclose(handle);
    } else {
      tried += "\n  " + file + ": " + dlerror();
    }
  }
  throw std::runtime_error(
      "training needs vbc's LibTorch module " VBC_TORCH_MODULE_NAME
      ", which was not found (set VBC_TORCH_MODULE to its path); tried:" + tried);
}

}  // namespace

const TrainingEntryPoints& training_module() {
  static std::once_flag once;
  static const TrainingEntryPoints* points = nullptr;
  std::call_once(once, [] { points = load(); });  // a throw leaves the flag unset: retried
  return *points;
}

}  // namespace detail

TrainResult train(const Dataset& data, const PolicyConfig& cfg, const fs::path& out_dir, bool resume,
                  const TrainCallback& progress, const DataParallelConfig& parallel) {
  return detail::training_module().train(data, cfg, out_dir, resume, progress, parallel);
}

void export_checkpoint(const fs::path& checkpoint, const fs::path& out_dir) {
  detail::training_module().export_checkpoint(checkpoint, out_dir);
}

}  // namespace vbc::policy
