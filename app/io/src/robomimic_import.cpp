// `vbc dataset import`: a robomimic HDF5 file back into an episode dataset. A file vbc wrote
// gives its labels back exactly (the videos are re-encoded, so pixels within the codec's
// error); any other robomimic file gives unlabelled frames from its image observations.
#include <algorithm>
#include <cmath>
#include <map>
#include <system_error>

#include <unistd.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>

#include "hdf5_file.hpp"
#include "robomimic_layout.hpp"
#include "vbc/app/io/robomimic_file.hpp"
#include "vbc/control/phase.hpp"
#include "vbc/policy/dataset.hpp"
#include "vbc/policy/episode_writer.hpp"

namespace vbc::app {

namespace fs = std::filesystem;
using nlohmann::json;
namespace rm = robomimic;

namespace {

// What the checks found in the file, before anything is written.
struct Demo {
  std::string name;
  std::size_t samples = 0;
};

struct Layout {
  bool vbc = false;
  json env;                       // env_args, {} when absent
  std::array<double, 7> scale{};  // vbc files: the action scale
  std::vector<Demo> demos;
  std::string scene_key, wrist_key;
  std::vector<std::string> ignored;
  std::map<std::string, std::array<hsize_t, 2>> image_size;  // key -> height, width
  std::size_t action_width = 0;
  double fps = 20.0;
  bool fps_defaulted = false;  // the file gives none
};

[[noreturn]] void refuse(const std::string& what) { throw h5::H5Error(what); }

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// demo_2 before demo_10: robomimic's writers number demos from 0, its readers sort them as
// strings; vbc keeps the numbers' order (episode order). Other names follow, sorted.
std::vector<std::string> demo_order(std::vector<std::string> names) {
  auto number = [](const std::string& n) -> long long {
    if (n.rfind("demo_", 0) != 0 || n.size() == 5) return -1;
    const std::string digits = n.substr(5);
    if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) return -1;
    return digits.size() > 15 ? -1 : std::stoll(digits);
  };
  std::stable_sort(names.begin(), names.end(), [&](const std::string& a, const std::string& b) {
    const long long x = number(a), y = number(b);
    if ((x < 0) != (y < 0)) return x >= 0;
    return x >= 0 ? x < y : a < b;
  });
  return names;
}

// The image observations of a demo: obs/<camera>_image, (N, H, W, 3) uint8.
std::vector<std::string> image_keys(hid_t obs) {
  std::vector<std::string> keys;
  for (const std::string& k : h5::link_names(obs)) {
    if (!ends_with(k, rm::kImageSuffix) || !h5::is_dataset(obs, k)) continue;
    const h5::Shape s = h5::shape_of(obs, k);
    if (s.dims.size() != 4 || s.dims[3] != 3 || s.type_class != H5T_INTEGER || s.type_size != 1 || s.is_signed) {
      refuse("'" + h5::path_of(obs, k) + "' is not an image array (N, H, W, 3) of uint8");
    }
    keys.push_back(k);
  }
  return keys;
}

// The first dimension of `name` under `group`, which must be `n`.
void check_rows(hid_t group, const std::string& name, std::size_t n, const std::string& demo) {
  const h5::Shape s = h5::shape_of(group, name);
  if (s.dims.empty() || s.dims[0] != n) {
    refuse("'" + h5::path_of(group, name) + "' has " + (s.dims.empty() ? std::string("no") : std::to_string(s.dims[0])) +
           " rows, but '" + demo + "' has " + std::to_string(n) + " samples");
  }
}

// The camera keys: vbc's scene and wrist; otherwise the eye-in-hand (wrist) camera by name and
// the first other one (agentview preferred) as the scene.
void choose_cameras(Layout& L, const std::vector<std::string>& keys) {
  const std::string suffix = rm::kImageSuffix;
  auto has = [&](const std::string& k) { return std::find(keys.begin(), keys.end(), k) != keys.end(); };
  if (has("scene" + suffix)) {
    L.scene_key = "scene" + suffix;
    if (has("wrist" + suffix)) L.wrist_key = "wrist" + suffix;
  } else {
    for (const auto& k : keys) {
      if (L.wrist_key.empty() && (k.find("eye_in_hand") != std::string::npos || k.find("wrist") != std::string::npos)) {
        L.wrist_key = k;
      }
    }
    if (has("agentview" + suffix)) L.scene_key = "agentview" + suffix;
    for (const auto& k : keys) {
      if (L.scene_key.empty() && k != L.wrist_key) L.scene_key = k;
    }
    if (L.scene_key.empty()) std::swap(L.scene_key, L.wrist_key);  // one wrist camera only: it is the scene
  }
  for (const auto& k : keys) {
    if (k != L.scene_key && k != L.wrist_key) L.ignored.push_back(k);
  }
}

Layout check_layout(hid_t file, const std::optional<double>& fps) {
  Layout L;
  if (!h5::is_group(file, rm::kData)) refuse("no 'data' group (not a robomimic dataset)");
  h5::Handle data = h5::open_group(file, rm::kData);
  if (const auto text = h5::read_string_attr(data, "env_args")) {
    try {
      L.env = json::parse(*text);
    } catch (const json::exception& e) {
      refuse("'/data' attribute env_args is not JSON: " + std::string(e.what()));
    }
  }
  if (L.env.is_object() && L.env.contains(rm::kVbcEnvKey)) {
    const json& v = L.env[rm::kVbcEnvKey];
    if (v.value("format", std::string()) != rm::kVbcFormat || v.value("version", 0) != rm::kVbcVersion) {
      refuse("'/data' env_args.vbc is not format " + std::string(rm::kVbcFormat) + " version " +
             std::to_string(rm::kVbcVersion));
    }
    L.vbc = true;
    try {
      L.scale = v.at("action_scale").get<std::array<double, 7>>();
    } catch (const json::exception& e) {
      refuse("'/data' env_args.vbc.action_scale is not 7 numbers: " + std::string(e.what()));
    }
  }
  const json kwargs = L.env.is_object() ? L.env.value("env_kwargs", json::object()) : json::object();
  if (fps) {
    L.fps = *fps;
  } else if (kwargs.is_object() && kwargs.contains("fps") && kwargs["fps"].is_number()) {
    L.fps = kwargs["fps"].get<double>();
  } else if (kwargs.is_object() && kwargs.contains("control_freq") && kwargs["control_freq"].is_number()) {
    L.fps = kwargs["control_freq"].get<double>();
  } else {
    L.fps_defaulted = true;
  }
  if (!(L.fps > 0.0)) refuse("the frame rate must be > 0");

  std::vector<std::string> names;
  for (const auto& n : h5::link_names(data)) {
    if (h5::is_group(data, n)) names.push_back(n);
  }
  if (names.empty()) refuse("'/data' holds no demos");
  std::vector<std::string> first_keys;
  for (const std::string& name : demo_order(names)) {
    h5::Handle demo = h5::open_group(data, name);
    const std::string where = h5::path_of(demo);
    if (!h5::is_group(demo, rm::kObs)) refuse("'" + where + "' has no obs group");
    h5::Handle obs = h5::open_group(demo, rm::kObs);
    const std::vector<std::string> keys = image_keys(obs);
    if (keys.empty()) refuse("'" + where + "/obs' has no image observations (obs/<camera>_image)");
    if (!h5::is_dataset(demo, rm::kActions)) refuse("'" + where + "' has no actions");
    const h5::Shape actions = h5::shape_of(demo, rm::kActions);
    if (actions.dims.empty() || actions.dims.size() > 2) refuse("'" + where + "/actions' is not (N, A)");
    const std::size_t width = actions.dims.size() == 2 ? actions.dims[1] : 1;
    Demo d{name, static_cast<std::size_t>(actions.dims[0])};
    if (const auto n = h5::read_int_attr(demo, "num_samples")) {
      if (*n < 0) refuse("'" + where + "' has num_samples " + std::to_string(*n));
      d.samples = static_cast<std::size_t>(*n);
    }
    if (d.samples == 0) refuse("'" + where + "' has no samples");
    if (first_keys.empty()) {
      first_keys = keys;
      choose_cameras(L, keys);
      L.action_width = width;
    } else if (keys != first_keys) {
      refuse("'" + where + "/obs' has other image keys than the first demo's");
    } else if (width != L.action_width) {
      refuse("'" + where + "/actions' has " + std::to_string(width) + " columns, the first demo's " +
             std::to_string(L.action_width));
    }
    check_rows(demo, rm::kActions, d.samples, where);
    for (const char* key : {rm::kDones, rm::kRewards}) {
      if (h5::is_dataset(demo, key)) check_rows(demo, key, d.samples, where);
    }
    for (const auto& k : {L.scene_key, L.wrist_key}) {
      if (k.empty()) continue;
      check_rows(obs, k, d.samples, where);
      const h5::Shape s = h5::shape_of(obs, k);
      const std::array<hsize_t, 2> size = {s.dims[1], s.dims[2]};
      if (!L.image_size.count(k)) L.image_size[k] = size;
      if (L.image_size[k] != size) refuse("'" + h5::path_of(obs, k) + "' has another image size than the first demo's");
    }
    for (const char* key : {rm::kJointPos, rm::kJointVel}) {
      if (h5::is_dataset(obs, key)) check_rows(obs, key, d.samples, where);
    }
    if (L.vbc) {
      if (width != 7) refuse("'" + where + "/actions' has " + std::to_string(width) + " columns; vbc writes 7");
      for (const char* key : {rm::kJointPos, rm::kJointVel, rm::kVbcAction, rm::kVbcTargetClass, rm::kVbcTargetObject,
                              rm::kVbcRoi, rm::kVbcTime}) {
        if (!h5::is_dataset(obs, key)) refuse("'" + where + "/obs' has no " + key + " (written by vbc)");
        check_rows(obs, key, d.samples, where);
      }
    }
    L.demos.push_back(d);
  }
  return L;
}

// dataset.json of the new dataset.
policy::DatasetInfo dataset_info(const Layout& L, const fs::path& file) {
  policy::DatasetInfo info;
  info.fps = L.fps;
  if (L.vbc) {
    try {
      const json& kw = L.env.at("env_kwargs");
      info.object_classes = kw.at("classes").value(policy::kObjectHead, std::vector<std::string>{});
      info.action_classes = kw.at("classes").value(policy::kActionHead, std::vector<std::string>{});
      for (const auto& c : kw.at("cameras")) info.cameras.push_back(rm::camera_from_json(c));
      info.source = kw.value("source", std::string());
      info.roi = kw.value("roi", std::string("object_box"));
    } catch (const json::exception& e) {
      refuse("'/data' env_args.env_kwargs is not what vbc writes: " + std::string(e.what()));
    }
    return info;
  }
  // Unlabelled frames; vbc's phases as the action classes, so that the dataset can be labelled
  // later and merged with vbc's own (dataset.json needs the classes of at least one head).
  for (const auto& p : control::kPhaseNames) info.action_classes.emplace_back(p);
  for (const auto& [key, role] : {std::pair{L.scene_key, "scene"}, std::pair{L.wrist_key, "wrist"}}) {
    if (key.empty()) continue;
    policy::CameraSpec c;
    c.name = role;
    c.height_px = static_cast<int>(L.image_size.at(key)[0]);
    c.width_px = static_cast<int>(L.image_size.at(key)[1]);
    info.cameras.push_back(c);
  }
  info.source = "vbc dataset import " + file.filename().string() + " (scene: obs/" + L.scene_key +
                (L.wrist_key.empty() ? std::string() : ", wrist: obs/" + L.wrist_key) + ")";
  return info;
}

template <typename T>
T json_attr(hid_t object, const std::string& name, const T& fallback) {
  const auto text = h5::read_string_attr(object, name);
  if (!text) return fallback;
  try {
    return json::parse(*text).get<T>();
  } catch (const json::exception& e) {
    refuse("attribute '" + name + "' of '" + h5::path_of(object) + "' is not what vbc writes: " + e.what());
  }
}

// A class name for a label index read from `key`, "" for -1.
std::string class_name(const std::vector<std::string>& classes, std::int64_t label, hid_t obs, const char* key,
                       std::size_t frame) {
  if (label < 0) return {};
  if (static_cast<std::size_t>(label) >= classes.size()) {
    refuse("'" + h5::path_of(obs, key) + "' frame " + std::to_string(frame) + ": label " + std::to_string(label) +
           " is not a class index (" + std::to_string(classes.size()) + " classes)");
  }
  return classes[static_cast<std::size_t>(label)];
}

// The frames' labels of one demo.
std::vector<policy::FrameLabels> demo_labels(const Layout& L, hid_t demo, std::size_t n,
                                             const policy::DatasetInfo& info) {
  h5::Handle obs = h5::open_group(demo, rm::kObs);
  std::vector<policy::FrameLabels> rows(n);
  const std::vector<double> actions = h5::read_f64(demo, rm::kActions);
  const std::size_t width = L.action_width;
  auto joints = [&](const char* key, std::vector<double> policy::FrameLabels::*field) {
    if (!h5::is_dataset(obs, key)) return;
    const std::vector<double> v = h5::read_f64(obs, key);
    const std::size_t w = v.size() / n;
    for (std::size_t k = 0; k < n; ++k) rows[k].*field = {v.begin() + k * w, v.begin() + (k + 1) * w};
  };
  joints(rm::kJointPos, &policy::FrameLabels::q);
  joints(rm::kJointVel, &policy::FrameLabels::dq);
  if (rows.front().q.size() != rows.front().dq.size()) {
    // frames.csv has one q and one dq column per joint.
    spdlog::warn("robomimic import: '{}' has {} joint positions and {} velocities; the joints are left out",
                 h5::path_of(demo), rows.front().q.size(), rows.front().dq.size());
    for (auto& r : rows) {
      r.q.clear();
      r.dq.clear();
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (width == 7) {
      // vbc files: undo the power-of-two scale exactly; others: their values as they are.
      const double* a = &actions[k * width];
      for (std::size_t c = 0; c < 6; ++c) rows[k].v_c[c] = L.vbc ? a[c] * L.scale[c] : a[c];
      rows[k].gripper = L.vbc ? a[6] * L.scale[6] : a[6];
    }
    rows[k].t = static_cast<double>(k) / L.fps;
  }
  if (!L.vbc) return rows;
  const auto action = h5::read_i64(obs, rm::kVbcAction);
  const auto target_class = h5::read_i64(obs, rm::kVbcTargetClass);
  const auto target_object = h5::read_i64(obs, rm::kVbcTargetObject);
  const auto roi = h5::read_i64(obs, rm::kVbcRoi);
  const auto t = h5::read_f64(obs, rm::kVbcTime);
  const auto objects = json_attr<std::vector<std::string>>(demo, "vbc_target_objects", {});
  if (roi.size() != 4 * n) refuse("'" + h5::path_of(obs, rm::kVbcRoi) + "' is not (N, 4)");
  for (std::size_t k = 0; k < n; ++k) {
    rows[k].action = class_name(info.action_classes, action[k], obs, rm::kVbcAction, k);
    rows[k].target_class = class_name(info.object_classes, target_class[k], obs, rm::kVbcTargetClass, k);
    rows[k].target_object = class_name(objects, target_object[k], obs, rm::kVbcTargetObject, k);
    rows[k].roi_px = cv::Rect(static_cast<int>(roi[4 * k]), static_cast<int>(roi[4 * k + 1]),
                              static_cast<int>(roi[4 * k + 2]), static_cast<int>(roi[4 * k + 3]));
    rows[k].t = t[k];
  }
  return rows;
}

policy::EpisodeInfo episode_info(const Layout& L, hid_t demo, std::size_t index, std::size_t n,
                                 const policy::DatasetInfo& info) {
  policy::EpisodeInfo e;
  e.seed = h5::read_uint_attr(demo, "seed").value_or(index);
  e.camera = info.cameras.empty() ? policy::CameraSpec{} : info.cameras.front();
  if (L.vbc) {
    e.scenario = h5::read_string_attr(demo, "scenario").value_or("");
    e.success = h5::read_int_attr(demo, "success").value_or(0) != 0;
    for (const json& o : json_attr<json>(demo, "objects", json::array())) {
      e.objects.push_back({o.value("name", std::string()), o.value("class", std::string())});
    }
    const json camera = json_attr<json>(demo, "camera", json());
    if (camera.is_object()) e.camera = rm::camera_from_json(camera);
    return e;
  }
  e.scenario = L.env.is_object() ? L.env.value("env_name", std::string()) : std::string();
  // robomimic's rewards are the task's (sparse: 1 on success); no rewards, no success known.
  if (h5::is_dataset(demo, rm::kRewards)) e.success = h5::read_f64(demo, rm::kRewards)[n - 1] > 0.0;
  return e;
}

// Reads one image row of `dataset` as a BGR image.
void read_bgr(hid_t dataset, std::size_t row, const std::array<hsize_t, 2>& size, cv::Mat& rgb, cv::Mat& bgr) {
  rgb.create(static_cast<int>(size[0]), static_cast<int>(size[1]), CV_8UC3);
  h5::read_rows(dataset, row, 1, H5T_NATIVE_UINT8, rgb.data);
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
}

// Removes the folder being written unless the import completed.
struct TempFolder {
  fs::path path;
  bool keep = false;
  ~TempFolder() {
    std::error_code ec;
    if (!keep) fs::remove_all(path, ec);
  }
};

}  // namespace

RobomimicImportResult import_robomimic(const fs::path& file, const fs::path& out, const RobomimicImportOptions& o,
                                       const FrameProgress& progress) {
  if (fs::exists(out) && !(fs::is_directory(out) && fs::is_empty(out))) {
    throw std::runtime_error("'" + out.string() + "' exists and is not an empty folder; import into a new folder");
  }
  RobomimicImportResult result;
  try {
    h5::Handle f = h5::open_file(file);
    const Layout L = check_layout(f, o.fps);
    const policy::DatasetInfo info = dataset_info(L, file);
    result.vbc_file = L.vbc;
    result.demos = L.demos.size();
    for (const auto& d : L.demos) result.samples += d.samples;
    result.scene_key = L.scene_key;
    result.wrist_key = L.wrist_key;
    result.ignored_keys = L.ignored;
    result.fps = L.fps;
    if (L.fps_defaulted) {
      spdlog::warn("robomimic import: the file gives no frame rate; the videos get 20 fps (robosuite's control "
                   "rate; set it with --fps)");
    }
    for (const auto& k : L.ignored) spdlog::warn("robomimic import: obs/{} is left out (vbc keeps a scene and a wrist camera)", k);
    if (!L.vbc && L.action_width != 7) {
      spdlog::warn("robomimic import: actions have {} columns, not vbc's 7 (camera twist and gripper); frames.csv gets "
                   "zeros for them", L.action_width);
    }

    // The dataset appears whole: written beside `out`, renamed when complete.
    const fs::path parent = out.parent_path().empty() ? fs::path(".") : out.parent_path();
    fs::create_directories(parent);
    TempFolder temp{parent / ("." + out.filename().string() + ".import-" + std::to_string(::getpid()))};
    fs::remove_all(temp.path);
    h5::Handle data = h5::open_group(f, rm::kData);
    std::size_t done = 0;
    cv::Mat rgb, scene, wrist;
    for (std::size_t i = 0; i < L.demos.size(); ++i) {
      const Demo& d = L.demos[i];
      h5::Handle demo = h5::open_group(data, d.name);
      h5::Handle obs = h5::open_group(demo, rm::kObs);
      const std::vector<policy::FrameLabels> rows = demo_labels(L, demo, d.samples, info);
      const policy::EpisodeInfo episode = episode_info(L, demo, i, d.samples, info);
      policy::EpisodeWriter writer(temp.path, info, episode, static_cast<int>(i));
      h5::Handle scene_data = h5::open_dataset(obs, L.scene_key);
      h5::Handle wrist_data;
      if (!L.wrist_key.empty()) wrist_data = h5::open_dataset(obs, L.wrist_key);
      for (std::size_t k = 0; k < d.samples; ++k) {
        read_bgr(scene_data, k, L.image_size.at(L.scene_key), rgb, scene);
        if (!L.wrist_key.empty()) read_bgr(wrist_data, k, L.image_size.at(L.wrist_key), rgb, wrist);
        writer.add_frame(scene, rows[k], L.wrist_key.empty() ? cv::Mat() : wrist);
        ++done;
        if (progress) progress(done, result.samples);
      }
      writer.finish(episode.success);
    }
    if (fs::exists(out)) fs::remove(out);  // an empty folder (checked above)
    fs::rename(temp.path, out);
    temp.keep = true;
  } catch (const h5::H5Error& e) {
    throw std::runtime_error("'" + file.string() + "': " + e.what());
  }
  return result;
}

}  // namespace vbc::app
