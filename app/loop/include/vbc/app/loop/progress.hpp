#pragma once
/// @file
/// How long work below the CLI (a demonstration video, an imitation, a replay) reports its
/// progress without knowing who draws it: the CLI passes a ProgressFactory that makes its
/// terminal bar; tests and library users pass none and get nothing drawn.

#include <cstddef>
#include <functional>
#include <memory>
#include <string>

namespace vbc::app {

/// One piece of long work's progress.
class ProgressSink {
 public:
  virtual ~ProgressSink() = default;
  /// Advances by `steps`, with an optional status text such as "box_1 lift".
  virtual void advance(std::size_t steps = 1, const std::string& status = "") = 0;
  /// Ends the piece of work.
  virtual void finish() = 0;
};

/// Makes the sink of one piece of work: `label` such as "perceive", `total` steps (0: unknown).
using ProgressFactory =
    std::function<std::unique_ptr<ProgressSink>(const std::string& label, std::size_t total)>;

/// The factory's sink, or one that reports nothing when `factory` is empty.
std::unique_ptr<ProgressSink> start_progress(const ProgressFactory& factory, const std::string& label,
                                             std::size_t total);

}  // namespace vbc::app
