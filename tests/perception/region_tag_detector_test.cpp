#include "vbc/perception/region_tag_detector.hpp"

#include <filesystem>
#include <random>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <visp3/io/vpImageIo.h>

#include "tag_render.hpp"
#include "visp_dataset.hpp"

namespace vbc::perception {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// The reference is the plain full-frame detector: a window must give its corners, to the
// float precision libapriltag computes them in (window and image origins differ).
void expect_same_detections(const std::vector<TagDetection>& got, const std::vector<TagDetection>& expected,
                            const std::string& where) {
  ASSERT_EQ(got.size(), expected.size()) << where;
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_EQ(got[k].id, expected[k].id) << where;
    EXPECT_EQ(got[k].family, expected[k].family) << where;
    EXPECT_EQ(got[k].hamming, expected[k].hamming) << where;
    for (std::size_t c = 0; c < 4; ++c) {
      EXPECT_NEAR(got[k].corners[c].get_u(), expected[k].corners[c].get_u(), 1e-4) << where << " id " << got[k].id;
      EXPECT_NEAR(got[k].corners[c].get_v(), expected[k].corners[c].get_v(), 1e-4) << where << " id " << got[k].id;
    }
  }
}

std::string validate_message(const RegionSearchConfig& c) {
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(RegionSearchConfig, EachViolationNamesFieldValueAndRule) {
  EXPECT_NO_THROW(RegionSearchConfig{}.validate());
  RegionSearchConfig c;
  c.full_search_every = 0;
  EXPECT_EQ(validate_message(c),
            "RegionSearchConfig::full_search_every = 0. Violated constraint: full_search_every >= 1");
  c = {};
  c.margin_px = 8;
  EXPECT_THAT(validate_message(c), HasSubstr("margin_px >= 16"));
  c = {};
  c.max_window_fraction = 0;
  EXPECT_THAT(validate_message(c), HasSubstr("0 < max_window_fraction <= 1"));
  c = {};
  c.keep_lost_calls = -1;
  EXPECT_THAT(validate_message(c), HasSubstr("keep_lost_calls >= 0"));
  EXPECT_THROW(RegionTagDetector({}, c), std::invalid_argument);
}

// --- visp-images-data's AprilTag.pgm: 12 tags of 36h11 on a real photograph ----------------

class RealPhoto : public ::testing::Test {
 protected:
  void SetUp() override {
    const fs::path file = internal::visp_images_dir() / "AprilTag" / "AprilTag.pgm";
    if (!fs::exists(file)) GTEST_SKIP() << "visp-images-data not installed";
    vpImageIo::read(image_, file.string());
  }
  vpImage<unsigned char> image_;
};

TEST_F(RealPhoto, AWindowGivesTheFullFrameCornersInImagePixels) {
  TagDetector detector;
  const std::vector<TagDetection> all = detector.detect(image_);
  ASSERT_EQ(all.size(), 12u);
  const TagDetection& one = all[3];
  double l = 1e9, t = 1e9, r = 0, b = 0;
  for (const vpImagePoint& p : one.corners) {
    l = std::min(l, p.get_u()), r = std::max(r, p.get_u());
    t = std::min(t, p.get_v()), b = std::max(b, p.get_v());
  }
  // A window with 4 tiles of context on each side, on the 4 px grid.
  const double x0 = std::floor((l - 24) / 4) * 4, y0 = std::floor((t - 24) / 4) * 4;
  const std::vector<TagDetection> in = detector.detect(image_, vpRect(x0, y0, r + 24 - x0, b + 24 - y0));
  expect_same_detections(in, {one}, "window around id " + std::to_string(one.id));
  // Nothing in a window too small to hold a tag, or outside the image.
  EXPECT_TRUE(detector.detect(image_, vpRect(x0, y0, 6, 6)).empty());
  EXPECT_TRUE(detector.detect(image_, vpRect(5000, 5000, 100, 100)).empty());
}

TEST_F(RealPhoto, WindowSearchesBetweenFullSearchesFindTheSameTags) {
  TagDetector reference;
  const std::vector<TagDetection> expected = reference.detect(image_);
  RegionSearchConfig search;
  search.full_search_every = 5;
  RegionTagDetector detector({}, search);
  for (int call = 0; call < 7; ++call) {
    const std::vector<TagDetection> got = detector.detect(image_);
    EXPECT_EQ(detector.last_search_was_full(), call % 5 == 0) << "call " << call;
    if (!detector.last_search_was_full()) EXPECT_FALSE(detector.last_windows().empty());
    expect_same_detections(got, expected, "call " + std::to_string(call));
  }
}

// --- rendered sequences: a moving tag, one that appears, one that is hidden -----------------

const vpCameraParameters kCam(600, 600, 320, 240);
constexpr double kSize = 0.04;

vpImage<unsigned char> scene(const std::vector<internal::RenderedTag>& tags) {
  return internal::render_tags(tags, kCam, 640, 480, 128, 20, 2);
}

internal::RenderedTag tag_at(int id, double x, double y) {
  // Facing the camera (ViSP's tag z out of its face), a little tilted.
  return {TagFamily::k36h11, id, kSize,
          vpHomogeneousMatrix(x, y, 0.5, M_PI, 0, 0) * vpHomogeneousMatrix(0, 0, 0, 0.1, -0.15, 0.3)};
}

TEST(RenderedSequence, FollowsAMovingTagWithTheFullFrameCorners) {
  TagDetector reference;
  RegionSearchConfig search;
  search.full_search_every = 100;
  RegionTagDetector detector({}, search);
  int windowed = 0;
  for (int k = 0; k < 8; ++k) {
    // About 7 px a frame, a third of the 50 % margin.
    const vpImage<unsigned char> image = scene({tag_at(3, -0.1 + 0.006 * k, 0.05 - 0.003 * k)});
    const std::vector<TagDetection> got = detector.detect(image);
    windowed += !detector.last_search_was_full();
    expect_same_detections(got, reference.detect(image), "frame " + std::to_string(k));
  }
  EXPECT_EQ(windowed, 7);
}

TEST(RenderedSequence, ATagThatComesIntoViewIsFoundAtTheNextFullSearch) {
  RegionSearchConfig search;
  search.full_search_every = 4;
  RegionTagDetector detector({}, search);
  const vpImage<unsigned char> one = scene({tag_at(1, -0.12, -0.08)});
  const vpImage<unsigned char> two = scene({tag_at(1, -0.12, -0.08), tag_at(2, 0.12, 0.08)});
  ASSERT_EQ(detector.detect(one).size(), 1u);  // call 0: full
  EXPECT_EQ(detector.detect(two).size(), 1u);  // calls 1 to 3: only tag 1's window
  EXPECT_EQ(detector.detect(two).size(), 1u);
  EXPECT_EQ(detector.detect(two).size(), 1u);
  const std::vector<TagDetection> found = detector.detect(two);  // call 4: full
  EXPECT_TRUE(detector.last_search_was_full());
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[1].id, 2);
  detector.detect(two);
  EXPECT_EQ(detector.last_windows().size(), 2u);  // apart: one window each
}

TEST(RenderedSequence, AHiddenTagIsSearchedForKeepLostCallsThenForgotten) {
  RegionSearchConfig search;
  search.full_search_every = 100;
  search.keep_lost_calls = 2;
  RegionTagDetector detector({}, search);
  const vpImage<unsigned char> both = scene({tag_at(1, -0.12, -0.08), tag_at(2, 0.12, 0.08)});
  const vpImage<unsigned char> only_two = scene({tag_at(2, 0.12, 0.08)});
  ASSERT_EQ(detector.detect(both).size(), 2u);
  for (int k = 0; k < 3; ++k) {  // missed once, twice, three times: dropped after the third
    EXPECT_EQ(detector.detect(only_two).size(), 1u);
    EXPECT_EQ(detector.last_windows().size(), 2u) << "call " << k;
  }
  detector.detect(only_two);
  EXPECT_EQ(detector.last_windows().size(), 1u);
  // Nothing left to search: a full search.
  const vpImage<unsigned char> none = scene({});
  detector.detect(none);
  detector.detect(none);
  detector.detect(none);
  detector.detect(none);
  detector.detect(none);
  EXPECT_TRUE(detector.last_search_was_full());
}

// A tag that jumps farther than its window's margin between two frames: windows alone miss it
// until the next periodic full search; with full_search_after_miss the call after the miss
// searches the whole frame and finds it where the full-frame detector does.
TEST(RenderedSequence, ATagThatJumpedOutOfItsWindowIsFoundOneCallLaterAfterAMiss) {
  const vpImage<unsigned char> here = scene({tag_at(1, -0.12, -0.08)});
  const vpImage<unsigned char> there = scene({tag_at(1, 0.10, 0.06)});  // about 300 px away
  for (bool after_miss : {false, true}) {
    RegionSearchConfig search;
    search.full_search_every = 100;
    search.full_search_after_miss = after_miss;
    RegionTagDetector detector({}, search);
    ASSERT_EQ(detector.detect(here).size(), 1u);  // call 0: full
    EXPECT_TRUE(detector.detect(there).empty());  // its window, where it was
    EXPECT_FALSE(detector.last_search_was_full());
    const std::vector<TagDetection> next = detector.detect(there);
    EXPECT_EQ(detector.last_search_was_full(), after_miss);
    if (after_miss) {
      expect_same_detections(next, TagDetector().detect(there), "after the miss");
      detector.detect(there);
      EXPECT_FALSE(detector.last_search_was_full()) << "found again: back to its window";
    } else {
      EXPECT_TRUE(next.empty());
    }
  }
}

TEST(RenderedSequence, WindowsCoveringMostOfTheFrameFallBackToAFullSearch) {
  RegionSearchConfig search;
  search.full_search_every = 100;
  search.max_window_fraction = 0.02;  // a 48 px tag with its margins covers about 3 %
  RegionTagDetector detector({}, search);
  const vpImage<unsigned char> image = scene({tag_at(1, 0.0, 0.0)});
  detector.detect(image);
  detector.detect(image);
  EXPECT_TRUE(detector.last_search_was_full());
  search.max_window_fraction = 0.6;
  RegionTagDetector roomy({}, search);
  roomy.detect(image);
  roomy.detect(image);
  EXPECT_FALSE(roomy.last_search_was_full());
}

TEST(RenderedSequence, NextWindowsForetellEachSearchAndOnlyTheirPixelsMatter) {
  // A reader may provide only the foretold windows of a frame (the closed loop renders only
  // those): detections on a frame blank outside them equal those on the whole frame.
  RegionSearchConfig search;
  search.full_search_every = 4;
  search.keep_lost_calls = 1;
  RegionTagDetector detector({}, search), on_blanked({}, search);
  std::vector<vpImage<unsigned char>> frames;
  for (int k = 0; k < 10; ++k) {
    std::vector<internal::RenderedTag> tags = {tag_at(1, -0.12 + 0.005 * k, -0.08)};
    if (k >= 2) tags.push_back(tag_at(2, 0.12, 0.08 - 0.004 * k));
    if (k == 5 || k == 6) tags.erase(tags.begin());  // tag 1 hidden for two frames
    frames.push_back(scene(tags));
  }
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const vpImage<unsigned char>& image = frames[k];
    const auto planned = detector.next_windows(image.getWidth(), image.getHeight());
    EXPECT_EQ(planned.has_value(), on_blanked.next_windows(image.getWidth(), image.getHeight()).has_value());
    vpImage<unsigned char> blanked(image.getHeight(), image.getWidth(), 0);
    if (planned) {
      for (const vpRect& w : *planned) {
        for (unsigned i = unsigned(w.getTop()); i < unsigned(w.getBottom()); ++i) {
          for (unsigned j = unsigned(w.getLeft()); j < unsigned(w.getRight()); ++j) blanked[i][j] = image[i][j];
        }
      }
    } else {
      blanked = image;
    }
    const std::vector<TagDetection> got = detector.detect(image);
    EXPECT_EQ(detector.last_search_was_full(), !planned) << "frame " << k;
    if (planned) {
      ASSERT_EQ(detector.last_windows().size(), planned->size()) << "frame " << k;
      for (std::size_t w = 0; w < planned->size(); ++w) {
        EXPECT_EQ(detector.last_windows()[w], (*planned)[w]) << "frame " << k;
      }
    }
    expect_same_detections(on_blanked.detect(blanked), got, "frame " + std::to_string(k));
  }
  // Another size: a full search.
  EXPECT_FALSE(detector.next_windows(320, 240).has_value());
}

TEST(RenderedSequence, AnotherImageSizeStartsAgainWithAFullSearch) {
  RegionTagDetector detector;
  const vpImage<unsigned char> image = scene({tag_at(1, 0.0, 0.0)});
  detector.detect(image);
  detector.detect(image);
  EXPECT_FALSE(detector.last_search_was_full());
  const vpImage<unsigned char> small = internal::render_tags({tag_at(1, 0.0, 0.0)}, kCam, 320, 240, 128, 20, 2);
  detector.detect(small);
  EXPECT_TRUE(detector.last_search_was_full());
}

}  // namespace
}  // namespace vbc::perception
