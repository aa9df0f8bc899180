#pragma once
// The tag detector settings of the closed-loop policies (expert and learned).

#include "vbc/perception/tag_detector.hpp"

namespace vbc::app {

/// libapriltag's defaults but for its contrast floor, raised from 5 to 20 grey levels: the
/// rendered cameras add pixel noise (sigma 2 by default), which passes 5 in every flat region
/// and made the speckle it leaves 85 % of the wrist camera's detection cost. A tag's own
/// contrast is ten times the floor, so the same tags are found at the same corners.
inline perception::TagDetectorConfig loop_detector_config() {
  perception::TagDetectorConfig config;
  config.min_white_black_diff = 20;
  return config;
}

}  // namespace vbc::app
