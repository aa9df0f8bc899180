#include "vbc/app/io/registry_file.hpp"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <visp3/core/vpPoseVector.h>

namespace vbc::app {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class RegistryFile : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = fs::temp_directory_path() / ("vbc_registry_" + std::to_string(::getpid()) + ".yaml");
  }
  void TearDown() override { fs::remove(path_); }

  std::string error_of(const std::string& yaml) {
    std::ofstream(path_) << yaml;
    try {
      load_registry_file(path_);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  }
  fs::path path_;
};

TEST_F(RegistryFile, ReadsTheBundledExample) {
  const auto r = load_registry_file(fs::path(VBC_TESTDATA_DIR) / "perception" / "registry.yaml");
  ASSERT_TRUE(r.world_tag.has_value());
  EXPECT_EQ(r.world_tag->id, 12);
  EXPECT_DOUBLE_EQ(r.world_tag->size_m, 0.053);
  ASSERT_EQ(r.items.size(), 3u);
  EXPECT_EQ(r.items[0].name, "tag8_object");
  EXPECT_EQ(r.items[0].kind, perception::SceneItemKind::kObject);
  EXPECT_EQ(r.items[0].class_name, "marker");
  EXPECT_EQ(r.items[2].kind, perception::SceneItemKind::kBin);
  EXPECT_EQ(r.items[2].tags[0].family, perception::TagFamily::k36h11);  // the default
}

TEST_F(RegistryFile, ReadsMountPosesInMetresAndThetaU) {
  std::ofstream(path_) << R"(world:
  tag: {family: tag16h5, id: 0, size: 0.1}
  t_M_w: {t: [0.1, 0, 0]}
objects:
  - name: cube
    tags:
      - {family: 36h11, id: 3, size: 0.04, t_M_o: {t: [0, 0, -0.02], tu: [0, 0, 1.5707963]}}
)";
  const auto r = load_registry_file(path_);
  EXPECT_EQ(r.world_tag->family, perception::TagFamily::k16h5);
  EXPECT_DOUBLE_EQ(r.world_tag->t_M_o[0][3], 0.1);
  const vpPoseVector p(r.items[0].tags[0].t_M_o);
  EXPECT_NEAR(p[2], -0.02, 1e-12);
  EXPECT_NEAR(p[5], 1.5707963, 1e-7);
}

TEST_F(RegistryFile, ErrorsNameTheFileTheEntryAndTheRule) {
  EXPECT_THAT(error_of("objects:\n  - name: a\n    tags: [{id: 1, size: 0}]\n"),
              HasSubstr("objects[0].tags[0].size: 0.000000. Violated constraint: size > 0"));
  EXPECT_THAT(error_of("objects:\n  - name: a\n    tags: [{id: 1}]\n"),
              HasSubstr("objects[0].tags[0]: missing 'size'"));
  EXPECT_THAT(error_of("objects:\n  - name: a\n    tags: [{id: 1, size: 0.05, colour: red}]\n"),
              HasSubstr("unknown key 'colour'"));
  EXPECT_THAT(error_of("objects:\n  - name: a\n    tags: [{family: 36h12, id: 1, size: 0.05}]\n"),
              HasSubstr("objects[0].tags[0].family: unknown tag family '36h12'"));
  EXPECT_THAT(error_of("objects:\n  - name: a\n    tags: [{id: 1.5, size: 0.05}]\n"),
              HasSubstr("objects[0].tags[0].id: expected an integer >= 0"));
  EXPECT_THAT(error_of("bins:\n  - name: b\n    tags: []\n"), HasSubstr("non-empty 'tags'"));
  EXPECT_THAT(error_of("objects:\n  - tags: [{id: 1, size: 0.05}]\n"), HasSubstr("missing 'name'"));
  EXPECT_THAT(error_of("objects:\n  - name: a\n    tags: [{id: 1, size: 0.05, t_M_o: {t: [1, 2]}}]\n"),
              HasSubstr("t_M_o.t: expected 3 numbers"));
  EXPECT_THAT(error_of("robots: []\n"), HasSubstr("top level: unknown key 'robots'"));
  EXPECT_THAT(error_of(""), HasSubstr("the file is empty"));
  EXPECT_THAT(error_of("objects: [\n"), HasSubstr("(line"));
  const std::string twice = error_of(
      "world:\n  tag: {id: 4, size: 0.1}\nobjects:\n  - name: a\n    tags: [{id: 4, size: 0.05}]\n");
  EXPECT_THAT(twice, HasSubstr("tag 36h11 id 4 is named twice: by the world reference and by object 'a'"));
  EXPECT_THAT(twice, HasSubstr(path_.string()));
}

// Inputs of tests/fuzz/regressions/registry/: a list or mapping where a name belongs made
// yaml-cpp's bad conversion escape, naming no file.
TEST_F(RegistryFile, ListsOrMappingsWhereANameBelongsAreErrors) {
  EXPECT_THAT(error_of("? [a]\n: 1\n"), HasSubstr("top level: key [a] is not a plain name"));
  EXPECT_THAT(error_of("objects:\n  - name: {a: 1}\n    tags: [{id: 1, size: 0.04}]\n"),
              HasSubstr("objects[0].name: expected a string, not {a: 1}"));
  EXPECT_THAT(error_of("world:\n  tag: {family: [36h11], id: 0, size: 0.08}\n"),
              HasSubstr("world.tag.family: expected a string, not [36h11]"));
  EXPECT_THAT(error_of("world:\n  tag: {id: 0, size: 0.08}\n  t_M_w: {[t]: [0, 0, 0]}\n"),
              HasSubstr("world.t_M_w: a key is a list or mapping"));
  EXPECT_THAT(error_of("? [a]\n: 1\n"), HasSubstr(path_.string()));
}

TEST_F(RegistryFile, AMissingFile) {
  try {
    load_registry_file(path_.string() + ".nope");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("no such file"));
  }
}

}  // namespace
}  // namespace vbc::app
