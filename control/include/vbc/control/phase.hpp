#pragma once
/// @file
/// The phases of a pick-and-place, in execution order. They are both the states of
/// PickPlaceSkill and the action classes the behaviour-cloning policy learns: this is the
/// only place they are defined.

#include <array>
#include <optional>
#include <string_view>

namespace vbc::control {

/// One phase of a pick-and-place, in execution order.
enum class Phase {
  kApproach,   ///< move toward the target object until its tag is well in view
  kPreGrasp,   ///< servo to a pose above the object's tag
  kDescend,    ///< move down onto the object, gripper open
  kGrasp,      ///< close the gripper on the object
  kLift,       ///< raise the object clear of the table
  kTransport,  ///< servo on the bin's tag to a pose above the bin
  kPlace,      ///< lower the object into the bin
  kRelease,    ///< open the gripper
  kRetreat,    ///< move clear of the bin
};

inline constexpr std::size_t kPhaseCount = 9;

/// The labels, indexed by the enum's value: the action class names of the policy.
inline constexpr std::array<std::string_view, kPhaseCount> kPhaseNames = {
    "approach", "pre_grasp", "descend", "grasp", "lift",
    "transport", "place", "release", "retreat"};

/// The label of a phase, e.g. "pre_grasp".
std::string_view phase_name(Phase phase);

/// The phase with a given label, or nullopt for an unknown label.
std::optional<Phase> find_phase(std::string_view name);

/// The phase that follows `phase`, or nullopt after kRetreat.
std::optional<Phase> next_phase(Phase phase);

}  // namespace vbc::control
