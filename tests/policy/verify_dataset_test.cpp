#include "vbc/policy/verify_dataset.hpp"

#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "shapes.hpp"
#include "vbc/policy/dataset.hpp"
#include "vbc/policy/episode_writer.hpp"

namespace vbc::policy {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;
using ::testing::HasSubstr;

DatasetInfo info() {
  DatasetInfo i;
  i.object_classes = {"cube", "ball"};
  i.action_classes = {"approach", "grasp"};
  i.fps = 15.0;
  i.cameras = {{"scene", 64, 48, 80.0, 80.0, 32.0, 24.0}};
  return i;
}

fs::path write_episode(const fs::path& root, std::uint64_t seed, int frames,
                       const std::map<std::string, std::string>& extra = {}) {
  EpisodeInfo ep;
  ep.seed = seed;
  ep.scenario = "unit";
  ep.camera = info().cameras[0];
  EpisodeWriter w(root, info(), ep);
  for (int f = 0; f < frames; ++f) {
    FrameLabels l;
    l.t = f / 15.0;
    l.action = f < 3 ? "approach" : "grasp";
    l.target_class = "cube";
    w.add_frame(cv::Mat(48, 64, CV_8UC3, cv::Scalar(30 * f, 100, 200 - 20 * f)), l);
  }
  return w.finish(true, extra);
}

void flip_a_byte(const fs::path& file, std::size_t at) {
  std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
  f.seekg(static_cast<std::streamoff>(at));
  char c = 0;
  f.read(&c, 1);
  f.seekp(static_cast<std::streamoff>(at));
  c = static_cast<char>(c ^ 0x5a);
  f.write(&c, 1);
}

// The CRC-32 of "123456789" is the algorithm's published check value, 0xCBF43926.
TEST(FileDigest, IsTheStandardCrc32AndTheSize) {
  TempDir dir("digest");
  std::ofstream(dir.path / "check.txt", std::ios::binary) << "123456789";
  const FileDigest d = digest_file(dir.path / "check.txt");
  EXPECT_EQ(d.bytes, 9U);
  EXPECT_EQ(d.crc32, 0xCBF43926U);
  EXPECT_THROW(digest_file(dir.path / "absent"), std::runtime_error);
}

TEST(VerifyDataset, AWrittenDatasetVerifiesAndListsEveryFilesDigest) {
  TempDir dir("verify_ok");
  const fs::path e0 = write_episode(dir.path, 5, 6, {{"result.json", "{\"seed\": 5}\n"}});
  write_episode(dir.path, 6, 4);
  const EpisodeInfo ep = read_episode_info(e0 / "episode.json");
  ASSERT_EQ(ep.files.size(), 3U);  // scene.mp4, frames.csv, result.json
  for (const char* name : {"scene.mp4", "frames.csv", "result.json"}) {
    ASSERT_TRUE(ep.files.count(name)) << name;
    EXPECT_EQ(ep.files.at(name), digest_file(e0 / name)) << name;
    EXPECT_EQ(ep.files.at(name).bytes, fs::file_size(e0 / name)) << name;
  }
  const DatasetCheck c = verify_episode_dataset(dir.path);
  EXPECT_TRUE(c.ok()) << (c.problems.empty() ? "" : c.problems.front());
  EXPECT_EQ(c.episodes, 2U);
  EXPECT_EQ(c.frames, 10U);
  EXPECT_EQ(c.seeds, (std::vector<std::uint64_t>{5, 6}));
  EXPECT_TRUE(c.interrupted.empty());
}

TEST(VerifyDataset, AChangedByteAMissingFileOrAnUnlistedOneIsAProblem) {
  TempDir dir("verify_bad");
  const fs::path e0 = write_episode(dir.path, 5, 6);
  const fs::path e1 = write_episode(dir.path, 6, 6);
  const fs::path e2 = write_episode(dir.path, 7, 6);
  flip_a_byte(e0 / "scene.mp4", fs::file_size(e0 / "scene.mp4") / 2);
  fs::remove(e1 / "frames.csv");
  std::ofstream(e2 / "stray.txt") << "x";
  const DatasetCheck c = verify_episode_dataset(dir.path);
  ASSERT_FALSE(c.ok());
  const std::string all = ::testing::PrintToString(c.problems);
  EXPECT_THAT(all, HasSubstr("000000': scene.mp4 is"));
  EXPECT_THAT(all, HasSubstr("000001': frames.csv is missing"));
  EXPECT_THAT(all, HasSubstr("000002': 'stray.txt' is not listed"));
}

// Without digests (an episode of an earlier version), the decoded frames must still match.
TEST(VerifyDataset, AVideoShorterThanItsFramesCsvIsAProblemWithoutDigests) {
  TempDir dir("verify_short");
  const fs::path e0 = write_episode(dir.path, 5, 6);
  const fs::path e1 = write_episode(dir.path, 6, 3);
  fs::copy_file(e1 / "scene.mp4", e0 / "scene.mp4", fs::copy_options::overwrite_existing);
  // episode.json of e0 without its "files" (as vbc wrote it before digests).
  std::ifstream in(e0 / "episode.json");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  in.close();
  const auto from = text.find("\"files\"");
  const auto to = text.find("\"objects\"");
  ASSERT_NE(from, std::string::npos);
  text.erase(from, to - from);
  std::ofstream(e0 / "episode.json") << text;
  ASSERT_TRUE(read_episode_info(e0 / "episode.json").files.empty());
  const DatasetCheck c = verify_episode_dataset(dir.path);
  ASSERT_EQ(c.problems.size(), 1U) << ::testing::PrintToString(c.problems);
  EXPECT_THAT(c.problems[0], HasSubstr("scene.mp4 decodes to 3 frames; frames.csv has 6"));
}

TEST(VerifyDataset, ASeedRecordedTwiceIsAProblem) {
  TempDir dir("verify_twice");
  const fs::path e0 = write_episode(dir.path, 5, 4);
  fs::copy(e0, dir.path / "episodes" / "000007");
  const DatasetCheck c = verify_episode_dataset(dir.path);
  ASSERT_EQ(c.problems.size(), 1U);
  EXPECT_THAT(c.problems[0], HasSubstr("seed 5 is recorded twice"));
}

// A killed writer's folder is listed and removed; a running writer's is neither.
TEST(VerifyDataset, OnlyAbandonedTemporaryFoldersAreInterruptedWrites) {
  TempDir dir("verify_temp");
  write_episode(dir.path, 5, 4);
  const fs::path abandoned = dir.path / "episodes" / ".episode.tmp-999999-1";
  fs::create_directories(abandoned);
  std::ofstream(abandoned / "frames.csv") << "half";
  EpisodeWriter running(dir.path, info(), EpisodeInfo{});
  FrameLabels l;
  l.action = "approach";
  running.add_frame(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(0)), l);

  const DatasetCheck c = verify_episode_dataset(dir.path);
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.episodes, 1U);
  ASSERT_EQ(c.interrupted.size(), 1U);
  EXPECT_EQ(c.interrupted[0], abandoned);
  EXPECT_EQ(remove_interrupted_writes(dir.path), 1U);
  EXPECT_FALSE(fs::exists(abandoned));
  // The running writer is untouched and still finishes its episode.
  EXPECT_EQ(running.finish(true).filename(), "000001");
  EXPECT_TRUE(verify_episode_dataset(dir.path).ok());
}

TEST(VerifyDataset, NamesThatBelongToTheEpisodeCannotBeExtraFiles) {
  TempDir dir("verify_extra");
  for (const char* name : {"episode.json", "scene.mp4", "frames.csv", "../x", ".hidden"}) {
    EXPECT_THROW(write_episode(dir.path, 5, 2, {{name, "x"}}), std::invalid_argument) << name;
  }
  EXPECT_TRUE(fs::is_empty(dir.path / "episodes"));
}

}  // namespace
}  // namespace vbc::policy
