#include "vbc/app/loop/progress.hpp"

namespace vbc::app {
namespace {

class SilentProgress final : public ProgressSink {
 public:
  void advance(std::size_t, const std::string&) override {}
  void finish() override {}
};

}  // namespace

std::unique_ptr<ProgressSink> start_progress(const ProgressFactory& factory, const std::string& label,
                                             std::size_t total) {
  if (factory) {
    if (auto sink = factory(label, total)) return sink;
  }
  return std::make_unique<SilentProgress>();
}

}  // namespace vbc::app
