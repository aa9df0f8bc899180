#pragma once
// What a policy that renders on demand asks for before a tag search: the windows the search
// will read, or the whole image when it searches the full frame.

#include <cstddef>

#include "vbc/app/loop/episode_runner.hpp"
#include "vbc/perception/region_tag_detector.hpp"

namespace vbc::app {

/// Makes real the pixels of camera `camera`'s image that the next detect() of `detector`
/// reads (Observation::need); nothing to do where the image is whole.
void need_search_windows(const Observation& obs, std::size_t camera,
                         const perception::RegionTagDetector& detector);

}  // namespace vbc::app
