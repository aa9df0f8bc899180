#pragma once
// What a policy that renders on demand asks for before a tag search: the windows the search
// will read, or the whole image when it searches the full frame.

#include <cstddef>
#include <vector>

#include "vbc/app/loop/episode_runner.hpp"
#include "vbc/app/loop/frame_hold.hpp"
#include "vbc/perception/region_tag_detector.hpp"

namespace vbc::app {

/// Makes real the pixels of camera `camera`'s image that the next detect() of `detector`
/// reads (Observation::need); nothing to do where the image is whole.
void need_search_windows(const Observation& obs, std::size_t camera,
                         const perception::RegionTagDetector& detector);

/// Camera `camera`'s tags this tick: its image searched by `detector` (the windows it reads
/// made real first, timed as the profile's stage `stage`), or,
/// for a lost frame, the ones `hold` keeps. @returns whether `tags` holds a frame's detections.
bool detect_tags(const Observation& obs, std::size_t camera, perception::RegionTagDetector& detector,
                 FrameHold& hold, const char* stage, std::vector<perception::TagDetection>* tags);

}  // namespace vbc::app
