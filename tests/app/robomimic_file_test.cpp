// robomimic HDF5 export and import (app/io/robomimic_file.hpp): a lossless round trip of an
// episode dataset (labels exactly, pixels within the video codec's error), the layout read
// back independently with the HDF5 C API against robomimic's documented keys, a foreign
// robomimic file built here with raw HDF5 calls, and refusals of files it cannot read.

#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "../support/tiny_episodes.hpp"
#include "vbc/app/io/dataset_summary.hpp"
#include "vbc/app/io/robomimic_file.hpp"
#include "vbc/policy/dataset.hpp"

namespace vbc {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using nlohmann::json;

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<cv::Mat> decode(const fs::path& video) {
  cv::VideoCapture cap(video.string(), cv::CAP_FFMPEG);
  std::vector<cv::Mat> frames;
  cv::Mat f;
  while (cap.read(f)) frames.push_back(f.clone());
  return frames;
}

double mean_abs_diff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d);
  return (m[0] + m[1] + m[2]) / 3.0;
}

// ---- raw HDF5 C API, independent of the code under test ----

struct Raw {
  hid_t id;
  herr_t (*close)(hid_t);
  ~Raw() {
    if (id >= 0) close(id);
  }
  operator hid_t() const { return id; }  // NOLINT
};

std::vector<hsize_t> raw_dims(hid_t parent, const char* name, H5T_class_t* cls = nullptr, size_t* size = nullptr,
                              H5T_sign_t* sign = nullptr) {
  Raw d{H5Dopen2(parent, name, H5P_DEFAULT), H5Dclose};
  if (d.id < 0) return {};
  Raw s{H5Dget_space(d), H5Sclose};
  Raw t{H5Dget_type(d), H5Tclose};
  std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(s)));
  H5Sget_simple_extent_dims(s, dims.data(), nullptr);
  if (cls) *cls = H5Tget_class(t);
  if (size) *size = H5Tget_size(t);
  if (sign) *sign = H5Tget_sign(t);
  return dims;
}

std::vector<double> raw_doubles(hid_t parent, const char* name) {
  Raw d{H5Dopen2(parent, name, H5P_DEFAULT), H5Dclose};
  Raw s{H5Dget_space(d), H5Sclose};
  std::vector<double> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(s)));
  if (!v.empty()) H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  return v;
}

std::string raw_string_attr(hid_t object, const char* name) {
  Raw a{H5Aopen(object, name, H5P_DEFAULT), H5Aclose};
  if (a.id < 0) return "<missing>";
  Raw t{H5Aget_type(a), H5Tclose};
  EXPECT_EQ(H5Tget_class(t), H5T_STRING) << name;
  EXPECT_GT(H5Tis_variable_str(t), 0) << name << ": h5py reads a variable-length string as str";
  Raw mem{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(mem, H5T_VARIABLE);
  H5Tset_cset(mem, H5Tget_cset(t));  // as h5py reads it; HDF5 converts no ASCII <-> UTF-8
  char* text = nullptr;
  EXPECT_GE(H5Aread(a, mem, &text), 0) << name;
  std::string out = text ? text : "";
  H5free_memory(text);
  return out;
}

long long raw_int_attr(hid_t object, const char* name) {
  Raw a{H5Aopen(object, name, H5P_DEFAULT), H5Aclose};
  if (a.id < 0) return -999;
  Raw t{H5Aget_type(a), H5Tclose};
  EXPECT_EQ(H5Tget_class(t), H5T_INTEGER) << name;
  long long v = 0;
  H5Aread(a, H5T_NATIVE_LLONG, &v);
  return v;
}

// A 1-D dataset of fixed-length strings (numpy 'S'): its values.
std::vector<std::string> raw_fixed_strings(hid_t parent, const char* name) {
  Raw d{H5Dopen2(parent, name, H5P_DEFAULT), H5Dclose};
  Raw t{H5Dget_type(d), H5Tclose};
  EXPECT_EQ(H5Tget_class(t), H5T_STRING) << name;
  EXPECT_LE(H5Tis_variable_str(t), 0) << name << " must be fixed-length ('S')";
  EXPECT_EQ(H5Tget_strpad(t), H5T_STR_NULLPAD) << name;
  Raw s{H5Dget_space(d), H5Sclose};
  const auto n = static_cast<std::size_t>(H5Sget_simple_extent_npoints(s));
  const std::size_t width = H5Tget_size(t);
  std::vector<char> buf(n * width);
  if (n) H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data());
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n; ++i) {
    std::string v(&buf[i * width], width);
    v.erase(std::find(v.begin(), v.end(), '\0'), v.end());
    out.push_back(v);
  }
  return out;
}

void raw_write(hid_t parent, const char* name, const std::vector<hsize_t>& dims, hid_t file_type, hid_t mem_type,
               const void* data) {
  Raw s{H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose};
  Raw d{H5Dcreate2(parent, name, file_type, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose};
  ASSERT_GE(d.id, 0) << name;
  ASSERT_GE(H5Dwrite(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), 0) << name;
}

// A foreign robomimic demo as robosuite's converters write it: images, float32 actions, dones.
struct ForeignDemo {
  std::string name;
  int frames;
  bool with_image = true;
  int image_rows = -1;   // -1: frames
  bool float_image = false;
  bool with_actions = true;
};

std::vector<std::uint8_t> foreign_image(int n, int h, int w, int seed) {
  std::vector<std::uint8_t> v;
  for (int k = 0; k < n; ++k) {
    const cv::Mat img = test::tiny_image(w, h, k + seed, 10);  // BGR
    cv::Mat rgb;
    cv::cvtColor(img, rgb, cv::COLOR_BGR2RGB);
    v.insert(v.end(), rgb.data, rgb.data + rgb.total() * 3);
  }
  return v;
}

std::vector<float> foreign_actions(int n) {
  std::vector<float> a;
  for (int k = 0; k < n; ++k) {
    for (int c = 0; c < 7; ++c) a.push_back(0.1f * static_cast<float>(c) - 0.05f * static_cast<float>(k));
  }
  return a;
}

void write_foreign(const fs::path& file, const std::vector<ForeignDemo>& demos, bool with_data = true) {
  Raw f{H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose};
  Raw data{H5Gcreate2(f, with_data ? "data" : "stuff", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
  for (const auto& d : demos) {
    Raw demo{H5Gcreate2(data, d.name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
    Raw obs{H5Gcreate2(demo, "obs", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
    const auto n = static_cast<hsize_t>(d.frames);
    const int rows = d.image_rows < 0 ? d.frames : d.image_rows;
    if (d.with_image) {
      const auto img = foreign_image(rows, 24, 32, 0);
      if (d.float_image) {
        std::vector<float> fl(img.begin(), img.end());
        raw_write(obs, "agentview_image", {hsize_t(rows), 24, 32, 3}, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, fl.data());
      } else {
        raw_write(obs, "agentview_image", {hsize_t(rows), 24, 32, 3}, H5T_STD_U8LE, H5T_NATIVE_UINT8, img.data());
      }
      const auto eye = foreign_image(rows, 16, 16, 5);
      raw_write(obs, "robot0_eye_in_hand_image", {hsize_t(rows), 16, 16, 3}, H5T_STD_U8LE, H5T_NATIVE_UINT8, eye.data());
    } else {
      const std::vector<double> pos(n * 3, 0.5);
      raw_write(obs, "object", {n, 3}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, pos.data());
    }
    if (d.with_actions) {
      const auto a = foreign_actions(d.frames);
      raw_write(demo, "actions", {n, 7}, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, a.data());
    }
    std::vector<long long> dones(n, 0);
    dones.back() = 1;
    raw_write(demo, "dones", {n}, H5T_STD_I64LE, H5T_NATIVE_LLONG, dones.data());
  }
}

class RobomimicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vbc_robomimic_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(RobomimicFile, RoundTripKeepsLabelsExactlyAndFramesWithinTheCodecError) {
  const fs::path original = dir_ / "original", file = dir_ / "tiny.hdf5", back = dir_ / "back";
  test::write_tiny_episodes(original);
  std::vector<std::size_t> calls;
  const auto exported = app::export_robomimic(original, file, {}, [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(total, 14u);
    calls.push_back(done);
  });
  EXPECT_EQ(exported.demos, 2u);
  EXPECT_EQ(exported.samples, 14u);
  EXPECT_EQ(calls.size(), 14u);
  EXPECT_EQ(calls.back(), 14u);
  EXPECT_EQ(exported.cameras, (std::vector<std::string>{"scene", "wrist"}));
  const auto imported = app::import_robomimic(file, back);
  EXPECT_TRUE(imported.vbc_file);
  EXPECT_EQ(imported.demos, 2u);
  EXPECT_EQ(imported.scene_key, "scene_image");
  EXPECT_EQ(imported.wrist_key, "wrist_image");

  // dataset.json, every episode.json and frames.csv: byte for byte; in episode.json, the digests
  // of the re-encoded videos aside (those of frames.csv stay).
  EXPECT_EQ(read_file(back / "dataset.json"), read_file(original / "dataset.json"));
  auto without_video_digests = [](const fs::path& file) {
    nlohmann::json j = nlohmann::json::parse(read_file(file));
    j["files"].erase("scene.mp4");
    j["files"].erase("wrist.mp4");
    return j;
  };
  const auto a = policy::episode_folders(original), b = policy::episode_folders(back);
  ASSERT_EQ(a.size(), 2u);
  ASSERT_EQ(b.size(), 2u);
  for (std::size_t e = 0; e < a.size(); ++e) {
    EXPECT_EQ(b[e].filename(), a[e].filename());
    EXPECT_EQ(without_video_digests(b[e] / "episode.json"), without_video_digests(a[e] / "episode.json"));
    EXPECT_TRUE(without_video_digests(a[e] / "episode.json")["files"].contains("frames.csv"));
    EXPECT_EQ(read_file(b[e] / "frames.csv"), read_file(a[e] / "frames.csv"));
    // Pixels: re-encoded, so within the codec's error of the original video.
    for (const char* video : {"scene.mp4", "wrist.mp4"}) {
      const auto fa = decode(a[e] / video), fb = decode(b[e] / video);
      ASSERT_EQ(fa.size(), fb.size()) << video;
      ASSERT_EQ(fa.size(), e == 0 ? 8u : 6u);
      for (std::size_t k = 0; k < fa.size(); ++k) {
        ASSERT_EQ(fa[k].size(), fb[k].size());
        EXPECT_LT(mean_abs_diff(fa[k], fb[k]), 6.0) << video << " frame " << k;
      }
    }
  }
  // The labels as policy reads them, too.
  for (std::size_t e = 0; e < a.size(); ++e) {
    const auto ra = policy::read_frames_csv(a[e] / "frames.csv"), rb = policy::read_frames_csv(b[e] / "frames.csv");
    ASSERT_EQ(ra.size(), rb.size());
    for (std::size_t k = 0; k < ra.size(); ++k) {
      EXPECT_EQ(ra[k].action, rb[k].action);
      EXPECT_EQ(ra[k].target_object, rb[k].target_object);
      EXPECT_EQ(ra[k].target_class, rb[k].target_class);
      EXPECT_EQ(ra[k].roi_px, rb[k].roi_px);
      EXPECT_EQ(ra[k].q, rb[k].q);
      EXPECT_EQ(ra[k].dq, rb[k].dq);
      EXPECT_EQ(ra[k].v_c, rb[k].v_c);
      EXPECT_EQ(ra[k].gripper, rb[k].gripper);
      EXPECT_EQ(ra[k].t, rb[k].t);
    }
  }
}

TEST_F(RobomimicFile, LayoutHasRobomimicsKeysAndAttributes) {
  const fs::path original = dir_ / "original", file = dir_ / "tiny.hdf5";
  test::write_tiny_episodes(original);
  app::RobomimicExportOptions options;
  options.valid_ratio = 0.5;  // int(0.5 * 2) = 1 valid demo
  app::export_robomimic(original, file, options);
  ASSERT_GT(H5Fis_hdf5(file.c_str()), 0);
  EXPECT_TRUE(fs::is_regular_file(file));
  for (const auto& e : fs::directory_iterator(dir_)) {
    EXPECT_THAT(e.path().filename().string(), ::testing::Not(HasSubstr(".tmp"))) << "temporary left behind";
  }

  Raw f{H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  Raw data{H5Gopen2(f, "data", H5P_DEFAULT), H5Gclose};
  ASSERT_GE(data.id, 0);
  EXPECT_EQ(raw_int_attr(data, "total"), 14);
  const json env = json::parse(raw_string_attr(data, "env_args"));
  EXPECT_EQ(env.at("type"), 2);  // robomimic's EnvType.GYM_TYPE
  EXPECT_EQ(env.at("env_name"), "tiny");
  const json& kw = env.at("env_kwargs");
  EXPECT_EQ(kw.at("classes").at("object"), json({"box", "cylinder"}));
  EXPECT_EQ(kw.at("classes").at("action"), json({"approach", "grasp", "lift"}));
  EXPECT_EQ(kw.at("fps"), 15.0);
  EXPECT_EQ(kw.at("cameras").size(), 2u);
  EXPECT_EQ(kw.at("cameras")[0].at("width_px"), 64);
  EXPECT_EQ(kw.at("source"), "tiny test dataset");
  EXPECT_EQ(kw.at("roi"), "object_window");
  const auto scale = env.at("vbc").at("action_scale").get<std::vector<double>>();
  ASSERT_EQ(scale.size(), 7u);
  for (double s : scale) EXPECT_EQ(std::exp2(std::round(std::log2(s))), s) << "a power of two";

  const std::size_t frames[] = {8, 6};
  const bool success[] = {true, false};
  for (int d = 0; d < 2; ++d) {
    SCOPED_TRACE("demo_" + std::to_string(d));
    const std::string name = "demo_" + std::to_string(d);
    Raw demo{H5Gopen2(data, name.c_str(), H5P_DEFAULT), H5Gclose};
    ASSERT_GE(demo.id, 0);
    const hsize_t n = frames[d];
    EXPECT_EQ(raw_int_attr(demo, "num_samples"), static_cast<long long>(n));
    EXPECT_EQ(raw_int_attr(demo, "seed"), 100 + d);
    EXPECT_EQ(raw_int_attr(demo, "success"), success[d] ? 1 : 0);
    EXPECT_EQ(json::parse(raw_string_attr(demo, "objects")).size(), 2u);

    H5T_class_t cls;
    size_t size = 0;
    H5T_sign_t sign;
    for (const char* group : {"obs", "next_obs"}) {
      Raw obs{H5Gopen2(demo, group, H5P_DEFAULT), H5Gclose};
      ASSERT_GE(obs.id, 0) << group;
      EXPECT_EQ(raw_dims(obs, "scene_image", &cls, &size, &sign), (std::vector<hsize_t>{n, 48, 64, 3})) << group;
      EXPECT_EQ(cls, H5T_INTEGER);
      EXPECT_EQ(size, 1u);
      EXPECT_EQ(sign, H5T_SGN_NONE);
      EXPECT_EQ(raw_dims(obs, "wrist_image"), (std::vector<hsize_t>{n, 32, 32, 3})) << group;
      EXPECT_EQ(raw_dims(obs, "robot0_joint_pos", &cls), (std::vector<hsize_t>{n, 3})) << group;
      EXPECT_EQ(cls, H5T_FLOAT);
      EXPECT_EQ(raw_dims(obs, "robot0_joint_vel"), (std::vector<hsize_t>{n, 3})) << group;
      EXPECT_EQ(raw_dims(obs, "robot0_gripper"), (std::vector<hsize_t>{n, 1})) << group;
    }
    Raw obs{H5Gopen2(demo, "obs", H5P_DEFAULT), H5Gclose};
    EXPECT_EQ(raw_dims(obs, "vbc_action", &cls), (std::vector<hsize_t>{n}));
    EXPECT_EQ(cls, H5T_INTEGER);
    EXPECT_EQ(raw_dims(obs, "vbc_target_class"), (std::vector<hsize_t>{n}));
    EXPECT_EQ(raw_dims(obs, "vbc_roi"), (std::vector<hsize_t>{n, 4}));
    EXPECT_EQ(raw_dims(obs, "vbc_t"), (std::vector<hsize_t>{n}));
    // next_obs is obs one frame on, the last repeated.
    Raw next{H5Gopen2(demo, "next_obs", H5P_DEFAULT), H5Gclose};
    const auto q = raw_doubles(obs, "robot0_joint_pos"), qn = raw_doubles(next, "robot0_joint_pos");
    EXPECT_TRUE(std::equal(q.begin() + 3, q.end(), qn.begin()));
    EXPECT_TRUE(std::equal(q.end() - 3, q.end(), qn.end() - 3));

    EXPECT_EQ(raw_dims(demo, "actions", &cls), (std::vector<hsize_t>{n, 7}));
    EXPECT_EQ(cls, H5T_FLOAT);
    for (double v : raw_doubles(demo, "actions")) {
      EXPECT_LE(std::abs(v), 1.0);
    }
    const auto rewards = raw_doubles(demo, "rewards"), dones = raw_doubles(demo, "dones");
    ASSERT_EQ(rewards.size(), n);
    ASSERT_EQ(dones.size(), n);
    for (hsize_t k = 0; k < n; ++k) {
      EXPECT_EQ(dones[k], k + 1 == n ? 1.0 : 0.0);
      EXPECT_EQ(rewards[k], k + 1 == n && success[d] ? 1.0 : 0.0);
    }
    EXPECT_EQ(raw_dims(demo, "states", &cls), (std::vector<hsize_t>{n, 7}));  // q[3], dq[3], gripper
    EXPECT_EQ(cls, H5T_FLOAT);
  }

  // mask/train and mask/valid: 'S' strings that name every demo exactly once.
  Raw mask{H5Gopen2(f, "mask", H5P_DEFAULT), H5Gclose};
  ASSERT_GE(mask.id, 0);
  const auto train = raw_fixed_strings(mask, "train"), valid = raw_fixed_strings(mask, "valid");
  EXPECT_EQ(valid.size(), 1u);
  std::multiset<std::string> all(train.begin(), train.end());
  all.insert(valid.begin(), valid.end());
  EXPECT_EQ(all, (std::multiset<std::string>{"demo_0", "demo_1"}));
}

TEST_F(RobomimicFile, SplitIsSplitTrainValPys) {
  // Values from robomimic's split_train_val.py logic on numpy 1.24: np.random.seed(0),
  // demos sorted as strings, int(0.1 * n) validation demos.
  auto demos = [](int n) {
    std::vector<std::string> v;
    for (int i = 0; i < n; ++i) v.push_back("demo_" + std::to_string(i));
    return v;
  };
  EXPECT_TRUE(app::robomimic_valid_split(demos(5), 0.1).empty());
  EXPECT_EQ(app::robomimic_valid_split(demos(10), 0.1), (std::vector<std::string>{"demo_8"}));
  EXPECT_EQ(app::robomimic_valid_split(demos(20), 0.1), (std::vector<std::string>{"demo_1", "demo_7"}));
  EXPECT_EQ(app::robomimic_valid_split(demos(37), 0.1), (std::vector<std::string>{"demo_16", "demo_3", "demo_9"}));
  EXPECT_EQ(app::robomimic_valid_split(demos(100), 0.1),
            (std::vector<std::string>{"demo_10", "demo_21", "demo_26", "demo_29", "demo_32", "demo_45", "demo_49",
                                      "demo_53", "demo_56", "demo_94"}));
}

TEST_F(RobomimicFile, ImportsAForeignFileAsUnlabelledFrames) {
  const fs::path file = dir_ / "foreign.hdf5", out = dir_ / "imported";
  // demo_10 after demo_2: episodes follow the demos' numbers.
  write_foreign(file, {{"demo_10", 3}, {"demo_2", 5}});
  const auto r = app::import_robomimic(file, out);
  EXPECT_FALSE(r.vbc_file);
  EXPECT_EQ(r.demos, 2u);
  EXPECT_EQ(r.samples, 8u);
  EXPECT_EQ(r.scene_key, "agentview_image");
  EXPECT_EQ(r.wrist_key, "robot0_eye_in_hand_image");
  EXPECT_EQ(r.fps, 20.0);

  const policy::DatasetInfo info = policy::read_dataset_info(out);
  ASSERT_EQ(info.cameras.size(), 2u);
  EXPECT_EQ(info.cameras[0].name, "scene");
  EXPECT_EQ(info.cameras[0].width_px, 32);
  EXPECT_EQ(info.cameras[0].height_px, 24);
  EXPECT_EQ(info.cameras[1].name, "wrist");
  EXPECT_EQ(info.cameras[1].width_px, 16);
  EXPECT_THAT(info.source, HasSubstr("foreign.hdf5"));

  const auto s = app::summarise_dataset(out);
  EXPECT_EQ(s.episodes, 2u);
  EXPECT_EQ(s.frames, 8u);
  EXPECT_EQ(s.frames_without_action, 8u);
  EXPECT_EQ(s.frames_without_object, 8u);
  const auto episodes = policy::episode_folders(out);
  ASSERT_EQ(episodes.size(), 2u);
  const auto rows0 = policy::read_frames_csv(episodes[0] / "frames.csv");
  ASSERT_EQ(rows0.size(), 5u);  // demo_2
  EXPECT_EQ(policy::read_frames_csv(episodes[1] / "frames.csv").size(), 3u);
  const auto actions = foreign_actions(5);
  for (std::size_t k = 0; k < rows0.size(); ++k) {
    EXPECT_TRUE(rows0[k].action.empty());
    EXPECT_TRUE(rows0[k].target_class.empty());
    EXPECT_TRUE(rows0[k].roi_px.empty());
    EXPECT_NEAR(rows0[k].t, k / 20.0, 1e-9);
    for (int c = 0; c < 6; ++c) EXPECT_NEAR(rows0[k].v_c[c], actions[k * 7 + c], 1e-6);
    EXPECT_NEAR(rows0[k].gripper, actions[k * 7 + 6], 1e-6);
  }
  // The scene video is the RGB images, as BGR, within the codec's error.
  const auto frames = decode(episodes[0] / "scene.mp4");
  ASSERT_EQ(frames.size(), 5u);
  for (int k = 0; k < 5; ++k) EXPECT_LT(mean_abs_diff(frames[k], test::tiny_image(32, 24, k, 10)), 6.0) << k;
  EXPECT_EQ(decode(episodes[0] / "wrist.mp4").size(), 5u);
}

TEST_F(RobomimicFile, RefusesFilesItCannotReadNamingFileAndKey) {
  const fs::path out = dir_ / "out";
  auto refusal = [&](const fs::path& file) {
    try {
      app::import_robomimic(file, out);
    } catch (const std::runtime_error& e) {
      EXPECT_FALSE(fs::exists(out)) << "nothing written for " << file;
      return std::string(e.what());
    }
    ADD_FAILURE() << file << " was accepted";
    return std::string();
  };
  const fs::path text = dir_ / "text.hdf5";
  std::ofstream(text) << "not hdf5";
  EXPECT_THAT(refusal(text), AllOf(HasSubstr(text.string()), HasSubstr("not an HDF5 file")));

  const fs::path no_data = dir_ / "no_data.hdf5";
  write_foreign(no_data, {{"demo_0", 3}}, /*with_data=*/false);
  EXPECT_THAT(refusal(no_data), AllOf(HasSubstr(no_data.string()), HasSubstr("no 'data' group")));

  const fs::path no_image = dir_ / "no_image.hdf5";
  write_foreign(no_image, {{"demo_0", 3, /*with_image=*/false}});
  EXPECT_THAT(refusal(no_image), AllOf(HasSubstr(no_image.string()), HasSubstr("/data/demo_0/obs"),
                                       HasSubstr("no image observations")));

  const fs::path short_images = dir_ / "short.hdf5";
  write_foreign(short_images, {{"demo_0", 4}, {"demo_1", 5, true, /*image_rows=*/4}});
  EXPECT_THAT(refusal(short_images), AllOf(HasSubstr(short_images.string()),
                                           HasSubstr("/data/demo_1/obs/agentview_image"), HasSubstr("4 rows")));

  const fs::path float_images = dir_ / "float.hdf5";
  write_foreign(float_images, {{"demo_0", 3, true, -1, /*float_image=*/true}});
  EXPECT_THAT(refusal(float_images), AllOf(HasSubstr("/data/demo_0/obs/agentview_image"), HasSubstr("uint8")));

  const fs::path no_actions = dir_ / "no_actions.hdf5";
  write_foreign(no_actions, {{"demo_0", 3, true, -1, false, /*with_actions=*/false}});
  EXPECT_THAT(refusal(no_actions), AllOf(HasSubstr(no_actions.string()), HasSubstr("/data/demo_0' has no actions")));

  // An existing dataset is not overwritten.
  const fs::path good = dir_ / "good.hdf5";
  write_foreign(good, {{"demo_0", 2}});
  test::write_tiny_episodes(dir_ / "existing", {{2}, {true}, false});
  EXPECT_THROW(app::import_robomimic(good, dir_ / "existing"), std::runtime_error);
}

TEST_F(RobomimicFile, ExportRefusesAnEpisodeWithoutItsVideo) {
  const fs::path original = dir_ / "original", file = dir_ / "tiny.hdf5";
  test::write_tiny_episodes(original);
  const fs::path wrist = policy::episode_folders(original)[1] / "wrist.mp4";
  fs::remove(wrist);
  try {
    app::export_robomimic(original, file);
    ADD_FAILURE() << "exported without " << wrist;
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), AllOf(HasSubstr(wrist.parent_path().string()), HasSubstr("wrist.mp4")));
  }
  EXPECT_FALSE(fs::exists(file));
  for (const auto& e : fs::directory_iterator(dir_)) {
    EXPECT_THAT(e.path().filename().string(), ::testing::Not(HasSubstr(".tmp"))) << "temporary left behind";
  }
}

}  // namespace
}  // namespace vbc
