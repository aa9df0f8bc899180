#pragma once
// Helpers shared by `vbc train`, `vbc eval` and `vbc export`.

#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "vbc/app/cli/commands.hpp"
#include "vbc/policy/dataset.hpp"

namespace vbc::app {

/// Registers `vbc train`, `vbc eval` and `vbc export` (cmd_train.cpp, cmd_eval.cpp,
/// cmd_export.cpp).
void add_train_command(CLI::App& root, CommandBody& body);
void add_eval_command(CLI::App& root, CommandBody& body);
void add_export_command(CLI::App& root, CommandBody& body);

/// The --format option shared by train and eval ("episodes", "imagefolder", "cifar10", "idx").
CLI::Option* add_format_option(CLI::App& cmd, std::string& format);

/// The format named by `format`, or detected from the folder's content when empty:
/// dataset.json -> episodes, CIFAR-10 batch files -> cifar10, *idx3-ubyte* files -> idx,
/// otherwise imagefolder.
policy::DataFormat resolve_data_format(const std::filesystem::path& root, const std::string& format);

}  // namespace vbc::app
