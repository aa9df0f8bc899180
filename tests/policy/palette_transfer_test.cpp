// Colour invariance: a model trained on shapes in some hues classifies shapes in hues it never
// saw (the held-out bands of assets/scenarios/family_train.yaml), so its class comes from the
// shape.
#include <gtest/gtest.h>

#include <cstdio>

#include "shapes.hpp"
#include "vbc/policy/evaluation.hpp"
#include "vbc/policy/policy_model.hpp"
#include "vbc/policy/trainer.hpp"

namespace vbc::policy {
namespace {

TEST(PaletteTransfer, ShapesInUnseenHuesAreClassifiedByShape) {
  testing::TempDir dir("palette_transfer");
  const std::vector<testing::HueBand> training = {{0, 90}, {150, 270}, {330, 360}};
  const std::vector<testing::HueBand> held_out = {{100, 140}, {280, 320}};
  testing::write_shape_folder_in_hues(dir.path / "train", 100, 32, 11, training);
  testing::write_shape_folder_in_hues(dir.path / "test", 50, 32, 12, held_out);
  PolicyConfig cfg = testing::small_fast_config();
  cfg.augment.hue_deg = 0;  // no hue augmentation: the held-out hues stay unseen
  train(read_image_folder(dir.path / "train"), cfg, dir.path / "model", false);
  PolicyModel model = PolicyModel::load(dir.path / "model");
  const auto reports = evaluate(model, read_image_folder(dir.path / "test"), 1);
  ASSERT_EQ(reports.size(), 1U);
  EXPECT_EQ(reports[0].samples, 150U);
  std::printf("accuracy on unseen hues %.4f\n", reports[0].accuracy);
  EXPECT_GE(reports[0].accuracy, 0.9);
}

}  // namespace
}  // namespace vbc::policy
