#pragma once
// Private to vbc_perception: sub-pixel relocation of a tag's outer edges.

#include <array>

#include <visp3/core/vpImage.h>
#include <visp3/core/vpImagePoint.h>

namespace vbc::perception::internal {

/// Relocates the four edges of a detected tag from bilinear intensity profiles across each edge
/// and intersects the fitted lines. libapriltag's refine_edges reads whole pixels along each
/// normal, which leaves 0.1 to 0.3 px of corner error; the area under a normalised profile
/// locates a blurred step to a few hundredths of a pixel.
///
/// @param[in]     image       the image the tag was detected in
/// @param[in,out] corners     ViSP pixel convention, TagDetection order; replaced on success
/// @param[in]     black_bits  edge of the black square in bits (36h11: 8)
/// @return false (corners untouched) when the tag is too small (bits under 3 px), an edge is
///         low-contrast, clipped by the image border, or a corner would move more than 1 px.
bool refine_tag_corners(const vpImage<unsigned char>& image, std::array<vpImagePoint, 4>& corners,
                        int black_bits);

}  // namespace vbc::perception::internal
