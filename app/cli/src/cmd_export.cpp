// vbc export: model.onnx + model.json from a LibTorch training checkpoint.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "policy_cli.hpp"
#include "vbc/app/cli/commands.hpp"
#include "vbc/policy/policy_model.hpp"
#include "vbc/policy/trainer.hpp"

namespace vbc::app {

namespace {

struct ExportOptions {
  std::string checkpoint, out;
};

int run_export(const ExportOptions& o) {
  std::filesystem::path ckpt = o.checkpoint;
  if (std::filesystem::is_directory(ckpt)) ckpt /= "checkpoint.pt";
  policy::export_checkpoint(ckpt, o.out);
  // Prove the deployment path reads what was written.
  const policy::PolicyModel model = policy::PolicyModel::load(o.out);
  std::printf("exported %s (%s, input %d) to %s\n", ckpt.string().c_str(),
              policy::arch_name(model.info().arch).c_str(), model.info().input_size, o.out.c_str());
  return kExitOk;
}

}  // namespace

void add_export_command(CLI::App& root, CommandBody& body) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* cmd = root.add_subcommand("export", "Export a training checkpoint to ONNX (model.onnx + model.json)");
  cmd->add_option("--checkpoint", o->checkpoint, "checkpoint.pt, or a model directory holding one")->required();
  cmd->add_option("--out", o->out, "directory to write model.onnx and model.json into")->required();
  cmd->callback([o, &body] { body = [o] { return run_export(*o); }; });
}

}  // namespace vbc::app
