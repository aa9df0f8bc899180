#pragma once
/// @file
/// The subcommands of `vbc`. Each lives in its own src/cmd_<name>.cpp and registers its
/// options on the root CLI11 app; main.cpp only parses and dispatches.

#include <functional>

#include <CLI/CLI.hpp>

namespace vbc::app {

/// The body of the subcommand the user chose; returns the process exit code.
using CommandBody = std::function<int()>;

/// Process exit codes, documented in `vbc --help` and the README.
enum ExitCode : int {
  kExitOk = 0,           ///< success
  kExitFailure = 1,      ///< bad input or a failed run; one line on stderr says why
  kExitUsage = 2,        ///< bad command line
  kExitTaskFailed = 3,   ///< ran to the end, but the task (episode, imitation) did not succeed
};

// Each registers one subcommand on `root`; when the user selects it, `body` is set.
void add_board_command(CLI::App& root, CommandBody& body);
void add_calibrate_command(CLI::App& root, CommandBody& body);
void add_collect_command(CLI::App& root, CommandBody& body);
void add_dataset_command(CLI::App& root, CommandBody& body);  // info, export, import
void add_detect_command(CLI::App& root, CommandBody& body);
void add_policy_commands(CLI::App& root, CommandBody& body);  // train, eval, export
void add_run_command(CLI::App& root, CommandBody& body);
void add_sim_command(CLI::App& root, CommandBody& body);

}  // namespace vbc::app
