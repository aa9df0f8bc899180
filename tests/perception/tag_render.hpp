#pragma once
// Test helper: renders AprilTags of libapriltag's own bitmaps at known poses with ViSP's
// vpImageSimulator, so detections can be checked against exact projections.

#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <vector>

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagStandard41h12.h>
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/robot/vpImageSimulator.h>

#include "vbc/perception/tag_family.hpp"

namespace vbc::perception::internal {

/// The printed tag (white border included) as a texture of `px_per_bit` pixels per bit.
inline vpImage<unsigned char> tag_texture(TagFamily family, int id, int px_per_bit) {
  apriltag_family_t* (*create)() = nullptr;
  void (*destroy)(apriltag_family_t*) = nullptr;
  switch (family) {
    case TagFamily::k16h5: create = tag16h5_create; destroy = tag16h5_destroy; break;
    case TagFamily::k25h9: create = tag25h9_create; destroy = tag25h9_destroy; break;
    case TagFamily::k36h11: create = tag36h11_create; destroy = tag36h11_destroy; break;
    case TagFamily::kCircle21h7: create = tagCircle21h7_create; destroy = tagCircle21h7_destroy; break;
    case TagFamily::kStandard41h12:
      create = tagStandard41h12_create;
      destroy = tagStandard41h12_destroy;
      break;
    default: throw std::invalid_argument("tag_texture: family not available in the test helper");
  }
  apriltag_family_t* fam = create();
  image_u8_t* im = apriltag_to_image(fam, id);
  destroy(fam);
  vpImage<unsigned char> tex(static_cast<unsigned>(im->height * px_per_bit),
                             static_cast<unsigned>(im->width * px_per_bit));
  for (unsigned i = 0; i < tex.getHeight(); ++i) {
    for (unsigned j = 0; j < tex.getWidth(); ++j) {
      tex[i][j] = im->buf[(i / px_per_bit) * static_cast<unsigned>(im->stride) + j / px_per_bit];
    }
  }
  // image_u8_destroy is not exported by Debian's libapriltag (notes/visp.md section 1).
  std::free(im->buf);
  std::free(im);
  return tex;
}

/// One tag placed in the scene.
struct RenderedTag {
  TagFamily family = TagFamily::k36h11;
  int id = 0;
  double tag_size_m = 0.05;  // black-square edge
  vpHomogeneousMatrix c_M_t;  // ViSP's default tag frame
};

/// Renders `tags` (z-buffered) over a uniform grey background. Each pixel averages
/// `supersample` x `supersample` samples, so edges are anti-aliased like a real camera's
/// (a single bilinear sample per pixel leaves staircase edges and ~0.5 px corner noise).
inline vpImage<unsigned char> render_tags(const std::vector<RenderedTag>& tags,
                                          const vpCameraParameters& cam, unsigned width = 640,
                                          unsigned height = 480, unsigned char background = 128,
                                          int px_per_bit = 60, unsigned supersample = 4) {
  const unsigned n = supersample;
  // Pixel k of the output covers fine pixels n*k ... n*k+n-1, whose centre is n*k + (n-1)/2.
  const double offset = 0.5 * (n - 1);
  const vpCameraParameters fine_cam(cam.get_px() * n, cam.get_py() * n, cam.get_u0() * n + offset,
                                    cam.get_v0() * n + offset);
  vpImage<unsigned char> fine(height * n, width * n, background);
  // One shared z-buffer when several tags may overlap: nearer tags hide farther ones. (The
  // static list overload of vpImageSimulator::getImage paints each plane's whole bounding box,
  // so it is not used.)
  vpMatrix z_buffer;
  if (tags.size() > 1) z_buffer.resize(height * n, width * n, false), z_buffer = -1.0;
  // vpImageSimulator's frame: x right, y down the texture, z into it = ViSP tag frame * Rx(pi).
  const vpHomogeneousMatrix t_M_sim(0, 0, 0, M_PI, 0, 0);
  for (const auto& tag : tags) {
    const auto tex = tag_texture(tag.family, tag.id, px_per_bit);
    // vpImageSimulator maps the centres of the first and last texels onto the plane's edges
    // (j = u * (width - 1)), so the plane spans the texel centres, half a texel inside the
    // printed edge: otherwise the rendered tag would be (W / (W - 1)) too large.
    const double texels = tex.getWidth();
    const double half =
        0.5 * tag.tag_size_m / black_square_fraction(tag.family) * (texels - 1.0) / texels;
    std::vector<vpPoint> X = {vpPoint(-half, -half, 0), vpPoint(half, -half, 0),
                              vpPoint(half, half, 0), vpPoint(-half, half, 0)};
    vpImageSimulator sim;
    sim.setInterpolationType(vpImageSimulator::BILINEAR_INTERPOLATION);
    sim.init(tex, X);
    sim.setCameraPosition(tag.c_M_t * t_M_sim);
    if (tags.size() > 1) {
      sim.getImage(fine, fine_cam, z_buffer);
    } else {
      sim.getImage(fine, fine_cam);
    }
  }
  vpImage<unsigned char> image(height, width);
  for (unsigned i = 0; i < height; ++i) {
    for (unsigned j = 0; j < width; ++j) {
      unsigned sum = 0;
      for (unsigned a = 0; a < n; ++a) {
        for (unsigned b = 0; b < n; ++b) sum += fine[i * n + a][j * n + b];
      }
      image[i][j] = static_cast<unsigned char>((sum + n * n / 2) / (n * n));
    }
  }
  return image;
}

}  // namespace vbc::perception::internal
