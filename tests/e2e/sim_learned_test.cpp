// End-to-end test of the learned policy in the loop: two short scripted episodes collected, a
// tiny model trained on them, `vbc sim --policy MODEL_DIR` run with it (it must run and
// report; a model this small is not expected to succeed); and the bundled model with classes
// that do not fit the scenario refused at start with a clear error.

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "../support/run_command.hpp"
#include "../support/short_scenario.hpp"

namespace vbc {
namespace {

namespace fs = std::filesystem;
using ::testing::AnyOf;
using ::testing::Eq;
using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;
using test::run_command;
using test::vbc;

class SimLearnedCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("vbc_sim_learned_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // sort3 cut to 3 simulated seconds.
    test::write_short_sort3(dir_ / "short.yaml", 3.0);
    auto r = run_command(vbc() + " collect --scenario " + scenario_path() +
                         " --policy scripted --seed 1000 --episodes 2 --out " + (dir_ / "data").string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    r = run_command("OMP_WAIT_POLICY=PASSIVE " + vbc() + " train --data " + (dir_ / "data").string() +
                    " --input-size 16 --epochs 1 --batch 16 --threads 1 --out " + model().string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static std::string scenario_path() { return (dir_ / "short.yaml").string(); }
  static fs::path model() { return dir_ / "model"; }
  static std::string sim(const fs::path& model_dir, const fs::path& json) {
    return vbc() + " sim --scenario " + scenario_path() + " --policy " + model_dir.string() +
           " --episodes 1 --seed 0 --json " + json.string();
  }

  static fs::path dir_;
};

fs::path SimLearnedCli::dir_;

TEST_F(SimLearnedCli, RunsAnEpisodeWithoutGroundTruthAndReports) {
  const fs::path json = dir_ / "report.json";
  const auto r = run_command(sim(model(), json));
  // 0 if it succeeded (not expected in 3 s), 3 if it did not; never a crash.
  ASSERT_THAT(r.exit_code, AnyOf(Eq(0), Eq(3))) << r.output;
  const auto report = nlohmann::json::parse(std::ifstream(json));
  EXPECT_EQ(report["episodes"].get<int>(), 1);
  EXPECT_THAT(report["policy"].get<std::string>(), StartsWith("learned:"));
  const auto uses = report["uses"].get<std::vector<std::string>>();
  ASSERT_FALSE(uses.empty());
  EXPECT_THAT(uses[0], HasSubstr("scene camera"));
  for (const std::string& u : uses) EXPECT_THAT(u, Not(HasSubstr("ground truth")));
  // It looked at the scene camera every 3 ticks (30 Hz, 3 s) and ran the CNN on crops.
  EXPECT_NEAR(report["learned"]["scene_frames"].get<int>(), 30, 1);
  EXPECT_GT(report["learned"]["crops"].get<int>(), 30);
  EXPECT_EQ(report["episodes_detail"][0]["placed"].size(), 3u);
}

TEST(SimLearnedBadModel, AModelWhoseClassesDoNotFitIsRefusedAtStart) {
  const fs::path dir = fs::temp_directory_path() / ("vbc_sim_bad_model_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto sim = [&](const fs::path& model_dir, const fs::path& json) {
    return vbc() + " sim --policy " + model_dir.string() + " --episodes 1 --seed 0 --json " + json.string();
  };
  // The bundled network, its object classes renamed: 'mug' goes in no bin of sort3.
  const fs::path good = fs::path(VBC_ASSETS_DIR) / "models" / "default";
  const fs::path bad = dir / "mug_model";
  fs::create_directories(bad);
  fs::copy_file(good / "model.onnx", bad / "model.onnx");
  auto info = nlohmann::json::parse(std::ifstream(good / "model.json"));
  for (auto& head : info["heads"]) {
    if (head["name"] == "object") head["classes"][2] = "mug";
  }
  std::ofstream(bad / "model.json") << info.dump(2);
  const fs::path json = dir / "bad.json";
  auto r = run_command(sim(bad, json));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("no bin accepts its object class 'mug'"));
  EXPECT_FALSE(fs::exists(json));

  // Action classes that are not the skill's phases.
  for (auto& head : info["heads"]) {
    if (head["name"] == "object") head["classes"][2] = "pen";
    if (head["name"] == "action") head["classes"][0] = "reach";
  }
  std::ofstream(bad / "model.json") << info.dump(2);
  r = run_command(sim(bad, json));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("are not the skill's phases"));

  // A folder that holds no model.
  fs::create_directories(dir / "empty");
  r = run_command(sim(dir / "empty", json));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("model.json"));
  EXPECT_FALSE(fs::exists(json));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vbc
