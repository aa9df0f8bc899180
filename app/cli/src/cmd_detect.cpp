// `vbc detect INPUT`: AprilTags (and, with a registry, objects and bins) in an image, a folder
// of images or a video; JSON Lines out, annotated image or video out.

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

#include "vbc/app/cli/commands.hpp"
#include "vbc/app/cli/progress.hpp"
#include "vbc/app/io/annotate.hpp"
#include "vbc/app/io/annotation_writer.hpp"
#include "vbc/app/io/camera_file.hpp"
#include "vbc/app/io/frame_source.hpp"
#include "vbc/app/io/registry_file.hpp"
#include "vbc/common/atomic_file.hpp"
#include "vbc/perception/scene_estimator.hpp"
#include "vbc/perception/tag_detector.hpp"
#include "vbc/perception/tag_pose.hpp"
#include "vbc/perception/tag_tracker.hpp"

namespace vbc::app {
namespace {

namespace fs = std::filesystem;
namespace vp = vbc::perception;
using json = nlohmann::ordered_json;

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
  std::unique_ptr<common::AtomicFile> json_file;
  if (!o.json_path.empty() && o.json_path != "-") json_file = std::make_unique<common::AtomicFile>(o.json_path);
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
  cv::Mat bgr;
  std::string source;
  std::size_t frame_index = 0, detections_total = 0, tracked_total = 0;
  std::vector<vpImagePoint> no_points;
  while (frames.next(&bgr, &source)) {
    if (camera) check_frame_size(bgr, camera->width, camera->height, frame_index, source);
    const vpImage<unsigned char> image = to_grey(bgr);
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
      const int thick = line_thickness(out);
      for (const auto& ft : tags) {
        draw_tag(out, ft.tag, cam ? &*cam : nullptr, ft.size_m.value_or(0.0), thick);
      }
      if (estimate) {
        for (const auto& item : estimate->items) {
          if (item.c_M_o[2][3] <= 0) continue;
          const auto p = project_point(*cam, item.c_M_o, 0, 0, 0);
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
