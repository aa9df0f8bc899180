// `vbc detect INPUT`: AprilTags (and, with a registry, objects and bins) in an image, a folder
// of images or a video; JSON Lines out, annotated image or video out.

#include <stdlib.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <spdlog/spdlog.h>
#include <visp3/core/vpImageConvert.h>
#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/core/vpPoseVector.h>

#include "vbc/app/atomic_file.hpp"
#include "vbc/app/camera_file.hpp"
#include "vbc/app/commands.hpp"
#include "vbc/app/progress.hpp"
#include "vbc/app/registry_file.hpp"
#include "vbc/perception/scene_estimator.hpp"
#include "vbc/perception/tag_detector.hpp"
#include "vbc/perception/tag_pose.hpp"
#include "vbc/perception/tag_tracker.hpp"

namespace vbc::app {
namespace {

namespace fs = std::filesystem;
namespace vp = vbc::perception;
using json = nlohmann::ordered_json;

const std::set<std::string> kImageExtensions = {".png", ".jpg", ".jpeg", ".pgm", ".ppm",
                                                ".pbm", ".bmp", ".tif", ".tiff", ".webp"};
const std::set<std::string> kVideoExtensions = {".mp4", ".avi", ".mov", ".mkv",
                                                ".webm", ".m4v", ".mpg", ".mpeg"};

std::string lower_extension(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

struct DetectOptions {
  std::string input;
  std::vector<std::string> families{"36h11"};
  double tag_size_m = 0.0;
  bool tag_size_given = false;
  std::string camera;
  std::string intrinsics;
  double decimate = 1.0;
  int threads = 1;
  bool refine_corners = false;
  bool track = false;
  int max_lost = 10;
  std::string registry;
  std::string json_path;
  std::string annotate;
};

// Frames of an image, a folder of images (sorted by name) or a video, as BGR.
class FrameSource {
 public:
  explicit FrameSource(const fs::path& input) : input_(input) {
    std::error_code ec;
    if (!fs::exists(input, ec)) {
      throw std::invalid_argument("cannot read '" + input.string() + "': no such file or folder");
    }
    if (fs::is_directory(input, ec)) {
      for (const auto& entry : fs::directory_iterator(input)) {
        if (entry.is_regular_file() && kImageExtensions.count(lower_extension(entry.path()))) {
          images_.push_back(entry.path());
        }
      }
      std::sort(images_.begin(), images_.end(),
                [](const fs::path& a, const fs::path& b) { return a.filename() < b.filename(); });
      if (images_.empty()) {
        throw std::invalid_argument("folder '" + input.string() +
                                    "' holds no image (.png, .jpg, .pgm, ...)");
      }
    } else if (kVideoExtensions.count(lower_extension(input))) {
      // FFmpeg only (no GStreamer fallback), with its own console messages off: a corrupt file
      // gives one line from vbc, not the decoders' diagnostics. Set the variable to debug them.
      ::setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);
      video_ = std::make_unique<cv::VideoCapture>(input.string(), cv::CAP_FFMPEG);
      if (!video_->isOpened()) {
        throw std::invalid_argument("cannot open video '" + input.string() +
                                    "' (corrupt or unsupported)");
      }
      fps_ = video_->get(cv::CAP_PROP_FPS);
      const double count = video_->get(cv::CAP_PROP_FRAME_COUNT);
      total_ = count > 0 ? static_cast<std::size_t>(count) : 0;
    } else if (kImageExtensions.count(lower_extension(input))) {
      images_.push_back(input);
    } else {
      throw std::invalid_argument("cannot read '" + input.string() +
                                  "': not an image, a folder or a video (by its extension)");
    }
    if (!video_) total_ = images_.size();
  }

  bool is_single_image() const { return !video_ && images_.size() == 1 && !fs::is_directory(input_); }
  bool is_video() const { return video_ != nullptr; }
  double fps() const { return fps_ > 0 && std::isfinite(fps_) ? fps_ : 10.0; }
  std::size_t total() const { return total_; }

  /// The next frame, or false at the end. @throws std::invalid_argument for an unreadable one.
  bool next(cv::Mat* bgr, std::string* source) {
    if (video_) {
      if (!video_->read(*bgr) || bgr->empty()) {
        if (index_ == 0) {
          throw std::invalid_argument("cannot read video '" + input_.string() +
                                      "': no frame could be decoded (corrupt or unsupported)");
        }
        return false;
      }
      *source = input_.string();
    } else {
      if (index_ >= images_.size()) return false;
      const auto& file = images_[index_];
      std::error_code ec;
      if (fs::file_size(file, ec) == 0 || ec) {
        throw std::invalid_argument("cannot read image '" + file.string() + "': empty file");
      }
      *bgr = cv::imread(file.string(), cv::IMREAD_COLOR);
      if (bgr->empty()) {
        throw std::invalid_argument("cannot read image '" + file.string() +
                                    "': not a readable image");
      }
      *source = file.string();
    }
    ++index_;
    return true;
  }

 private:
  fs::path input_;
  std::vector<fs::path> images_;
  std::unique_ptr<cv::VideoCapture> video_;
  double fps_ = 0.0;
  std::size_t total_ = 0;
  std::size_t index_ = 0;
};

// The annotated image or video, written under a temporary name and renamed at the end.
class AnnotationWriter {
 public:
  AnnotationWriter(fs::path target, bool single_image, double fps)
      : target_(std::move(target)), temp_(temporary_sibling(target_)), single_image_(single_image),
        fps_(fps) {
    const auto ext = lower_extension(target_);
    if (single_image_) {
      if (!kImageExtensions.count(ext)) {
        throw std::invalid_argument("--annotate '" + target_.string() +
                                    "': an image input needs an image file (.png, .jpg)");
      }
    } else if (ext != ".mp4" && ext != ".avi") {
      throw std::invalid_argument("--annotate '" + target_.string() +
                                  "': a folder or video input needs a video file (.mp4 or .avi)");
    }
    if (target_.has_parent_path() && !fs::is_directory(target_.parent_path())) {
      throw std::invalid_argument("--annotate '" + target_.string() + "': folder '" +
                                  target_.parent_path().string() + "' does not exist");
    }
  }
  ~AnnotationWriter() {
    if (committed_) return;
    if (video_) video_->release();
    std::error_code ec;
    fs::remove(temp_, ec);
  }
  AnnotationWriter(const AnnotationWriter&) = delete;
  AnnotationWriter& operator=(const AnnotationWriter&) = delete;

  void write(const cv::Mat& frame) {
    if (single_image_) {
      if (!cv::imwrite(temp_.string(), frame)) {
        throw std::runtime_error("cannot write '" + target_.string() + "'");
      }
      return;
    }
    if (!video_) {
      const bool avi = lower_extension(target_) == ".avi";
      const int fourcc = avi ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G')
                             : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
      size_ = frame.size();
      video_ = std::make_unique<cv::VideoWriter>(temp_.string(), fourcc, fps_, size_, true);
      if (!video_->isOpened()) {
        throw std::runtime_error("cannot write video '" + target_.string() + "'");
      }
    }
    if (frame.size() != size_) {
      throw std::invalid_argument("--annotate: frame of " + std::to_string(frame.cols) + "x" +
                                  std::to_string(frame.rows) + " in a video of " +
                                  std::to_string(size_.width) + "x" + std::to_string(size_.height));
    }
    video_->write(frame);
  }

  void commit() {
    if (video_) video_->release();  // finalises the container
    commit_file(temp_, target_);
    committed_ = true;
  }

 private:
  fs::path target_, temp_;
  bool single_image_;
  double fps_;
  std::unique_ptr<cv::VideoWriter> video_;
  cv::Size size_;
  bool committed_ = false;
};

// v to `digits` decimals, as the double nearest that decimal (so JSON prints it short).
double rounded(double v, int digits) {
  const double scale = std::pow(10.0, digits);
  return std::round(v * scale) / scale;
}

json point_json(const vpImagePoint& p) {
  return json::array({rounded(p.get_u(), 3), rounded(p.get_v(), 3)});
}

json pose_json(const vpHomogeneousMatrix& M) {
  const vpPoseVector p(M);
  return {{"t", {rounded(p[0], 6), rounded(p[1], 6), rounded(p[2], 6)}},
          {"tu", {rounded(p[3], 6), rounded(p[4], 6), rounded(p[5], 6)}}};
}

cv::Point2d project(const vpCameraParameters& cam, const vpHomogeneousMatrix& c_M_x, double x,
                    double y, double z) {
  vpPoint p(x, y, z);
  p.project(c_M_x);
  double u = 0, v = 0;
  vpMeterPixelConversion::convertPoint(cam, p.get_x(), p.get_y(), u, v);
  return {u, v};
}

cv::Point to_cv(const vpImagePoint& p) {
  return {static_cast<int>(std::lround(p.get_u())), static_cast<int>(std::lround(p.get_v()))};
}

void draw_axes(cv::Mat& img, const vpCameraParameters& cam, const vpHomogeneousMatrix& c_M_x,
               double length, int thickness) {
  if (c_M_x[2][3] <= 0) return;
  const auto o = project(cam, c_M_x, 0, 0, 0);
  const cv::Scalar colours[3] = {{0, 0, 255}, {0, 200, 0}, {255, 0, 0}};  // x red, y green, z blue
  for (int a = 0; a < 3; ++a) {
    const auto e = project(cam, c_M_x, a == 0 ? length : 0, a == 1 ? length : 0, a == 2 ? length : 0);
    cv::line(img, o, e, colours[a], thickness, cv::LINE_AA);
  }
}

struct FrameTag {
  vp::TrackedTag tag;
  double margin = 0.0;
  std::optional<double> size_m;
};

int run_detect(const DetectOptions& o) {
  // --- configuration, all checked before any frame is read -----------------------------------
  vp::TagDetectorConfig detector_config;
  detector_config.families.clear();
  for (const auto& f : o.families) detector_config.families.push_back(vp::parse_tag_family(f));
  detector_config.quad_decimate = o.decimate;
  detector_config.threads = o.threads;
  detector_config.refine_corners = o.refine_corners;
  detector_config.validate();
  if (o.tag_size_given && (!(o.tag_size_m > 0) || !std::isfinite(o.tag_size_m))) {
    throw std::invalid_argument("--tag-size " + std::to_string(o.tag_size_m) +
                                ": the black-square edge must be > 0 (metres)");
  }
  if (!o.camera.empty() && !o.intrinsics.empty()) {
    throw std::invalid_argument("--camera and --intrinsics are exclusive");
  }
  if (o.max_lost < 0) throw std::invalid_argument("--max-lost " + std::to_string(o.max_lost) + ": must be >= 0");
  std::optional<CameraFile> camera;
  if (!o.camera.empty()) camera = load_camera_file(o.camera);
  if (!o.intrinsics.empty()) camera = CameraFile{parse_intrinsics(o.intrinsics), 0, 0, ""};
  std::optional<vp::SceneRegistry> registry;
  if (!o.registry.empty()) {
    registry = load_registry_file(o.registry);
    if (!camera) throw std::invalid_argument("--registry needs --camera or --intrinsics");
  }
  std::unique_ptr<vp::SceneEstimator> scene;
  if (registry) scene = std::make_unique<vp::SceneEstimator>(*registry, camera->cam);
  const auto tag_size = [&](vp::TagFamily family, int id) -> std::optional<double> {
    if (registry) {
      if (const auto* m = registry->find_tag(family, id)) return m->size_m;
    }
    if (o.tag_size_given) return o.tag_size_m;
    return std::nullopt;
  };
  const std::optional<vpCameraParameters> cam =
      camera ? std::optional<vpCameraParameters>(camera->cam) : std::nullopt;

  FrameSource frames(o.input);
  std::unique_ptr<AtomicFile> json_file;
  if (!o.json_path.empty() && o.json_path != "-") json_file = std::make_unique<AtomicFile>(o.json_path);
  std::unique_ptr<AnnotationWriter> annotation;
  if (!o.annotate.empty()) {
    annotation = std::make_unique<AnnotationWriter>(o.annotate, frames.is_single_image(), frames.fps());
  }
  std::ostream* json_out = json_file ? &json_file->stream() : (o.json_path == "-" ? &std::cout : nullptr);

  vp::TagDetector detector(detector_config);
  vp::TagTrackerConfig tracker_config;
  tracker_config.max_lost_frames = o.track ? o.max_lost : 0;
  vp::TagTracker tracker(tracker_config, cam, tag_size);

  // --- frames --------------------------------------------------------------------------------
  std::optional<ProgressBar> progress;
  if (!frames.is_single_image()) progress.emplace("detect", frames.total());
  cv::Mat bgr, grey;
  std::string source;
  std::size_t frame_index = 0, detections_total = 0, tracked_total = 0;
  std::vector<vpImagePoint> no_points;
  while (frames.next(&bgr, &source)) {
    if (camera && camera->width > 0 &&
        (static_cast<unsigned>(bgr.cols) != camera->width || static_cast<unsigned>(bgr.rows) != camera->height)) {
      throw std::invalid_argument("frame " + std::to_string(frame_index) + " of '" + source + "' is " +
                                  std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) +
                                  " but the camera file is for " + std::to_string(camera->width) +
                                  "x" + std::to_string(camera->height));
    }
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
    vpImage<unsigned char> image;
    vpImageConvert::convert(grey, image);
    const auto detections = detector.detect(image);
    const auto tracked = tracker.update(image, detections);

    std::vector<FrameTag> tags;
    for (const auto& t : tracked.tags) {
      FrameTag ft{t, 0.0, tag_size(t.family, t.id)};
      for (const auto& d : detections) {
        if (d.family == t.family && d.id == t.id) ft.margin = d.decision_margin;
      }
      tags.push_back(ft);
      detections_total += !t.tracked;
      tracked_total += t.tracked;
    }

    json line = {{"frame", frame_index}, {"source", source}, {"tags", json::array()}};
    for (const auto& ft : tags) {
      json tag = {{"family", vp::family_name(ft.tag.family)}, {"id", ft.tag.id}};
      tag["corners"] = json::array();
      for (const auto& c : ft.tag.corners) tag["corners"].push_back(point_json(c));
      tag["center"] = point_json(ft.tag.center);
      tag["margin"] = ft.tag.tracked ? json(nullptr) : json(rounded(ft.margin, 3));
      if (ft.tag.pose) {
        tag["pose"] = pose_json(ft.tag.pose->c_M_t);
        tag["pose"]["reproj_px"] = rounded(ft.tag.pose->reprojection_rms_px, 4);
        tag["pose"]["tracked"] = ft.tag.tracked;
      }
      line["tags"].push_back(tag);
    }
    std::optional<vp::SceneEstimate> estimate;
    if (scene) {
      std::vector<vp::TagObservation> observations;
      for (const auto& ft : tags) {
        if (!ft.tag.pose) continue;
        observations.push_back({ft.tag.family, ft.tag.id, ft.tag.corners, ft.tag.pose->c_M_t,
                                ft.tag.pose->reprojection_rms_px, ft.tag.tracked});
      }
      estimate = scene->estimate(observations);
      line["objects"] = json::array();
      for (const auto& item : estimate->items) {
        json obj = {{"name", item.name}, {"kind", vp::kind_name(item.kind)}, {"tags", item.tag_ids}};
        if (!item.class_name.empty()) obj["class"] = item.class_name;
        obj["c_M_o"] = pose_json(item.c_M_o);
        if (item.w_M_o) obj["w_M_o"] = pose_json(*item.w_M_o);
        obj["reproj_px"] = rounded(item.reprojection_rms_px, 4);
        obj["tracked"] = item.tracked;
        line["objects"].push_back(obj);
      }
    }
    if (json_out) *json_out << line.dump() << '\n';
    if (!json_out || o.json_path != "-") {
      std::string ids;
      for (const auto& ft : tags) {
        ids += " " + std::string(vp::family_name(ft.tag.family)) + ":" + std::to_string(ft.tag.id) +
               (ft.tag.tracked ? "(tracked)" : "");
      }
      if (frames.is_single_image() || !progress) {
        std::cout << source << ": " << tags.size() << " tag" << (tags.size() == 1 ? "" : "s") << ids << '\n';
      } else {
        spdlog::debug("frame {} {}: {} tags{}", frame_index, source, tags.size(), ids);
      }
    }

    if (annotation) {
      cv::Mat out = bgr.clone();
      const int thick = std::max(1, out.cols / 400);
      for (const auto& ft : tags) {
        const cv::Scalar outline = ft.tag.tracked ? cv::Scalar(0, 215, 255) : cv::Scalar(0, 255, 0);
        for (std::size_t k = 0; k < 4; ++k) {
          cv::line(out, to_cv(ft.tag.corners[k]), to_cv(ft.tag.corners[(k + 1) % 4]), outline, thick,
                   cv::LINE_AA);
        }
        cv::circle(out, to_cv(ft.tag.corners[0]), 2 * thick, cv::Scalar(0, 0, 255), cv::FILLED);
        if (ft.tag.pose && cam && ft.size_m) draw_axes(out, *cam, ft.tag.pose->c_M_t, *ft.size_m / 2, thick);
        cv::putText(out, std::to_string(ft.tag.id), to_cv(ft.tag.center) + cv::Point(4 * thick, -4 * thick),
                    cv::FONT_HERSHEY_SIMPLEX, 0.5 * thick, cv::Scalar(255, 0, 255), thick, cv::LINE_AA);
      }
      if (estimate) {
        for (const auto& item : estimate->items) {
          if (item.c_M_o[2][3] <= 0) continue;
          const auto p = project(*cam, item.c_M_o, 0, 0, 0);
          cv::putText(out, item.name, cv::Point(static_cast<int>(p.x), static_cast<int>(p.y)) + cv::Point(6, 16),
                      cv::FONT_HERSHEY_SIMPLEX, 0.5 * thick, cv::Scalar(255, 255, 0), thick, cv::LINE_AA);
        }
      }
      annotation->write(out);
    }
    ++frame_index;
    if (progress) progress->advance(1, std::to_string(detections_total) + " detections");
  }
  if (progress) progress->finish();

  if (json_file) json_file->commit();
  if (annotation) annotation->commit();
  spdlog::info("{} frame{}, {} tag detections{}", frame_index, frame_index == 1 ? "" : "s",
               detections_total, o.track ? ", " + std::to_string(tracked_total) + " tracked" : "");
  return kExitOk;
}

}  // namespace

void add_detect_command(CLI::App& root, CommandBody& body) {
  auto opts = std::make_shared<DetectOptions>();
  auto* cmd = root.add_subcommand(
      "detect", "AprilTags and their poses in an image, a folder of images or a video");
  cmd->add_option("INPUT", opts->input, "image file, folder of images (sorted by name) or video")
      ->required();
  cmd->add_option("--family", opts->families,
                  "tag family, repeatable: 16h5 25h9 36h11 circle21h7 circle49h12 custom48h12 "
                  "standard41h12 standard52h13")
      ->capture_default_str();
  auto* size = cmd->add_option("--tag-size", opts->tag_size_m,
                               "black-square edge of the tags, m (poses need it and intrinsics)");
  cmd->add_option("--camera", opts->camera, "camera file: ViSP XML or OpenCV/ROS YAML");
  cmd->add_option("--intrinsics", opts->intrinsics, "px,py,u0,v0 (pinhole, no distortion)");
  cmd->add_option("--decimate", opts->decimate, "quad decimation (>= 1; 2 is ~3x faster)")
      ->capture_default_str();
  cmd->add_option("--threads", opts->threads, "detector threads")->capture_default_str();
  cmd->add_flag("--refine-corners", opts->refine_corners,
                "sub-pixel edge refinement (better on sharp renders, not on blurred photos)");
  cmd->add_flag("--track", opts->track, "keep undetected tags by KLT tracking (video, folder)");
  cmd->add_option("--max-lost", opts->max_lost, "with --track: frames before a tag is lost")
      ->capture_default_str();
  cmd->add_option("--registry", opts->registry, "scene registry YAML: objects, bins, world tag");
  cmd->add_option("--json", opts->json_path, "JSON Lines output, one object per frame ('-': stdout)");
  cmd->add_option("--annotate", opts->annotate,
                  "annotated output: an image for an image input, .mp4/.avi otherwise");
  cmd->callback([opts, size, &body] {
    opts->tag_size_given = size->count() > 0;
    body = [opts] { return run_detect(*opts); };
  });
}

}  // namespace vbc::app
