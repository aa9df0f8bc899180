#pragma once
// Private to vbc_perception: libapriltag's create/destroy pair of each TagFamily.

#include <apriltag/apriltag.h>

#include "vbc/perception/tag_family.hpp"

namespace vbc::perception::internal {

struct AprilTagFamilyFunctions {
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};

/// The libapriltag constructor and destructor of `family`.
AprilTagFamilyFunctions apriltag_family_functions(TagFamily family);

}  // namespace vbc::perception::internal
