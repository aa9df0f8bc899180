#pragma once
/// @file
/// The AprilTag families of the system libapriltag 3.3, by vbc's canonical names.

#include <array>
#include <string>
#include <string_view>

namespace vbc::perception {

/// Every family libapriltag 3.3 provides (36h10 is deprecated upstream and left out).
enum class TagFamily {
  k16h5,
  k25h9,
  k36h11,
  kCircle21h7,
  kCircle49h12,
  kCustom48h12,
  kStandard41h12,
  kStandard52h13,
};

inline constexpr std::array<TagFamily, 8> kAllTagFamilies = {
    TagFamily::k16h5,         TagFamily::k25h9,         TagFamily::k36h11,
    TagFamily::kCircle21h7,   TagFamily::kCircle49h12,  TagFamily::kCustom48h12,
    TagFamily::kStandard41h12, TagFamily::kStandard52h13};

/// Canonical name, e.g. "36h11", "circle21h7", "standard41h12".
std::string_view family_name(TagFamily family);

/// Parses a family name: case-insensitive, optional "tag" prefix ("TAG36H11", "tagCircle21h7").
/// @throws std::invalid_argument naming the value and listing the accepted names.
TagFamily parse_tag_family(std::string_view name);

/// Edge of the black square over the full printed width including the white border
/// (36h11: 8/10). A tag size in vbc is always the black-square edge.
double black_square_fraction(TagFamily family);

/// Number of bits across the full printed tag, white border included (36h11: 10).
int total_width_bits(TagFamily family);

}  // namespace vbc::perception
