#pragma once
// The entry points of the training module, libvbc_policy_torch.so: the part of the policy
// component that needs LibTorch. LibTorch takes about 0.4 s to load, so vbc does not link it;
// train() and export_checkpoint() load the module on first use (training_module.cpp).

#include <filesystem>

#include "vbc/policy/trainer.hpp"

namespace vbc::policy::detail {

struct TrainingEntryPoints {
  /// Bumped whenever a signature below changes: a module of another version is refused.
  int abi_version;
  TrainResult (*train)(const Dataset&, const PolicyConfig&, const std::filesystem::path&, bool,
                       const TrainCallback&, const DataParallelConfig&);
  void (*export_checkpoint)(const std::filesystem::path&, const std::filesystem::path&);
};
inline constexpr int kTrainingAbiVersion = 3;

/// The module's entry points: those of a module the process already links (tests, benchmarks,
/// programs that link vbc::policy_torch), else the module loaded from, in order,
/// $VBC_TORCH_MODULE, `<dir of the executable>/<relative path of the install layout>`, and the
/// library search path. @throws std::runtime_error naming every place tried.
const TrainingEntryPoints& training_module();

}  // namespace vbc::policy::detail

/// The symbol the loader looks up (C linkage: no mangling to agree on).
extern "C" const vbc::policy::detail::TrainingEntryPoints* vbc_policy_torch_entry_points();
