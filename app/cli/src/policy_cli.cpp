#include "policy_cli.hpp"

#include <stdexcept>

namespace vbc::app {

namespace fs = std::filesystem;

void add_policy_commands(CLI::App& root, CommandBody& body) {
  add_train_command(root, body);
  add_eval_command(root, body);
  add_export_command(root, body);
}

CLI::Option* add_format_option(CLI::App& cmd, std::string& format) {
  return cmd.add_option("--format", format, "episodes, imagefolder, cifar10 or idx (MNIST's format) (default: detected)")
      ->check(CLI::IsMember({"episodes", "imagefolder", "cifar10", "idx"}));
}

policy::DataFormat resolve_data_format(const fs::path& root, const std::string& format) {
  if (!format.empty()) return policy::parse_data_format(format);
  if (!fs::is_directory(root)) throw std::runtime_error("data folder '" + root.string() + "' does not exist");
  if (fs::exists(root / "dataset.json")) return policy::DataFormat::kEpisodes;
  if (fs::exists(root / "data_batch_1.bin") || fs::exists(root / "test_batch.bin")) {
    return policy::DataFormat::kCifar10;
  }
  for (const auto& e : fs::directory_iterator(root)) {
    const std::string name = e.path().filename().string();
    if (name.find("idx3-ubyte") != std::string::npos) return policy::DataFormat::kIdx;
  }
  return policy::DataFormat::kImageFolder;
}

}  // namespace vbc::app
