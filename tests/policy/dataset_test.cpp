#include "vbc/policy/dataset.hpp"

#include <fstream>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "shapes.hpp"
#include "vbc/policy/episode_writer.hpp"
#include "vbc/policy/loader.hpp"

namespace vbc::policy {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;
using ::testing::HasSubstr;

DatasetInfo two_head_info() {
  DatasetInfo info;
  info.object_classes = {"cube", "ball"};
  info.action_classes = {"approach", "grasp", "lift"};
  info.fps = 15.0;
  info.cameras = {{"scene", 64, 48, 80.0, 80.0, 32.0, 24.0}};
  info.source = "unit test";
  return info;
}

// Solid frames of known colours: mp4v is lossy, but a flat colour survives within a few units.
cv::Scalar frame_colour(int f) { return cv::Scalar(20 + 40 * f, 200 - 30 * f, 90); }

fs::path write_solid_episode(const fs::path& root, int frames, const std::string& cls) {
  EpisodeInfo ep;
  ep.seed = 42;
  ep.scenario = "unit";
  ep.objects = {{"o1", cls}};
  EpisodeWriter w(root, two_head_info(), ep);
  for (int f = 0; f < frames; ++f) {
    FrameLabels l;
    l.t = f / 15.0;
    l.action = f < 2 ? "approach" : (f < 4 ? "grasp" : "lift");
    l.target_object = "o1";
    l.target_class = cls;
    l.roi_px = cv::Rect(10 + f, 8, 16, 12);
    l.q = {0.5, -1.25};
    l.dq = {0.0, 0.125};
    l.v_c = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
    l.gripper = f >= 2 ? 1.0 : 0.0;
    w.add_frame(cv::Mat(48, 64, CV_8UC3, frame_colour(f)), l);
  }
  return w.finish(frames > 0);
}

TEST(EpisodeDataset, WriterOutputReadsBackWithItsLabelsAndPixels) {
  TempDir dir("episodes_roundtrip");
  const fs::path e0 = write_solid_episode(dir.path, 6, "cube");
  const fs::path e1 = write_solid_episode(dir.path, 5, "ball");
  EXPECT_EQ(e0.filename(), "000000");
  EXPECT_EQ(e1.filename(), "000001");
  EXPECT_TRUE(fs::is_regular_file(e0 / "scene.mp4"));
  EXPECT_FALSE(fs::exists(e0 / "wrist.mp4"));

  const DatasetInfo info = read_dataset_info(dir.path);
  EXPECT_EQ(info.action_classes, two_head_info().action_classes);
  EXPECT_DOUBLE_EQ(info.fps, 15.0);
  ASSERT_EQ(info.cameras.size(), 1U);
  EXPECT_EQ(info.cameras[0].width_px, 64);

  const auto rows = read_frames_csv(e0 / "frames.csv");
  ASSERT_EQ(rows.size(), 6U);
  EXPECT_EQ(rows[3].action, "grasp");
  EXPECT_EQ(rows[3].roi_px, cv::Rect(13, 8, 16, 12));
  EXPECT_EQ(rows[3].q, (std::vector<double>{0.5, -1.25}));
  EXPECT_DOUBLE_EQ(rows[3].v_c[5], 0.6);
  EXPECT_DOUBLE_EQ(rows[1].gripper, 0.0);
  const EpisodeInfo ep = read_episode_info(e0 / "episode.json");
  EXPECT_EQ(ep.seed, 42U);
  ASSERT_EQ(ep.objects.size(), 1U);
  EXPECT_EQ(ep.objects[0].class_name, "cube");

  const Dataset data = read_episode_dataset(dir.path);
  ASSERT_EQ(data.heads.size(), 2U);
  EXPECT_EQ(data.heads[0].name, kObjectHead);
  ASSERT_EQ(data.samples.size(), 11U);
  EXPECT_EQ(data.samples[0].labels, (std::vector<int>{0, 0}));
  EXPECT_EQ(data.samples[4].labels, (std::vector<int>{0, 2}));
  EXPECT_EQ(data.samples[6].labels, (std::vector<int>{1, 0}));
  EXPECT_EQ(data.samples[6].group, 1);

  // Whole frames (empty ROI is not used here: the ROI is inside a flat frame, so any crop
  // of it has the frame's colour).
  std::vector<std::size_t> all(data.samples.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  const auto inputs = load_inputs(data, all, 8, 0.1, 2);
  for (std::size_t i = 0; i < all.size(); ++i) {
    const cv::Scalar want = frame_colour(data.samples[i].frame);
    const cv::Scalar got = cv::mean(inputs[i]);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 8.0) << "sample " << i << " channel " << c;
  }
}

// A dataset written by hand after DESIGN.md (assets/testdata/policy/README.md), not by
// EpisodeWriter: the reader is checked against the documented format.
TEST(EpisodeDataset, ReadsTheHandWrittenFixture) {
  const fs::path root = fs::path(VBC_TESTDATA_DIR) / "policy" / "episodes_min";
  const Dataset data = read_episode_dataset(root);
  ASSERT_EQ(data.heads.size(), 2U);
  EXPECT_EQ(data.heads[0].classes, (std::vector<std::string>{"cube", "ball"}));
  EXPECT_EQ(data.heads[1].classes, (std::vector<std::string>{"approach", "grasp"}));
  ASSERT_EQ(data.samples.size(), 6U);  // episode 1 frame 1 has no label at all
  const std::vector<std::vector<int>> labels = {{0, 0}, {0, 0}, {0, 1}, {0, 1}, {1, 0}, {1, 1}};
  const std::vector<int> frames = {0, 1, 2, 3, 0, 2};
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(data.samples[i].labels, labels[i]) << i;
    EXPECT_EQ(data.samples[i].frame, frames[i]) << i;
    EXPECT_EQ(data.samples[i].group, i < 4 ? 0 : 1) << i;
  }
  EXPECT_EQ(data.samples[1].roi, cv::Rect(9, 8, 20, 16));
  const EpisodeInfo ep = read_episode_info(root / "episodes" / "000001" / "episode.json");
  EXPECT_EQ(ep.seed, 12U);
  EXPECT_FALSE(ep.success);
  std::vector<std::size_t> all = {0, 1, 2, 3, 4, 5};
  const auto inputs = load_inputs(data, all, 16, 0.1, 2);
  for (std::size_t i = 0; i < 6; ++i) {
    const cv::Scalar want = i < 4 ? cv::Scalar(0, 0, 255) : cv::Scalar(255, 0, 0);  // red, blue (BGR)
    const cv::Scalar got = cv::mean(inputs[i]);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 12.0) << "sample " << i << " channel " << c;
  }
}

TEST(EpisodeDataset, UnfinishedEpisodeLeavesNothing) {
  TempDir dir("episodes_unfinished");
  {
    EpisodeWriter w(dir.path, two_head_info(), EpisodeInfo{});
    FrameLabels l;
    l.action = "approach";
    w.add_frame(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(0)), l);
  }
  EXPECT_TRUE(fs::is_empty(dir.path / "episodes"));
  EXPECT_THAT([&] { read_episode_dataset(dir.path); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("holds no episodes")));
}

TEST(EpisodeDataset, WriterRejectsBadFrames) {
  TempDir dir("episodes_badframes");
  EpisodeWriter w(dir.path, two_head_info(), EpisodeInfo{});
  FrameLabels l;
  l.action = "fly";
  EXPECT_THROW(w.add_frame(cv::Mat(48, 64, CV_8UC3), l), std::invalid_argument);
  l.action = "grasp";
  EXPECT_THROW(w.add_frame(cv::Mat(48, 64, CV_8UC1), l), std::invalid_argument);
  w.add_frame(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(1)), l);
  EXPECT_THROW(w.add_frame(cv::Mat(40, 64, CV_8UC3), l), std::invalid_argument);
  l.target_object = "a,b";
  EXPECT_THROW(w.add_frame(cv::Mat(48, 64, CV_8UC3), l), std::invalid_argument);
}

TEST(EpisodeDataset, OtherClassNamesInAnExistingDatasetAreRefused) {
  TempDir dir("episodes_classes");
  write_dataset_info(dir.path, two_head_info());
  DatasetInfo other = two_head_info();
  other.action_classes = {"a", "b"};
  EXPECT_THROW(EpisodeWriter(dir.path, other, EpisodeInfo{}), std::runtime_error);
}

TEST(EpisodeDataset, MalformedFilesGiveClearErrors) {
  TempDir dir("episodes_malformed");
  const fs::path e0 = write_solid_episode(dir.path, 6, "cube");
  std::ifstream in(e0 / "frames.csv");
  const std::string csv((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());

  // A truncated row.
  std::ofstream(e0 / "frames.csv") << csv.substr(0, csv.size() - 20);
  EXPECT_THAT([&] { read_episode_dataset(dir.path); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("fields, header has")));
  // An unknown label.
  std::string bad = csv;
  bad.replace(bad.find("lift"), 4, "jump");
  std::ofstream(e0 / "frames.csv") << bad;
  EXPECT_THAT([&] { read_episode_dataset(dir.path); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("'jump' is not a class")));
  // A missing column.
  std::ofstream(e0 / "frames.csv") << "frame,t\n0,0\n";
  EXPECT_THAT([&] { read_episode_dataset(dir.path); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("missing column 'action'")));
  std::ofstream(e0 / "frames.csv") << csv;

  // A truncated video: the decoder runs out of frames before the labels do.
  const auto size = fs::file_size(e0 / "scene.mp4");
  fs::resize_file(e0 / "scene.mp4", size / 3);
  const Dataset data = read_episode_dataset(dir.path);
  std::vector<std::size_t> all(data.samples.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  EXPECT_THROW(load_inputs(data, all, 8, 0.1, 2), std::runtime_error);

  // Broken dataset.json.
  std::ofstream(dir.path / "dataset.json") << "{\"fps\": 10, \"classes\": ";
  EXPECT_THAT([&] { read_episode_dataset(dir.path); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("not valid JSON")));
  fs::remove(dir.path / "dataset.json");
  EXPECT_THAT([&] { read_episode_dataset(dir.path); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("no dataset.json")));
}

// Inputs the fuzz targets found (tests/fuzz/regressions/{frames_csv,episode_json,dataset_json}/):
// an integer column of 1e100 was cast to long long (undefined behaviour), a field of the wrong
// type made nlohmann-json's type_error escape, naming no file, and a float beyond an integer
// field's range was cast to it (undefined behaviour; model_json found that one).
TEST(EpisodeDataset, OutOfRangeNumbersAndWrongTypesGiveClearErrors) {
  TempDir dir("episodes_fuzzed");
  const std::string header =
      "frame,t,action,target_object,target_class,roi_x,roi_y,roi_w,roi_h,vx,vy,vz,wx,wy,wz,gripper\n";
  for (const std::string frame : {"1e100", "nan", "-inf"}) {
    std::ofstream(dir.path / "frames.csv") << header << frame << ",0,a,o,c,0,0,1,1,0,0,0,0,0,0,0\n";
    EXPECT_THAT([&] { read_frames_csv(dir.path / "frames.csv"); },
                ::testing::ThrowsMessage<std::runtime_error>(
                    HasSubstr("line 2: column 'frame' = '" + frame + "' is not an integer")));
  }
  std::ofstream(dir.path / "episode.json") << R"({"seed": "s 11,cenazio"})";
  EXPECT_THAT([&] { read_episode_info(dir.path / "episode.json"); },
              ::testing::ThrowsMessage<std::runtime_error>(
                  HasSubstr("episode.json': field 'seed' missing or of the wrong type")));
  // nlohmann's get<uint64_t>() would cast -1.5 as it is (undefined behaviour).
  std::ofstream(dir.path / "episode.json") << R"({"seed": -1.5})";
  EXPECT_THAT([&] { read_episode_info(dir.path / "episode.json"); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("field 'seed' = -1.5 is out of range")));
  std::ofstream(dir.path / "episode.json") << R"({"objects": [{"name": "a", "class": 3}]})";
  EXPECT_THAT([&] { read_episode_info(dir.path / "episode.json"); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("field 'class'")));
  std::ofstream(dir.path / "dataset.json")
      << R"({"classes": {"object": ["a", "b"]}, "fps": 30, "cameras": [{"name": "scene", "width_px": "640"}]})";
  EXPECT_THAT([&] { read_dataset_info(dir.path); },
              ::testing::ThrowsMessage<std::runtime_error>(
                  HasSubstr("dataset.json': field 'width_px' missing or of the wrong type")));
  std::ofstream(dir.path / "dataset.json")
      << R"({"classes": {"object": ["a", "b"]}, "fps": 30, "cameras": [{"name": "scene", "width_px": 1e30}]})";
  EXPECT_THAT([&] { read_dataset_info(dir.path); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("field 'width_px' = 1e+30 is out of range")));
  std::ofstream(dir.path / "dataset.json") << R"({"classes": {"object": ["a", "b"]}, "fps": 30, "roi": 1})";
  EXPECT_THAT([&] { read_dataset_info(dir.path); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("field 'roi'")));
}

TEST(ImageFolder, ReadsClassesSortedAndLabelsFromFolders) {
  TempDir dir("imagefolder_ok");
  testing::write_shape_folder(dir.path, 4, 24, 7);
  const Dataset data = read_image_folder(dir.path);
  ASSERT_EQ(data.heads.size(), 1U);
  EXPECT_EQ(data.heads[0].classes, testing::kShapeClasses);
  ASSERT_EQ(data.samples.size(), 12U);
  EXPECT_EQ(data.samples[5].labels, std::vector<int>{1});
  EXPECT_THAT(data.samples[5].file, HasSubstr("square"));
  std::vector<std::size_t> idx = {0, 5, 11};
  const auto inputs = load_inputs(data, idx, 16, 0.0, 2);
  ASSERT_EQ(inputs.size(), 3U);
  EXPECT_EQ(inputs[1].size(), cv::Size(16, 16));
}

TEST(Loader, ProgressCountsRiseToTheTotal) {
  TempDir dir("loader_progress");
  testing::write_shape_folder(dir.path, 40, 24, 9);
  const Dataset data = read_image_folder(dir.path);
  std::vector<std::size_t> all(data.samples.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  std::vector<std::size_t> seen;
  load_inputs(data, all, 16, 0.0, 2, [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(total, 120U);
    seen.push_back(done);
  });
  ASSERT_EQ(seen.size(), 120U);  // one report per image, in order
  for (std::size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], i + 1);
}

TEST(ImageFolder, BadInputsAreRejectedWithClearErrors) {
  TempDir dir("imagefolder_bad");
  EXPECT_THAT([&] { read_image_folder(dir.path); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("is empty")));
  testing::write_shape_folder(dir.path, 2, 24, 7);
  fs::create_directories(dir.path / "zebra");
  EXPECT_THAT([&] { read_image_folder(dir.path); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("class 'zebra' has no images")));
  fs::remove(dir.path / "zebra");

  // Mixed sizes, then mixed channels.
  cv::imwrite((dir.path / "circle" / "big.png").string(), cv::Mat(30, 30, CV_8UC3, cv::Scalar::all(9)));
  Dataset data = read_image_folder(dir.path);
  std::vector<std::size_t> all(data.samples.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  EXPECT_THAT([&] { load_inputs(data, all, 16, 0.0, 2); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("mixed sizes or channels")));
  fs::remove(dir.path / "circle" / "big.png");
  cv::imwrite((dir.path / "circle" / "grey.png").string(), cv::Mat(24, 24, CV_8UC1, cv::Scalar::all(9)));
  data = read_image_folder(dir.path);
  all.resize(data.samples.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  EXPECT_THAT([&] { load_inputs(data, all, 16, 0.0, 2); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("24x24x1")));
  // A file with an image extension that is not an image.
  fs::remove(dir.path / "circle" / "grey.png");
  std::ofstream(dir.path / "circle" / "junk.png") << "not a png";
  data = read_image_folder(dir.path);
  all.resize(data.samples.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  EXPECT_THAT([&] { load_inputs(data, all, 16, 0.0, 2); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("cannot decode image")));
}

// A CIFAR-10 batch with record r: label r % 10, pixel (y, x) = (R, G, B) = (r, x, y) % 256.
void write_cifar_batch(const fs::path& file, std::size_t records) {
  std::ofstream out(file, std::ios::binary);
  for (std::size_t r = 0; r < records; ++r) {
    out.put(static_cast<char>(r % 10));
    for (int c = 0; c < 3; ++c) {
      for (int y = 0; y < 32; ++y) {
        for (int x = 0; x < 32; ++x) {
          const int v = c == 0 ? static_cast<int>(r % 256) : (c == 1 ? x : y);
          out.put(static_cast<char>(v));
        }
      }
    }
  }
}

TEST(Cifar10, DecodesTheOfficialBinaryLayout) {
  TempDir dir("cifar_ok");
  write_cifar_batch(dir.path / "test_batch.bin", 10000);
  const Dataset data = read_cifar10(dir.path, DataPart::kTest);
  ASSERT_EQ(data.samples.size(), 10000U);
  EXPECT_EQ(data.heads[0].classes[3], "cat");
  EXPECT_EQ(data.samples[1234].labels, std::vector<int>{4});
  const cv::Mat& img = data.images[static_cast<std::size_t>(data.samples[1234].memory_index)];
  EXPECT_EQ(img.at<cv::Vec3b>(7, 21), cv::Vec3b(7, 21, 1234 % 256));  // BGR
}

TEST(Cifar10, WrongLengthOrMissingBatchIsRejected) {
  TempDir dir("cifar_bad");
  write_cifar_batch(dir.path / "test_batch.bin", 9999);
  EXPECT_THAT([&] { read_cifar10(dir.path, DataPart::kTest); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("expected 30730000")));
  EXPECT_THAT([&] { read_cifar10(dir.path, DataPart::kTrain); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("data_batch_1.bin")));
}

TEST(Split, ByEpisodeWithAFixedSeed) {
  Dataset data;
  data.heads = {{kObjectHead, {"a", "b"}}};
  for (int g = 0; g < 10; ++g) {
    for (int f = 0; f < 7; ++f) data.samples.push_back({g, "", f, -1, {}, {g % 2}});
  }
  const Split a = split_by_group(data, 0.3, 5);
  const Split b = split_by_group(data, 0.3, 5);
  EXPECT_EQ(a.train, b.train);
  EXPECT_EQ(a.val, b.val);
  EXPECT_EQ(a.val.size(), 3U * 7U);
  EXPECT_EQ(a.train.size() + a.val.size(), data.samples.size());
  std::set<int> train_groups, val_groups;
  for (auto i : a.train) train_groups.insert(data.samples[i].group);
  for (auto i : a.val) val_groups.insert(data.samples[i].group);
  for (int g : val_groups) EXPECT_EQ(train_groups.count(g), 0U) << "episode " << g << " in both";
  const Split c = split_by_group(data, 0.3, 6);
  EXPECT_NE(a.val, c.val);  // another seed, another split (3 of 10: 120 choices)

  const auto counts = class_counts(data, a.train);
  ASSERT_EQ(counts.size(), 1U);
  EXPECT_EQ(counts[0][0] + counts[0][1], a.train.size());
}

TEST(Subset, FirstSamplesOfEachClassInOrder) {
  Dataset data;
  data.heads = {{kObjectHead, {"a", "b", "c"}}};
  const std::vector<int> labels = {0, 1, 0, -1, 0, 1, 2, 0};
  for (std::size_t i = 0; i < labels.size(); ++i) data.samples.push_back({static_cast<int>(i), "", -1, -1, {}, {labels[i]}});
  // Two of each class: a at 0 and 2, b at 1 and 5, c at 6; the unlabelled sample 3 is dropped.
  EXPECT_EQ(first_per_class(data, 2), (std::vector<std::size_t>{0, 1, 2, 5, 6}));
  EXPECT_EQ(first_per_class(data, 0).size(), labels.size());  // 0: everything, unlabelled too
  const Dataset sub = subset(data, {6, 1});
  ASSERT_EQ(sub.samples.size(), 2U);
  EXPECT_EQ(sub.samples[0].labels[0], 2);
  EXPECT_EQ(sub.samples[1].group, 1);
  EXPECT_EQ(sub.heads, data.heads);
}


TEST(AnticipateLabels, EachFrameTakesTheActionOfTheFrameAheadInItsOwnEpisode) {
  TempDir dir("episodes_anticipate");
  write_solid_episode(dir.path, 6, "cube");  // approach approach grasp grasp lift lift
  write_solid_episode(dir.path, 5, "ball");  // approach approach grasp grasp lift
  Dataset data = read_episode_dataset(dir.path);
  EXPECT_DOUBLE_EQ(data.fps, 15.0);
  const int act = data.head_index(kActionHead), obj = data.head_index(kObjectHead);
  anticipate_labels(data, kActionHead, 1);
  // By hand: one frame ahead, the last frame keeps its own; episodes never borrow from each other.
  const std::vector<std::vector<int>> expected = {{0, 1, 1, 2, 2, 2}, {0, 1, 1, 2, 2}};
  ASSERT_EQ(data.samples.size(), 11U);
  for (const Sample& s : data.samples) {
    EXPECT_EQ(s.labels[static_cast<std::size_t>(act)], expected[static_cast<std::size_t>(s.group)][static_cast<std::size_t>(s.frame)])
        << "episode " << s.group << " frame " << s.frame;
    EXPECT_EQ(s.labels[static_cast<std::size_t>(obj)], s.group == 0 ? 0 : 1);  // the object head is untouched
  }
  // Past the end: every frame takes the episode's last label.
  anticipate_labels(data, kActionHead, 100);
  for (const Sample& s : data.samples) EXPECT_EQ(s.labels[static_cast<std::size_t>(act)], 2);
}

TEST(AnticipateLabels, SkipsUnlabelledFramesAndLeavesOtherHeadsAlone) {
  Dataset data;
  data.heads = {{kActionHead, {"a", "b", "c"}}};
  // One episode, frames 0..4; frame 2 unlabelled (it keeps -1 and is not a source).
  const std::vector<int> labels = {0, 0, -1, 1, 2};
  for (int f = 0; f < 5; ++f) data.samples.push_back({0, "v.mp4", f, -1, {}, {labels[static_cast<std::size_t>(f)]}});
  anticipate_labels(data, kActionHead, 2);
  // frame 0 -> frame 2 is unlabelled, so the next labelled frame at or after 2 (frame 3: b).
  EXPECT_EQ(data.samples[0].labels[0], 1);
  EXPECT_EQ(data.samples[1].labels[0], 1);
  EXPECT_EQ(data.samples[2].labels[0], -1);
  EXPECT_EQ(data.samples[3].labels[0], 2);
  EXPECT_EQ(data.samples[4].labels[0], 2);
  Dataset copy = data;
  anticipate_labels(copy, kObjectHead, 2);  // no such head
  anticipate_labels(copy, kActionHead, 0);  // no shift
  for (std::size_t i = 0; i < copy.samples.size(); ++i) EXPECT_EQ(copy.samples[i].labels, data.samples[i].labels);
}

}  // namespace
}  // namespace vbc::policy
