#include "vbc/app/cli/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace vbc::app {

ProgressBar::ProgressBar(std::string label, std::size_t total)
    : label_(std::move(label)),
      total_(total),
      interactive_(isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::advance(std::size_t steps, const std::string& status) {
  done_ += steps;
  status_ = status;
  draw(false);
}

void ProgressBar::finish() {
  if (finished_) return;
  finished_ = true;
  draw(true);
  if (interactive_) std::fputc('\n', stderr);
}

void ProgressBar::draw(bool force) {
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (interactive_) {
    if (!force && now - last_draw_ < std::chrono::milliseconds(100)) return;
  } else {
    if (force && drawn_done_ == done_) return;  // the final line is already out
    const std::size_t decile = total_ ? done_ * 10 / total_ : 0;
    if (!force && decile == last_decile_) return;
    last_decile_ = decile;
  }
  last_draw_ = now;
  drawn_done_ = done_;
  constexpr int kWidth = 30;
  std::string bar;
  if (total_ > 0) {
    const auto filled = static_cast<int>(kWidth * done_ / total_);
    bar = "[" + std::string(filled, '#') + std::string(kWidth - filled, '.') + "] ";
  }
  const double rate = elapsed > 0 ? done_ / elapsed : 0.0;
  const std::string count =
      std::to_string(done_) + (total_ ? "/" + std::to_string(total_) : std::string());
  std::fprintf(stderr, "%s%s %s%s  %.1f/s  %.1fs  %s%s", interactive_ ? "\r" : "",
               label_.c_str(), bar.c_str(), count.c_str(), rate, elapsed, status_.c_str(),
               interactive_ ? "\033[K" : "\n");
  std::fflush(stderr);
}

ProgressFactory terminal_progress() {
  return [](const std::string& label, std::size_t total) -> std::unique_ptr<ProgressSink> {
    return std::make_unique<ProgressBar>(label, total);
  };
}

}  // namespace vbc::app
