#pragma once
/// @file
/// AprilTag textures generated from libapriltag's own families (the code tables the detector
/// uses), so a rendered tag is exactly what a printed one would be.

#include <string>

#include <opencv2/core/mat.hpp>

#include "vbc/sim/sim_config.hpp"

namespace vbc::sim {

/// The printed tag `tag` as an RGB image (CV_8UC3), including libapriltag's white border,
/// `cell_px` pixels per bit cell. Row 0 is the top of the printed tag.
/// @throws std::invalid_argument for an unknown family or an id outside the family.
cv::Mat tag_image(const TagConfig& tag, int cell_px = 16);

/// Edge of the whole tag image (white border included) divided by the edge of the black
/// square that TagConfig::size measures: total_width / width_at_border (10/8 for 36h11).
/// @throws std::invalid_argument for an unknown family.
double tag_image_scale(const std::string& family);

/// Number of ids in a family. @throws std::invalid_argument for an unknown family.
int tag_family_size(const std::string& family);

}  // namespace vbc::sim
