// End to end: tags rendered by sim are detected by perception (libapriltag + ViSP pose) at the
// pose the world placed them. sim does not link perception; this test links both.

#include <cmath>

#include <gtest/gtest.h>

#include "../support/look_at.hpp"
#include <opencv2/imgproc.hpp>
#include <visp3/core/vpImageConvert.h>
#include <visp3/core/vpThetaUVector.h>

#include "vbc/perception/tag_detector.hpp"
#include "vbc/perception/tag_pose.hpp"
#include "vbc/sim/renderer.hpp"
#include "vbc/sim/world.hpp"

namespace vbc::sim {
namespace {

using test::look_at;

SimConfig scene() {
  SimConfig c;
  c.arm.urdf_path = std::string(VBC_ASSETS_DIR) + "/arm/vbc_arm.urdf";
  c.table.w_M_r = vpHomogeneousMatrix(0.5, 0.22, 0, 0, 0, 0.4);
  ObjectConfig box;
  box.name = "box";
  box.size = {0.05, 0.05, 0.04};
  box.tag = {"tag36h11", 3, 0.035};
  box.w_M_o = rest_pose(box, 0.45, -0.1, 0.7);
  ObjectConfig can = box;
  can.name = "can";
  can.class_name = "cylinder";
  can.shape = ObjectShape::kCylinder;
  can.size = {0.06, 0, 0.07};
  can.tag = {"tag36h11", 4, 0.035};
  can.w_M_o = rest_pose(can, 0.35, 0.15, -0.5);
  c.objects = {box, can};
  BinConfig bin;
  bin.classes = {"box", "cylinder"};
  bin.w_M_k = vpHomogeneousMatrix(0.35, -0.32, 0, 0, 0, 0.2);
  bin.tag = {"tag36h11", 7, 0.04};
  c.bins = {bin};
  return c;
}

TEST(RenderedTag, IsDetectedAtThePoseItWasRenderedAt) {
  std::unique_ptr<Renderer> renderer;
  try {
    renderer = std::make_unique<Renderer>();
  } catch (const std::runtime_error& e) {
    GTEST_SKIP() << e.what();
  }
  World world(scene());
  CameraView view;
  view.cam.initPersProjWithoutDistortion(560, 560, 320, 240);
  view.w_M_c = look_at({0.8, -0.05, 0.6}, {0.35, -0.05, 0.0});
  const cv::Mat bgr = renderer->render(world.visuals(), view);
  cv::Mat grey;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  vpImage<unsigned char> I;
  vpImageConvert::convert(grey, I);

  perception::TagDetector detector;
  const auto detections = detector.detect(I);
  int matched = 0;
  for (const TagPlacement& t : world.tags()) {
    const vpHomogeneousMatrix c_M_t_true = view.w_M_c.inverse() * t.w_M_t;
    for (const auto& d : detections) {
      if (d.id != t.tag.id) continue;
      ++matched;
      const perception::TagPose pose = perception::estimate_tag_pose(d.corners, view.cam, t.tag.size);
      const vpHomogeneousMatrix err = c_M_t_true.inverse() * pose.c_M_t;
      EXPECT_LT(err.getTranslationVector().frobeniusNorm(), 3e-3) << "tag " << t.tag.id;
      EXPECT_LT(vpThetaUVector(err.getRotationMatrix()).getTheta(), 2.0 * M_PI / 180)
          << "tag " << t.tag.id;
      EXPECT_LT(pose.reprojection_rms_px, 0.5) << "tag " << t.tag.id;
    }
  }
  // Reference tag, two object tags and the bin tag are all in view and found.
  EXPECT_EQ(matched, 4);
  EXPECT_EQ(detections.size(), 4u);
}

}  // namespace
}  // namespace vbc::sim
