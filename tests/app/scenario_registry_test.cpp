// The registry and camera a scenario implies, and the registry file round trip.

#include "vbc/app/io/scenario_registry.hpp"

#include <unistd.h>

#include <filesystem>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "vbc/app/io/registry_file.hpp"
#include "vbc/perception/tag_family.hpp"

namespace vbc::app {
namespace {

namespace fs = std::filesystem;

const std::string kSort3 = std::string(VBC_ASSETS_DIR) + "/scenarios/sort3.yaml";

TEST(ScenarioRegistry, Sort3TagsAndMounts) {
  const Scenario s = load_scenario(kSort3);
  const perception::SceneRegistry r = registry_from_scenario(s.sim);
  ASSERT_TRUE(r.world_tag);
  EXPECT_EQ(r.world_tag->id, 100);
  EXPECT_DOUBLE_EQ(r.world_tag->size_m, 0.06);
  // The reference tag lies at (0.62, -0.32) on the table: the world origin is there in -x, +y.
  EXPECT_NEAR(r.world_tag->t_M_o[0][3], -0.62, 1e-12);
  EXPECT_NEAR(r.world_tag->t_M_o[1][3], 0.32, 1e-12);
  ASSERT_EQ(r.items.size(), 5u);
  EXPECT_EQ(r.items[0].name, "red_box");
  EXPECT_EQ(r.items[0].class_name, "box");
  EXPECT_EQ(r.items[0].tags.at(0).id, 1);
  // The box is 4 cm tall: its centre is 2 cm (plus the 0.5 mm tag lift) below its tag.
  EXPECT_NEAR(r.items[0].tags[0].t_M_o[2][3], -0.0205, 1e-12);
  EXPECT_EQ(r.items[3].kind, perception::SceneItemKind::kBin);
  EXPECT_EQ(r.items[3].class_name, "box,cylinder");
  // The bin's tag lies beyond its +x wall: half the inside, two walls, the 25 mm gap, half the
  // printed tag.
  EXPECT_NEAR(r.items[3].tags[0].t_M_o[0][3], -(0.08 + 0.016 + 0.025 + 0.025), 1e-12);
  const CameraFile c = scene_camera_file(s);
  EXPECT_EQ(c.width, 640u);
  EXPECT_DOUBLE_EQ(c.cam.get_px(), 560);
}

TEST(ScenarioRegistry, SavedRegistryReadsBackEqual) {
  const perception::SceneRegistry r = registry_from_scenario(load_scenario(kSort3).sim);
  const fs::path file = fs::temp_directory_path() / ("vbc_registry_" + std::to_string(::getpid()) + ".yaml");
  save_registry_file(file, r);
  const perception::SceneRegistry back = load_registry_file(file);
  fs::remove(file);
  ASSERT_EQ(back.items.size(), r.items.size());
  for (std::size_t i = 0; i < r.items.size(); ++i) {
    EXPECT_EQ(back.items[i].name, r.items[i].name);
    EXPECT_EQ(back.items[i].kind, r.items[i].kind);
    EXPECT_EQ(back.items[i].class_name, r.items[i].class_name);
    ASSERT_EQ(back.items[i].tags.size(), 1u);
    EXPECT_EQ(back.items[i].tags[0].id, r.items[i].tags[0].id);
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b < 4; ++b) EXPECT_NEAR(back.items[i].tags[0].t_M_o[a][b], r.items[i].tags[0].t_M_o[a][b], 1e-9);
    }
  }
  ASSERT_TRUE(back.world_tag);
  EXPECT_NEAR(back.world_tag->t_M_o[0][3], -0.62, 1e-9);
}

}  // namespace
}  // namespace vbc::app
