// End-to-end test of `vbc sim --record` as a resumable run: each recorded episode keeps its
// record (result.json), a rerun of the same command takes the recorded episodes as they are
// and runs only the missing ones into the report of an uninterrupted run, and a rerun of
// another policy into the same folder is refused. `vbc dataset verify` checks the folder.

#include <unistd.h>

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
using ::testing::HasSubstr;
using nlohmann::json;
using test::run_command;
using test::vbc;

class SimRecordCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vbc_sim_record_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    test::write_short_sort3(dir_ / "short.yaml", 1.5);
  }
  void TearDown() override { fs::remove_all(dir_); }

  test::CommandResult sim(const std::string& policy, const fs::path& record, const fs::path& json_out) const {
    return run_command(vbc() + " sim --scenario " + (dir_ / "short.yaml").string() + " --policy " + policy +
                       " --seed 11 --episodes 3 --jobs 1 --record " + record.string() + " --json " + json_out.string());
  }

  fs::path dir_;
};

json without_timing(const fs::path& file) {
  json j = json::parse(std::ifstream(file));
  j.erase("timing");
  return j;
}

TEST_F(SimRecordCli, ARerunKeepsTheRecordedEpisodesAndRunsTheRest) {
  auto r = sim("scripted", dir_ / "whole", dir_ / "whole.json");
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.output;
  r = run_command(vbc() + " dataset verify " + (dir_ / "whole").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("ok: 3 episodes"));

  // An interrupted run: seed 12's episode never finished; an unfinished folder is left.
  fs::copy(dir_ / "whole", dir_ / "cut", fs::copy_options::recursive);
  for (const auto& e : fs::directory_iterator(dir_ / "cut" / "episodes")) {
    if (json::parse(std::ifstream(e.path() / "episode.json"))["seed"] == 12) fs::remove_all(e.path());
  }
  fs::create_directories(dir_ / "cut" / "episodes" / ".episode.tmp-999999-1");
  r = sim("scripted", dir_ / "cut", dir_ / "cut.json");
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.output;
  EXPECT_EQ(without_timing(dir_ / "cut.json"), without_timing(dir_ / "whole.json"));
  const json timing = json::parse(std::ifstream(dir_ / "cut.json"))["timing"]["episodes"];
  ASSERT_EQ(timing.size(), 3U);
  EXPECT_EQ(timing[0].value("reused", false), true);   // seed 11
  EXPECT_EQ(timing[1].value("reused", false), false);  // seed 12, run again
  EXPECT_EQ(timing[2].value("reused", false), true);   // seed 13
  r = run_command(vbc() + " dataset verify " + (dir_ / "cut").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("ok: 3 episodes"));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("unfinished")));  // the rerun removed it

  // Another policy into the same folder would mix two runs in one report.
  r = sim("expert", dir_ / "cut", dir_ / "mixed.json");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("from another run"));
}

TEST_F(SimRecordCli, VerifyFailsOnADamagedEpisode) {
  auto r = sim("scripted", dir_ / "rec", dir_ / "rec.json");
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.output;
  const fs::path episode = dir_ / "rec" / "episodes" / "000001";
  fs::resize_file(episode / "scene.mp4", fs::file_size(episode / "scene.mp4") / 2);  // a torn write
  r = run_command(vbc() + " dataset verify " + (dir_ / "rec").string() + " --json " + (dir_ / "v.json").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const json v = json::parse(std::ifstream(dir_ / "v.json"));
  EXPECT_EQ(v["ok"], false);
  ASSERT_GE(v["problems"].size(), 1U) << v.dump();
  EXPECT_THAT(v["problems"][0].get<std::string>(), HasSubstr("000001': scene.mp4 is"));
  for (const auto& p : v["problems"]) EXPECT_THAT(p.get<std::string>(), HasSubstr("000001'"));  // the others are whole
}

}  // namespace
}  // namespace vbc
