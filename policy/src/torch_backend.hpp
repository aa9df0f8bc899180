#pragma once
// The LibTorch side of trainer.hpp, compiled into the training module
// (libvbc_policy_torch.so) only. vbc::policy::train and export_checkpoint load the module and
// call these through its entry points (training_module.hpp).

#include "vbc/policy/trainer.hpp"

namespace vbc::policy::torch_backend {

TrainResult train(const Dataset& data, const PolicyConfig& cfg, const std::filesystem::path& out_dir,
                  bool resume, const TrainCallback& progress, const DataParallelConfig& parallel);
void export_checkpoint(const std::filesystem::path& checkpoint, const std::filesystem::path& out_dir);

}  // namespace vbc::policy::torch_backend
