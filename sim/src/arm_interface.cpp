#include "vbc/sim/arm_interface.hpp"

namespace vbc::sim {

// Out of line so the vtable has one home.
ArmInterface::~ArmInterface() = default;

}  // namespace vbc::sim
