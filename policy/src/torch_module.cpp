// The exported entry of the training module (training_module.hpp).
#include "torch_backend.hpp"
#include "training_module.hpp"

extern "C" __attribute__((visibility("default"))) const vbc::policy::detail::TrainingEntryPoints*
vbc_policy_torch_entry_points() {
  static const vbc::policy::detail::TrainingEntryPoints entry{
      vbc::policy::detail::kTrainingAbiVersion, &vbc::policy::torch_backend::train,
      &vbc::policy::torch_backend::export_checkpoint};
  return &entry;
}
