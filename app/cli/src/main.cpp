// vbc: visual behaviour cloning for robot pick-and-place. Thin entry point: parse the command
// line, run the chosen subcommand, turn any error into one line on stderr and an exit code.

#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "vbc/app/cli/commands.hpp"
#include "vbc/app/cli/logging.hpp"
#include "vbc/common/math_threads.hpp"

int main(int argc, char** argv) {
  using namespace vbc::app;
  // Episodes run in parallel processes, not in the small matrix operations of one episode.
  vbc::common::use_one_math_thread();
  CLI::App root{"vbc: teaches a robot arm pick-and-place by visual behaviour cloning"};
  root.footer(
      "Exit codes: 0 success, 1 bad input or failed run, 2 bad command line, "
      "3 task not achieved.\nRun 'vbc SUBCOMMAND --help' for the options of each subcommand.");
  root.require_subcommand(1);
  std::string log_level = "info";
  root.add_option("--log-level", log_level, "trace, debug, info, warn, error or off")
      ->capture_default_str();

  CommandBody body;
  add_board_command(root, body);
  add_calibrate_command(root, body);
  add_collect_command(root, body);
  add_dataset_command(root, body);
  add_detect_command(root, body);
  add_policy_commands(root, body);
  add_run_command(root, body);
  add_sim_command(root, body);

  try {
    root.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return root.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return root.exit(e);
  } catch (const CLI::ParseError& e) {
    root.exit(e);
    return kExitUsage;
  }

  try {
    configure_logging(log_level);
    return body ? body() : kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "vbc: error: " << e.what() << '\n';
    return kExitFailure;
  }
}
