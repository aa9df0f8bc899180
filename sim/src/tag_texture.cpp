#include "vbc/sim/tag_texture.hpp"

#include <cstdlib>
#include <memory>
#include <stdexcept>

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>
#include <opencv2/imgproc.hpp>

namespace vbc::sim {

namespace {

struct FamilyFns {
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};

constexpr FamilyFns kFamilies[] = {
    {"tag16h5", tag16h5_create, tag16h5_destroy},
    {"tag25h9", tag25h9_create, tag25h9_destroy},
    {"tag36h10", tag36h10_create, tag36h10_destroy},
    {"tag36h11", tag36h11_create, tag36h11_destroy},
    {"tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
    {"tagCircle49h12", tagCircle49h12_create, tagCircle49h12_destroy},
    {"tagCustom48h12", tagCustom48h12_create, tagCustom48h12_destroy},
    {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
    {"tagStandard52h13", tagStandard52h13_create, tagStandard52h13_destroy},
};

using FamilyPtr = std::unique_ptr<apriltag_family_t, void (*)(apriltag_family_t*)>;

FamilyPtr open_family(const std::string& name) {
  for (const FamilyFns& f : kFamilies) {
    if (name == f.name) return FamilyPtr(f.create(), f.destroy);
  }
  throw std::invalid_argument("TagConfig::family = " + name +
                              ". Violated constraint: a libapriltag family (tag36h11, tag25h9, "
                              "tag16h5, tag36h10, tagStandard41h12, tagStandard52h13, "
                              "tagCircle21h7, tagCircle49h12, tagCustom48h12)");
}

}  // namespace

cv::Mat tag_image(const TagConfig& tag, int cell_px) {
  FamilyPtr fam = open_family(tag.family);
  if (tag.id < 0 || tag.id >= static_cast<int>(fam->ncodes)) {
    throw std::invalid_argument("TagConfig::id = " + std::to_string(tag.id) +
                                ". Violated constraint: 0 <= id < " +
                                std::to_string(fam->ncodes) + " (" + tag.family + ")");
  }
  if (cell_px < 1) throw std::invalid_argument("tag_image: cell_px must be >= 1");
  image_u8_t* im = apriltag_to_image(fam.get(), tag.id);
  cv::Mat grey(im->height, im->width, CV_8UC1);
  for (int r = 0; r < im->height; ++r) {
    for (int c = 0; c < im->width; ++c) grey.at<unsigned char>(r, c) = im->buf[r * im->stride + c];
  }
  // libapriltag 3.3 does not export image_u8_destroy; it is free(buf) + free(im).
  std::free(im->buf);
  std::free(im);
  cv::Mat big, rgb;
  cv::resize(grey, big, cv::Size(), cell_px, cell_px, cv::INTER_NEAREST);
  cv::cvtColor(big, rgb, cv::COLOR_GRAY2RGB);
  return rgb;
}

double tag_image_scale(const std::string& family) {
  FamilyPtr fam = open_family(family);
  return static_cast<double>(fam->total_width) / fam->width_at_border;
}

int tag_family_size(const std::string& family) {
  return static_cast<int>(open_family(family)->ncodes);
}

}  // namespace vbc::sim
