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

// The bundled model: its object-window network classifies, its action model (model.json
// "action_model", a table-window network) reads the phase; seed 17100 of sort3 is placed whole
// (20 of 20 from 17100 when the model was chosen, BENCHMARKS.md).
TEST(SimLearnedBundled, TheBundledModelsActionModelReadsThePhase) {
  const fs::path dir = fs::temp_directory_path() / ("vbc_sim_bundled_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path bundled = fs::path(VBC_ASSETS_DIR) / "models" / "default";
  const auto r = run_command("OMP_WAIT_POLICY=PASSIVE " + std::string(VBC_BINARY) + " --log-level info sim --policy " + bundled.string() +
                             " --seed 17100 --episodes 1 --json " + (dir / "r.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("the action head is '" + (bundled / "action").string() + "' (table_window window)"));
  const auto report = nlohmann::json::parse(std::ifstream(dir / "r.json"));
  EXPECT_EQ(report["successes"].get<int>(), 1);
  EXPECT_GT(report["learned"]["phase_transitions"]["cnn"].get<int>(), 0);
  fs::remove_all(dir);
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
  info.erase("action_model");  // the network alone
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

  // An action model whose action head is not the skill's phases: refused, naming it.
  for (auto& head : info["heads"]) {
    if (head["name"] == "action") head["classes"][0] = "approach";
  }
  std::ofstream(bad / "model.json") << info.dump(2);
  fs::create_directories(dir / "main" / "act");
  fs::copy_file(good / "model.onnx", dir / "main" / "model.onnx");
  fs::copy_file(good / "model.onnx", dir / "main" / "act" / "model.onnx");
  auto main_info = info;
  main_info["action_model"] = "act";
  std::ofstream(dir / "main" / "model.json") << main_info.dump(2);
  for (auto& head : info["heads"]) {
    if (head["name"] == "action") head["classes"][0] = "reach";
  }
  std::ofstream(dir / "main" / "act" / "model.json") << info.dump(2);
  r = run_command(sim(dir / "main", json));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("the action_model of"));
  EXPECT_THAT(r.output, HasSubstr("has no action head of the skill's phases"));
  main_info["action_model"] = "../elsewhere";
  std::ofstream(dir / "main" / "model.json") << main_info.dump(2);
  r = run_command(sim(dir / "main", json));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("action_model must be a folder inside the model directory"));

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
