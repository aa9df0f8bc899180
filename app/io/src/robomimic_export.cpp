// `vbc dataset export --format robomimic`: an episode dataset as robomimic's HDF5 layout, one
// demo per episode, plus vbc's own labels so that import gives the dataset back.
#include <algorithm>
#include <cmath>
#include <system_error>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "hdf5_file.hpp"
#include "robomimic_layout.hpp"
#include "vbc/app/io/frame_source.hpp"
#include "vbc/app/io/robomimic_file.hpp"
#include "vbc/common/atomic_file.hpp"
#include "vbc/policy/dataset.hpp"

namespace vbc::app {

namespace fs = std::filesystem;
using nlohmann::json;
namespace rm = robomimic;

namespace {

struct Episode {
  fs::path dir;
  policy::EpisodeInfo info;
  std::vector<policy::FrameLabels> rows;
};

// A label's index in its class list, -1 for none. @throws naming the file and frame.
std::int32_t label_index(const std::vector<std::string>& classes, const std::string& name, const char* head,
                         const fs::path& csv, std::size_t frame) {
  if (name.empty()) return -1;
  const auto it = std::find(classes.begin(), classes.end(), name);
  if (it == classes.end()) {
    throw std::runtime_error("'" + csv.string() + "' frame " + std::to_string(frame) + ": " + head + " label '" +
                             name + "' is not a class of dataset.json");
  }
  return static_cast<std::int32_t>(it - classes.begin());
}

// The raw action of a frame: the commanded camera twist, then the gripper command.
std::array<double, 7> raw_action(const policy::FrameLabels& f) {
  return {f.v_c[0], f.v_c[1], f.v_c[2], f.v_c[3], f.v_c[4], f.v_c[5], f.gripper};
}

json env_args(const policy::DatasetInfo& info, const std::vector<Episode>& episodes,
              const std::array<double, 7>& scale) {
  json cameras = json::array();
  for (const auto& c : info.cameras) cameras.push_back(rm::camera_json(c));
  const std::string scenario = episodes.front().info.scenario;
  return {
      {"env_name", scenario.empty() ? std::string("vbc") : scenario},
      // robomimic's EnvType: 1 robosuite, 2 gym, 3 iGibson. vbc's simulator is none of them;
      // 2 is the generic external environment (EnvGym makes it by name), so robomimic does not
      // try to build a robosuite scene from these kwargs. Training runs with rollouts off.
      {"type", 2},
      {"env_kwargs",
       {{"classes", {{policy::kObjectHead, info.object_classes}, {policy::kActionHead, info.action_classes}}},
        {"fps", info.fps},
        {"cameras", cameras},
        {"source", info.source},
        {"roi", info.roi}}},
      {rm::kVbcEnvKey,
       {{"format", rm::kVbcFormat},
        {"version", rm::kVbcVersion},
        {"action_columns", rm::action_columns()},
        {"action_scale", scale}}},
  };
}

// The cameras to export and their videos: dataset.json's (scene alone when it lists none).
std::vector<std::string> camera_names(const policy::DatasetInfo& info) {
  std::vector<std::string> names;
  for (const auto& c : info.cameras) names.push_back(c.name);
  if (names.empty()) names.push_back("scene");
  return names;
}

// Writes the images of one camera of one episode, frame by frame, into obs/ (and next_obs/).
class ImageWriter {
 public:
  ImageWriter(hid_t obs, hid_t next_obs, std::string key, fs::path video, std::size_t frames, int deflate)
      : obs_(obs), next_obs_(next_obs), key_(std::move(key)), video_(std::move(video)), source_(video_),
        frames_(frames), deflate_(deflate) {}

  void write_next() {
    cv::Mat bgr;
    std::string where;
    if (!source_.next(&bgr, &where)) {
      throw std::runtime_error("'" + video_.string() + "' has " + std::to_string(done_) +
                               " frames, but frames.csv has " + std::to_string(frames_));
    }
    if (done_ == 0) {
      size_ = bgr.size();
      const std::vector<hsize_t> dims = {frames_, hsize_t(size_.height), hsize_t(size_.width), 3};
      data_ = h5::create_dataset(obs_, key_, dims, H5T_STD_U8LE, deflate_);
      if (next_obs_ >= 0) next_ = h5::create_dataset(next_obs_, key_, dims, H5T_STD_U8LE, deflate_);
    } else if (bgr.size() != size_) {
      throw std::runtime_error("'" + video_.string() + "' frame " + std::to_string(done_) +
                               " has another size than its first");
    }
    // robomimic stores RGB, height x width x channel; OpenCV decodes BGR.
    cv::cvtColor(bgr, rgb_, cv::COLOR_BGR2RGB);
    h5::write_rows(data_, done_, 1, H5T_NATIVE_UINT8, rgb_.data);
    if (next_.get() >= 0) {
      if (done_ > 0) h5::write_rows(next_, done_ - 1, 1, H5T_NATIVE_UINT8, rgb_.data);
      if (done_ + 1 == frames_) h5::write_rows(next_, done_, 1, H5T_NATIVE_UINT8, rgb_.data);
    }
    ++done_;
  }

  void finish() {
    cv::Mat extra;
    std::string where;
    if (source_.next(&extra, &where)) {
      throw std::runtime_error("'" + video_.string() + "' has more frames than frames.csv's " + std::to_string(frames_));
    }
  }

 private:
  hid_t obs_, next_obs_;
  std::string key_;
  fs::path video_;
  FrameSource source_;
  hsize_t frames_;
  int deflate_;
  h5::Handle data_, next_;
  cv::Size size_;
  cv::Mat rgb_;
  hsize_t done_ = 0;
};

// A low-dimensional observation (N, width), written to obs/ and, shifted, next_obs/.
void write_low_dim(hid_t obs, hid_t next_obs, const std::string& key, std::size_t n, std::size_t width,
                   const std::vector<double>& values) {
  h5::write_f64(obs, key, {n, width}, values);
  if (next_obs < 0) return;
  std::vector<double> next(values.begin() + static_cast<std::ptrdiff_t>(std::min(width, values.size())), values.end());
  next.insert(next.end(), values.end() - static_cast<std::ptrdiff_t>(width), values.end());
  h5::write_f64(next_obs, key, {n, width}, next);
}

void write_demo(hid_t data, std::size_t index, const Episode& e, const policy::DatasetInfo& info,
                const std::array<double, 7>& scale, const RobomimicExportOptions& o, std::size_t& done,
                std::size_t total, const FrameProgress& progress) {
  const std::size_t n = e.rows.size();
  const std::size_t joints = e.rows.front().q.size();
  const fs::path csv = e.dir / "frames.csv";
  h5::Handle demo = h5::create_group(data, "demo_" + std::to_string(index));
  h5::write_attr(demo, "num_samples", static_cast<std::int64_t>(n));
  h5::write_uint_attr(demo, "seed", e.info.seed);
  h5::write_attr(demo, "success", static_cast<std::int64_t>(e.info.success ? 1 : 0));
  h5::write_attr(demo, "scenario", e.info.scenario);
  json objects = json::array();
  for (const auto& obj : e.info.objects) objects.push_back({{"name", obj.name}, {"class", obj.class_name}});
  h5::write_attr(demo, "objects", objects.dump());
  h5::write_attr(demo, "camera", rm::camera_json(e.info.camera).dump());

  // Per-frame arrays, row-major.
  std::vector<double> q, dq, gripper, actions, states, rewards(n, 0.0), t;
  std::vector<std::int64_t> dones(n, 0);
  std::vector<std::int32_t> action_label, class_label, object_label, roi;
  std::vector<std::string> target_objects;  // the names obs/vbc_target_object indexes
  for (std::size_t k = 0; k < n; ++k) {
    const policy::FrameLabels& f = e.rows[k];
    if (f.q.size() != joints || f.dq.size() != joints) {
      throw std::runtime_error("'" + csv.string() + "' frame " + std::to_string(k) + ": joint count changed");
    }
    q.insert(q.end(), f.q.begin(), f.q.end());
    dq.insert(dq.end(), f.dq.begin(), f.dq.end());
    gripper.push_back(f.gripper);
    const auto a = raw_action(f);
    for (std::size_t c = 0; c < a.size(); ++c) actions.push_back(a[c] / scale[c]);  // exact: powers of two
    states.insert(states.end(), f.q.begin(), f.q.end());
    states.insert(states.end(), f.dq.begin(), f.dq.end());
    states.push_back(f.gripper);
    t.push_back(f.t);
    action_label.push_back(label_index(info.action_classes, f.action, "action", csv, k));
    class_label.push_back(label_index(info.object_classes, f.target_class, "object", csv, k));
    std::int32_t object = -1;
    if (!f.target_object.empty()) {
      auto it = std::find(target_objects.begin(), target_objects.end(), f.target_object);
      if (it == target_objects.end()) it = target_objects.insert(target_objects.end(), f.target_object);
      object = static_cast<std::int32_t>(it - target_objects.begin());
    }
    object_label.push_back(object);
    roi.insert(roi.end(), {f.roi_px.x, f.roi_px.y, f.roi_px.width, f.roi_px.height});
  }
  dones[n - 1] = 1;
  if (e.info.success) rewards[n - 1] = 1.0;
  h5::write_attr(demo, "vbc_target_objects", json(target_objects).dump());

  h5::Handle obs = h5::create_group(demo, rm::kObs);
  h5::Handle next_obs;
  if (o.next_obs) next_obs = h5::create_group(demo, rm::kNextObs);
  const hid_t next_id = o.next_obs ? next_obs.get() : H5I_INVALID_HID;
  write_low_dim(obs, next_id, rm::kJointPos, n, joints, q);
  write_low_dim(obs, next_id, rm::kJointVel, n, joints, dq);
  write_low_dim(obs, next_id, rm::kGripper, n, 1, gripper);
  h5::write_i32(obs, rm::kVbcAction, {n}, action_label);
  h5::write_i32(obs, rm::kVbcTargetClass, {n}, class_label);
  h5::write_i32(obs, rm::kVbcTargetObject, {n}, object_label);
  h5::write_i32(obs, rm::kVbcRoi, {n, 4}, roi);
  h5::write_f64(obs, rm::kVbcTime, {n}, t);
  h5::write_f64(demo, rm::kActions, {n, 7}, actions);
  h5::write_f64(demo, rm::kRewards, {n}, rewards);
  h5::write_i64(demo, rm::kDones, {n}, dones);
  h5::write_f64(demo, rm::kStates, {n, 2 * joints + 1}, states);

  // The videos last, frame by frame in step, so a long episode never sits in memory.
  std::vector<std::unique_ptr<ImageWriter>> cameras;
  for (const std::string& cam : camera_names(info)) {
    const fs::path video = e.dir / (cam + ".mp4");
    if (!fs::is_regular_file(video)) {
      throw std::runtime_error("episode '" + e.dir.string() + "' has no " + cam + ".mp4 (dataset.json lists camera '" +
                               cam + "')");
    }
    cameras.push_back(std::make_unique<ImageWriter>(obs, next_id, cam + rm::kImageSuffix, video, n, o.compression));
  }
  for (std::size_t k = 0; k < n; ++k) {
    for (auto& c : cameras) c->write_next();
    ++done;
    if (progress) progress(done, total);
  }
  for (auto& c : cameras) c->finish();
}

// Removes the temporary file unless the export completed.
struct TempFile {
  fs::path path;
  bool keep = false;
  ~TempFile() {
    std::error_code ec;
    if (!keep) fs::remove(path, ec);
  }
};

}  // namespace

RobomimicExportResult export_robomimic(const fs::path& dataset, const fs::path& file,
                                       const RobomimicExportOptions& o, const FrameProgress& progress) {
  if (!(o.valid_ratio >= 0.0 && o.valid_ratio < 1.0)) {
    throw std::invalid_argument("robomimic export: the validation ratio must be in [0, 1)");
  }
  const policy::DatasetInfo info = policy::read_dataset_info(dataset);
  const std::vector<fs::path> folders = policy::episode_folders(dataset);
  if (folders.empty()) throw std::runtime_error("'" + dataset.string() + "' holds no episodes");

  // Every frames.csv first: the action scale is one per dataset.
  std::vector<Episode> episodes;
  std::array<double, 7> max_abs{};
  std::size_t total = 0;
  for (const fs::path& dir : folders) {
    Episode e{dir, policy::read_episode_info(dir / "episode.json"), policy::read_frames_csv(dir / "frames.csv")};
    if (e.rows.empty()) throw std::runtime_error("'" + (dir / "frames.csv").string() + "' has no frames");
    for (const auto& f : e.rows) {
      const auto a = raw_action(f);
      for (std::size_t c = 0; c < a.size(); ++c) max_abs[c] = std::max(max_abs[c], std::abs(a[c]));
    }
    total += e.rows.size();
    episodes.push_back(std::move(e));
  }
  RobomimicExportResult result;
  for (std::size_t c = 0; c < max_abs.size(); ++c) result.action_scale[c] = rm::power_of_two_scale(max_abs[c]);
  result.demos = episodes.size();
  result.samples = total;
  for (const auto& cam : camera_names(info)) result.cameras.push_back(cam);

  std::vector<std::string> names;
  for (std::size_t i = 0; i < episodes.size(); ++i) names.push_back("demo_" + std::to_string(i));
  result.valid = robomimic_valid_split(names, o.valid_ratio);
  std::sort(names.begin(), names.end());  // split_train_val.py lists both masks in sorted order
  for (const auto& n : names) {
    if (std::find(result.valid.begin(), result.valid.end(), n) == result.valid.end()) result.train.push_back(n);
  }

  if (!file.parent_path().empty()) fs::create_directories(file.parent_path());
  TempFile temp{common::temporary_sibling(file)};
  try {
    h5::Handle f = h5::create_file(temp.path);
    h5::Handle data = h5::create_group(f, rm::kData);
    h5::write_attr(data, "total", static_cast<std::int64_t>(total));
    h5::write_attr(data, "env_args", env_args(info, episodes, result.action_scale).dump());
    std::size_t done = 0;
    for (std::size_t i = 0; i < episodes.size(); ++i) {
      write_demo(data, i, episodes[i], info, result.action_scale, o, done, total, progress);
    }
    h5::Handle mask = h5::create_group(f, rm::kMask);
    h5::write_fixed_strings(mask, "train", result.train);
    h5::write_fixed_strings(mask, "valid", result.valid);
    if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) throw h5::H5Error("cannot flush the file");
  } catch (const h5::H5Error& e) {
    throw std::runtime_error("'" + file.string() + "': " + e.what());
  }
  common::commit_file(temp.path, file);
  temp.keep = true;
  return result;
}

}  // namespace vbc::app
