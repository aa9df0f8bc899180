#pragma once
/// @file
/// A progress bar for long work, on stderr: redrawn in place on a terminal, one line per
/// tenth of the work otherwise (CI logs stay short).

#include <chrono>
#include <cstddef>
#include <string>

#include "vbc/app/loop/progress.hpp"

namespace vbc::app {

class ProgressBar final : public ProgressSink {
 public:
  /// @param[in] label  shown before the bar, e.g. "detect"
  /// @param[in] total  number of steps; 0 when unknown (then only counts are shown)
  ProgressBar(std::string label, std::size_t total);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// Advances by `steps`, with an optional status text such as "loss 0.31 acc 0.92".
  void advance(std::size_t steps = 1, const std::string& status = "") override;
  /// Ends the bar (also done by the destructor).
  void finish() override;

 private:
  void draw(bool force);

  std::string label_;
  std::size_t total_;
  std::size_t done_ = 0;
  std::string status_;
  bool interactive_;
  bool finished_ = false;
  std::size_t last_decile_ = 0;
  std::size_t drawn_done_ = static_cast<std::size_t>(-1);  // done_ at the last line drawn
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

/// Progress drawn as ProgressBars on stderr, for the layers below the CLI.
ProgressFactory terminal_progress();

}  // namespace vbc::app
