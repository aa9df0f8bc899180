// End-to-end test of `vbc collect`: short episodes of sort3 recorded as an episode dataset, and
// an interrupted collection resumed without recording a seed twice.

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <yaml-cpp/yaml.h>

#include "../support/run_command.hpp"
#include "../support/short_scenario.hpp"

namespace vbc {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using test::run_command;
using test::vbc;

class CollectCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vbc_collect_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // sort3 cut to 1.5 simulated seconds per episode.
    test::write_short_sort3(dir_ / "short.yaml", 1.5);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string collect(int episodes) const {
    return vbc() + " collect --scenario " + (dir_ / "short.yaml").string() + " --policy scripted --seed 7 --episodes " +
           std::to_string(episodes) + " --out " + (dir_ / "data").string() + " --json " + (dir_ / "report.json").string();
  }

  fs::path dir_;
};

TEST_F(CollectCli, RecordsEpisodesAndResumes) {
  auto r = run_command(collect(2));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto info = nlohmann::json::parse(std::ifstream(dir_ / "data" / "dataset.json"));
  const std::vector<std::string> phases = {"approach", "pre_grasp", "descend", "grasp", "lift",
                                           "transport", "place", "release", "retreat"};
  // The action classes are the skill's phases in order; the object classes those of sort3.
  EXPECT_EQ(info["classes"]["action"].get<std::vector<std::string>>(), phases);
  EXPECT_EQ(info["classes"]["object"].get<std::vector<std::string>>(),
            (std::vector<std::string>{"box", "cylinder", "pen"}));

  std::set<std::uint64_t> seeds;
  for (const auto& e : fs::directory_iterator(dir_ / "data" / "episodes")) {
    const auto episode = nlohmann::json::parse(std::ifstream(e.path() / "episode.json"));
    seeds.insert(episode["seed"].get<std::uint64_t>());
    // One row per frame at the camera rate (30 Hz) over the 1.5 s episode, each labelled with a phase.
    std::ifstream csv(e.path() / "frames.csv");
    std::string line;
    std::getline(csv, line);
    ASSERT_THAT(line, HasSubstr("action"));
    int rows = 0;
    while (std::getline(csv, line)) {
      ++rows;
      const auto first = line.find(','), second = line.find(',', first + 1), third = line.find(',', second + 1);
      const auto action = line.substr(second + 1, third - second - 1);
      EXPECT_NE(std::find(phases.begin(), phases.end(), action), phases.end()) << action;
    }
    EXPECT_NEAR(rows, 45, 2);
    cv::VideoCapture video((e.path() / "scene.mp4").string());
    ASSERT_TRUE(video.isOpened());
    EXPECT_EQ(static_cast<int>(video.get(cv::CAP_PROP_FRAME_COUNT)), rows);
  }
  EXPECT_EQ(seeds, (std::set<std::uint64_t>{7, 8}));

  // Asked for three, with two recorded: only seed 9 is run.
  r = run_command(collect(3));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto report = nlohmann::json::parse(std::ifstream(dir_ / "report.json"));
  EXPECT_EQ(report["already_recorded"].get<int>(), 2);
  EXPECT_EQ(report["recorded"].get<int>(), 1);
  EXPECT_EQ(report["episodes_detail"][0]["seed"].get<int>(), 9);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_ / "data" / "episodes"), fs::directory_iterator{}), 3);
}

// --wrist: the wrist camera's video beside the scene's, one frame per labelled row, at the
// wrist camera's size from sort3.yaml (320 x 240), listed in dataset.json.
TEST_F(CollectCli, WristVideoBesideTheSceneVideo) {
  const auto r = run_command(collect(1) + " --wrist");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto info = nlohmann::json::parse(std::ifstream(dir_ / "data" / "dataset.json"));
  ASSERT_EQ(info["cameras"].size(), 2U) << info.dump();
  EXPECT_EQ(info["cameras"][1]["name"], "wrist");
  EXPECT_EQ(info["cameras"][1]["width_px"], 320);
  const fs::path episode = fs::directory_iterator(dir_ / "data" / "episodes")->path();
  std::ifstream csv(episode / "frames.csv");
  std::string line;
  int rows = -1;  // the header
  while (std::getline(csv, line)) ++rows;
  cv::VideoCapture wrist((episode / "wrist.mp4").string());
  ASSERT_TRUE(wrist.isOpened());
  EXPECT_EQ(static_cast<int>(wrist.get(cv::CAP_PROP_FRAME_COUNT)), rows);
  cv::Mat frame;
  ASSERT_TRUE(wrist.read(frame));
  EXPECT_EQ(frame.cols, 320);
  EXPECT_EQ(frame.rows, 240);
  // The wrist camera looks down at the table: a lit image, not an empty one.
  EXPECT_GT(cv::mean(frame)[0], 20.0);
}

// The rows of frames.csv's roi_y, roi_h (the window's top row and height) of every frame.
std::vector<std::pair<int, int>> window_rows(const fs::path& episode) {
  std::ifstream csv(episode / "frames.csv");
  std::string line;
  std::getline(csv, line);  // frame,t,action,target_object,target_class,roi_x,roi_y,roi_w,roi_h,...
  std::vector<std::pair<int, int>> rows;
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    std::stringstream in(line);
    for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
    rows.emplace_back(std::stoi(cells.at(6)), std::stoi(cells.at(8)));
  }
  return rows;
}

// --window table: the dataset says so, and every frame's window reaches from under the tag
// window's bottom (the table under the object) to well above its top; a dataset of the other
// window is not resumed with it.
TEST_F(CollectCli, TheTableWindowStandsOnTheTableUnderTheObject) {
  auto r = run_command(collect(1));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_command(vbc() + " collect --scenario " + (dir_ / "short.yaml").string() +
                  " --policy scripted --seed 7 --episodes 1 --window table --out " + (dir_ / "table").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(dir_ / "data" / "dataset.json"))["roi"], "object_window");
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(dir_ / "table" / "dataset.json"))["roi"], "table_window");
  const auto tag = window_rows(dir_ / "data" / "episodes" / "000000");
  const auto table = window_rows(dir_ / "table" / "episodes" / "000000");
  ASSERT_EQ(tag.size(), table.size());
  ASSERT_FALSE(tag.empty());
  for (std::size_t k = 0; k < tag.size(); ++k) {
    EXPECT_LT(table[k].first, tag[k].first - 20) << "frame " << k;  // higher top
    EXPECT_GE(table[k].first + table[k].second, tag[k].first + tag[k].second) << "frame " << k;
    EXPECT_GT(table[k].second, 1.5 * tag[k].second) << "frame " << k;
  }
  r = run_command(vbc() + " collect --scenario " + (dir_ / "short.yaml").string() +
                  " --policy scripted --seed 8 --episodes 1 --window table --out " + (dir_ / "data").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("not table_window"));
  r = run_command(vbc() + " collect --window wide --out " + (dir_ / "x").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

// Every file of a dataset, by relative path, with its bytes.
std::map<std::string, std::string> dataset_files(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    std::ifstream in(e.path(), std::ios::binary);
    files[fs::relative(e.path(), root).string()] = std::string(std::istreambuf_iterator<char>(in), {});
  }
  return files;
}

// --jobs 2, and two shards joined by `vbc collect merge`, write the dataset of --jobs 1, byte
// for byte: episodes numbered in seed order, the same frames, labels and videos.
TEST_F(CollectCli, ParallelAndShardedCollectionWriteTheSameDataset) {
  const std::string base = vbc() + " collect --scenario " + (dir_ / "short.yaml").string() +
                           " --policy scripted --seed 7 --episodes 3 --out ";
  auto r = run_command(base + (dir_ / "one").string() + " --jobs 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_command(base + (dir_ / "two").string() + " --jobs 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_command(base + (dir_ / "s0").string() + " --jobs 1 --shard 0/2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_command("JOB_COMPLETION_INDEX=1 VBC_SHARD_COUNT=2 " + base + (dir_ / "s1").string() + " --jobs 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_command(vbc() + " collect merge " + (dir_ / "s1").string() + " " + (dir_ / "s0").string() + " --out " +
                  (dir_ / "merged").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;

  const auto one = dataset_files(dir_ / "one");
  ASSERT_EQ(one.count("episodes/000002/episode.json"), 1u);
  EXPECT_EQ(nlohmann::json::parse(one.at("episodes/000001/episode.json"))["seed"], 8);
  EXPECT_EQ(dataset_files(dir_ / "s1").size() * 2, dataset_files(dir_ / "s0").size() + 1);  // 1 episode, 2
  for (const char* other : {"two", "merged"}) {
    const auto files = dataset_files(dir_ / other);
    ASSERT_EQ(files.size(), one.size()) << other;
    for (const auto& [name, bytes] : one) {
      ASSERT_EQ(files.count(name), 1u) << other << " lacks " << name;
      EXPECT_TRUE(files.at(name) == bytes) << other << ": " << name << " differs";
    }
  }
  // A seed in two parts is refused.
  r = run_command(vbc() + " collect merge " + (dir_ / "one").string() + " " + (dir_ / "s0").string() + " --out " +
                  (dir_ / "again").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("seed 7 is in"));
}

TEST_F(CollectCli, BadScenarioIsAClearError) {
  std::ofstream(dir_ / "bad.yaml") << "name: x\nfoo: 1\n";
  const auto r = run_command(vbc() + " collect --scenario " + (dir_ / "bad.yaml").string() + " --out " + (dir_ / "d").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("bad.yaml"));
  EXPECT_FALSE(fs::exists(dir_ / "d" / "episodes"));
}

TEST_F(CollectCli, GoalDwellIsTheExpertsOnly) {
  const auto r = run_command(vbc() + " collect --policy scripted --goal-dwell 0.3 --episodes 1 --out " + (dir_ / "d").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--goal-dwell applies to the expert"));
  EXPECT_FALSE(fs::exists(dir_ / "d" / "episodes"));
}

}  // namespace
}  // namespace vbc
