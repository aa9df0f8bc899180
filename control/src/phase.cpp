#include "vbc/control/phase.hpp"

namespace vbc::control {

std::string_view phase_name(Phase phase) { return kPhaseNames[static_cast<std::size_t>(phase)]; }

std::optional<Phase> find_phase(std::string_view name) {
  for (std::size_t i = 0; i < kPhaseCount; ++i) {
    if (kPhaseNames[i] == name) return static_cast<Phase>(i);
  }
  return std::nullopt;
}

std::optional<Phase> next_phase(Phase phase) {
  const auto i = static_cast<std::size_t>(phase) + 1;
  if (i >= kPhaseCount) return std::nullopt;
  return static_cast<Phase>(i);
}

}  // namespace vbc::control
