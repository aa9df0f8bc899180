#pragma once
/// @file
/// Logging set-up of the executable: libraries only log, `app` chooses the level and sink.

#include <string>

namespace vbc::app {

/// Sends spdlog's default logger to stderr at `level` (trace ... off).
/// @throws std::invalid_argument for an unknown level.
void configure_logging(const std::string& level);

}  // namespace vbc::app
