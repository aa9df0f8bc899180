// End-to-end test of `vbc dataset`: info's counts on a small dataset written here, and an
// export / import round trip through the binary with its exit codes.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../support/run_command.hpp"
#include "../support/tiny_episodes.hpp"

namespace vbc {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using test::run_command;
using test::vbc;

class DatasetCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vbc_dataset_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    test::write_tiny_episodes(dir_ / "data");  // 8 + 6 frames, one success, scene and wrist
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// The frames of tiny_labels that label each class, counted the way the test wrote them.
std::map<std::string, std::size_t> expected_counts(bool object) {
  std::map<std::string, std::size_t> counts;
  const int frames[] = {8, 6};
  for (int e = 0; e < 2; ++e) {
    for (int k = 0; k < frames[e]; ++k) {
      const auto f = test::tiny_labels(e, k);
      ++counts[object ? f.target_class : f.action];
    }
  }
  return counts;
}

TEST_F(DatasetCli, InfoCountsEpisodesFramesAndClasses) {
  const auto r = run_command(vbc() + " dataset info " + (dir_ / "data").string() + " --json -");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["episodes"], 2);
  EXPECT_EQ(j["successful_episodes"], 1);
  EXPECT_EQ(j["frames"], 14);
  EXPECT_EQ(j["frames_per_episode"]["min"], 6);
  EXPECT_EQ(j["frames_per_episode"]["max"], 8);
  EXPECT_EQ(j["fps"], 15.0);
  EXPECT_EQ(j["wrist_episodes"], 2);
  ASSERT_EQ(j["cameras"].size(), 2u);
  EXPECT_EQ(j["cameras"][0]["name"], "scene");
  EXPECT_EQ(j["cameras"][0]["width_px"], 64);
  EXPECT_EQ(j["cameras"][0]["height_px"], 48);
  EXPECT_EQ(j["cameras"][1]["name"], "wrist");
  const auto objects = expected_counts(true), actions = expected_counts(false);
  for (const auto& c : j["object_classes"]) EXPECT_EQ(c["frames"], objects.at(c["name"])) << c["name"];
  for (const auto& c : j["action_classes"]) EXPECT_EQ(c["frames"], actions.at(c["name"])) << c["name"];
  EXPECT_EQ(j["object_classes"].size(), 2u);
  EXPECT_EQ(j["action_classes"].size(), 3u);
  EXPECT_EQ(j["frames_without_object"], objects.at(""));
  EXPECT_EQ(j["frames_without_action"], actions.at(""));

  const auto text = run_command(vbc() + " dataset info " + (dir_ / "data").string());
  ASSERT_EQ(text.exit_code, 0) << text.output;
  EXPECT_THAT(text.output, HasSubstr("2 episodes (1 successful), 14 frames"));
  EXPECT_THAT(text.output, HasSubstr("scene 64x48"));
  EXPECT_THAT(text.output, HasSubstr("wrist 32x32"));
}

TEST_F(DatasetCli, ExportsAndImportsThroughTheBinary) {
  const fs::path file = dir_ / "tiny.hdf5";
  auto r = run_command(vbc() + " dataset export " + (dir_ / "data").string() + " --format robomimic --out " +
                       file.string() + " --json -");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("\"samples\": 14"));
  r = run_command(vbc() + " dataset import " + file.string() + " --out " + (dir_ / "back").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("2 episodes, 14 frames"));
  r = run_command(vbc() + " dataset info " + (dir_ / "back").string() + " --json -");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(r.output)["frames"], 14);

  // A file it cannot read: exit code 1 and one line naming the file.
  const fs::path bad = dir_ / "bad.hdf5";
  { std::ofstream(bad) << "not hdf5"; }
  r = run_command(vbc() + " dataset import " + bad.string() + " --out " + (dir_ / "bad").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(bad.string()));
  // A command line without a sub-subcommand: exit code 2.
  EXPECT_EQ(run_command(vbc() + " dataset").exit_code, 2);
}

}  // namespace
}  // namespace vbc
