// `vbc calibrate intrinsics | extrinsics | hand-eye | bundle`: offline calibration from images.

#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include <spdlog/spdlog.h>

#include "vbc/app/cli/commands.hpp"
#include "vbc/app/cli/progress.hpp"
#include "vbc/app/io/board_file.hpp"
#include "vbc/app/io/calibration_io.hpp"
#include "vbc/app/io/pose_yaml.hpp"
#include "vbc/app/io/camera_file.hpp"
#include "vbc/perception/extrinsic_calibration.hpp"
#include "vbc/perception/hand_eye_calibration.hpp"
#include "vbc/perception/intrinsic_calibration.hpp"
#include "vbc/perception/tag_bundle_calibration.hpp"
#include "vbc/perception/tag_detector.hpp"
#include "vbc/perception/tag_pose.hpp"

namespace vbc::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::unique_ptr<perception::TagDetector> detector_for(perception::TagFamily family) {
  perception::TagDetectorConfig config;
  config.families = {family};
  config.threads = 2;
  return std::make_unique<perception::TagDetector>(config);
}

// The pose of the calibration target in one image: the whole board, or else the single tag
// `tag_id` of edge `tag_size_m`; nullopt when it is not seen.
std::optional<vpHomogeneousMatrix> target_pose(const vpImage<unsigned char>& image,
                                               const std::optional<perception::BoardSpec>& board,
                                               perception::TagDetector* detector, int tag_id,
                                               double tag_size_m, const vpCameraParameters& cam) {
  if (board) {
    if (auto view = perception::detect_board(*board, image, detector)) return perception::estimate_board_pose(*view, cam);
    return std::nullopt;
  }
  for (const auto& d : detector->detect(image)) {
    if (d.id == tag_id) return perception::estimate_tag_pose(d.corners, cam, tag_size_m).c_M_t;
  }
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------
struct IntrinsicsOptions {
  std::string board;
  std::vector<std::string> images;
  fs::path output = "camera.xml";
  std::string distortion = "none";
  std::string format = "visp";
  std::string name = "camera";
  std::string json;
};

int run_intrinsics(const IntrinsicsOptions& o) {
  const auto spec = parse_board_argument(o.board);
  const auto files = expand_image_inputs(o.images);
  auto detector = spec.type == perception::BoardType::kAprilTag ? detector_for(spec.family) : nullptr;
  std::vector<perception::BoardView> views;
  std::vector<std::string> used, rejected;
  unsigned width = 0, height = 0;
  {
    ProgressBar progress("detect board", files.size());
    for (const auto& file : files) {
      const auto image = read_grey_image(file);
      if (width == 0) width = image.getWidth(), height = image.getHeight();
      if (image.getWidth() != width || image.getHeight() != height) {
        throw std::invalid_argument("image '" + file.string() + "' is " + std::to_string(image.getWidth()) + "x" +
                                    std::to_string(image.getHeight()) + ", the others " + std::to_string(width) +
                                    "x" + std::to_string(height) + ": calibrate one camera at one resolution");
      }
      auto view = perception::detect_board(spec, image, detector.get());
      if (view && static_cast<int>(view->size()) >= 8) {
        views.push_back(*view);
        used.push_back(file.string());
      } else {
        rejected.push_back(file.string());
        spdlog::warn("board not found in {}", file.string());
      }
      progress.advance();
    }
  }
  if (views.empty()) {
    throw std::runtime_error("the board was found in none of the " + std::to_string(files.size()) +
                             " images; check --board (type, rows x cols, family, first id) against the printed board");
  }
  perception::IntrinsicCalibrationConfig config;
  config.distortion = o.distortion == "radial" ? perception::DistortionModel::kRadial : perception::DistortionModel::kNone;
  const auto r = perception::calibrate_intrinsics(views, width, height, config);

  CameraFile camera{r.cam, width, height, o.name};
  json report = {{"px", r.cam.get_px()}, {"py", r.cam.get_py()}, {"u0", r.cam.get_u0()}, {"v0", r.cam.get_v0()},
                 {"distortion", o.distortion}, {"reprojection_rms_px", r.reprojection_rms_px},
                 {"images_used", views.size()}, {"images_rejected", rejected},
                 {"std", {{"px", r.px_std}, {"py", r.py_std}, {"u0", r.u0_std}, {"v0", r.v0_std}}},
                 {"image_width", width}, {"image_height", height}, {"points", r.point_count}};
  if (config.distortion == perception::DistortionModel::kRadial) {
    report["kud"] = r.cam.get_kud();
    report["kdu"] = r.cam.get_kdu();
    report["std"]["kud"] = r.kud_std;
  }
  json per_image = json::array();
  for (std::size_t i = 0; i < used.size(); ++i) per_image.push_back({{"image", used[i]}, {"rms_px", r.view_rms_px[i]}});
  report["per_image"] = per_image;

  if (o.format == "opencv") {
    const auto cv = perception::calibrate_intrinsics_opencv(views, width, height, config.distortion, r.cam);
    save_camera_yaml(o.output, o.name, width, height, cv.camera_matrix, cv.distortion);
    report["opencv"] = {{"camera_matrix", {cv.camera_matrix(0, 0), cv.camera_matrix(1, 1), cv.camera_matrix(0, 2), cv.camera_matrix(1, 2)}},
                        {"distortion", {cv.distortion[0], cv.distortion[1], cv.distortion[2], cv.distortion[3], cv.distortion[4]}},
                        {"reprojection_rms_px", cv.reprojection_rms_px}};
  } else {
    save_camera_xml(o.output, camera);
  }
  report["output"] = o.output.string();
  if (!o.json.empty()) write_json_report(report, o.json);
  if (o.json != "-") {
    std::printf("intrinsics from %zu of %zu images (%zu points), written to %s\n", views.size(), files.size(),
                r.point_count, o.output.c_str());
    std::printf("  px %.3f +/- %.3f   py %.3f +/- %.3f\n  u0 %.3f +/- %.3f   v0 %.3f +/- %.3f\n", r.cam.get_px(),
                r.px_std, r.cam.get_py(), r.py_std, r.cam.get_u0(), r.u0_std, r.cam.get_v0(), r.v0_std);
    if (config.distortion == perception::DistortionModel::kRadial) {
      std::printf("  kud %.6f +/- %.6f   kdu %.6f\n", r.cam.get_kud(), r.kud_std, r.cam.get_kdu());
    }
    std::printf("  reprojection RMS %.3f px\n", r.reprojection_rms_px);
    for (std::size_t i = 0; i < used.size(); ++i) std::printf("    %-40s %.3f px\n", used[i].c_str(), r.view_rms_px[i]);
    for (const auto& f : rejected) std::printf("  rejected (board not found): %s\n", f.c_str());
  }
  return kExitOk;
}

// ---------------------------------------------------------------------------------------------
struct ExtrinsicsOptions {
  fs::path camera;
  int reference_tag = -1;
  double tag_size_m = 0;
  std::string family = "36h11";
  std::string board;
  std::vector<std::string> images;
  fs::path output = "scene_camera.yaml";
  std::string json;
};

int run_extrinsics(const ExtrinsicsOptions& o) {
  const auto camera = load_camera_file(o.camera);
  std::optional<perception::BoardSpec> board;
  if (!o.board.empty()) {
    board = parse_board_argument(o.board);
  } else if (o.reference_tag < 0 || !(o.tag_size_m > 0)) {
    throw std::invalid_argument("give --reference-tag ID and --tag-size M (> 0), or --board SPEC");
  }
  const auto family = board ? board->family : perception::parse_tag_family(o.family);
  auto detector = (!board || board->type == perception::BoardType::kAprilTag) ? detector_for(family) : nullptr;
  const auto files = expand_image_inputs(o.images);
  std::vector<vpHomogeneousMatrix> s_M_w;
  std::vector<std::string> used, rejected;
  {
    ProgressBar progress("detect reference", files.size());
    for (const auto& file : files) {
      const auto pose = target_pose(read_grey_image(file), board, detector.get(), o.reference_tag,
                                    o.tag_size_m, camera.cam);
      if (pose) {
        s_M_w.push_back(*pose);
        used.push_back(file.string());
      } else {
        rejected.push_back(file.string());
      }
      progress.advance();
    }
  }
  if (s_M_w.empty()) {
    throw std::runtime_error("the world reference (" + (board ? std::string("board") : "tag " + std::to_string(o.reference_tag)) +
                             ") was found in none of the " + std::to_string(files.size()) + " images");
  }
  const auto r = perception::calibrate_extrinsics(s_M_w);
  YAML::Emitter out;
  out.SetDoublePrecision(10);
  out << YAML::BeginMap;
  out << YAML::Key << "camera" << YAML::Value << o.camera.string();
  out << YAML::Key << "w_M_s" << YAML::Value;
  emit_pose_yaml(out, r.w_M_s);
  out << YAML::Key << "spread" << YAML::Value << YAML::BeginMap << YAML::Key << "translation_m" << YAML::Value
      << r.statistics.translation_std_m << YAML::Key << "rotation_rad" << YAML::Value << r.statistics.rotation_std_rad
      << YAML::EndMap;
  out << YAML::Key << "images_used" << YAML::Value << r.statistics.inlier_count;
  out << YAML::EndMap;
  write_yaml_file(out, o.output);
  json outliers = json::array();
  for (std::size_t i = 0; i < used.size(); ++i) {
    if (!r.statistics.inlier[i]) outliers.push_back(used[i]);
  }
  const json report = {{"w_M_s", pose_json(r.w_M_s)},
                       {"spread", {{"translation_m", r.statistics.translation_std_m}, {"rotation_rad", r.statistics.rotation_std_rad}}},
                       {"images_used", r.statistics.inlier_count}, {"images_outliers", outliers},
                       {"images_rejected", rejected}, {"output", o.output.string()}};
  if (!o.json.empty()) write_json_report(report, o.json);
  if (o.json != "-") {
    const auto t = r.w_M_s.getTranslationVector();
    std::printf("scene camera in the world: t = (%.4f, %.4f, %.4f) m, spread %.2f mm / %.3f deg over %zu images (%zu outliers, %zu without the reference)\nwritten to %s\n",
                t[0], t[1], t[2], 1000 * r.statistics.translation_std_m, vpMath::deg(r.statistics.rotation_std_rad),
                r.statistics.inlier_count, outliers.size(), rejected.size(), o.output.c_str());
  }
  return kExitOk;
}

// ---------------------------------------------------------------------------------------------
struct HandEyeOptions {
  fs::path stations;
  std::string setup = "eye-in-hand";
  fs::path camera;
  int tag_id = -1;
  double tag_size_m = 0;
  std::string family = "36h11";
  std::string board;
  fs::path output = "hand_eye.yaml";
  std::string json;
};

int run_hand_eye(const HandEyeOptions& o) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(o.stations.string());
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument("cannot read stations file '" + o.stations.string() + "': " + e.what());
  }
  const auto list = root["stations"] ? root["stations"] : root;
  if (!list.IsSequence() || list.size() == 0) {
    throw std::invalid_argument(o.stations.string() + ": expected a list 'stations' of {b_M_e, c_M_t | image}");
  }
  std::optional<CameraFile> camera;
  std::optional<perception::BoardSpec> board;
  std::unique_ptr<perception::TagDetector> detector;
  std::vector<perception::HandEyeStation> stations;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string where = o.stations.string() + ": station " + std::to_string(i);
    perception::HandEyeStation s;
    s.b_M_e = parse_pose_yaml(list[i]["b_M_e"], where + " b_M_e");
    if (list[i]["c_M_t"]) {
      s.c_M_t = parse_pose_yaml(list[i]["c_M_t"], where + " c_M_t");
    } else if (list[i]["image"]) {
      if (!camera) {
        if (o.camera.empty()) throw std::invalid_argument(where + " names an image: give --camera FILE");
        camera = load_camera_file(o.camera);
        if (!o.board.empty()) board = parse_board_argument(o.board);
        else if (o.tag_id < 0 || !(o.tag_size_m > 0)) throw std::invalid_argument("image stations need --board SPEC, or --tag-id and --tag-size");
        detector = detector_for(board ? board->family : perception::parse_tag_family(o.family));
      }
      fs::path image_path = list[i]["image"].as<std::string>();
      if (image_path.is_relative()) image_path = o.stations.parent_path() / image_path;
      const auto pose = target_pose(read_grey_image(image_path), board, detector.get(), o.tag_id,
                                    o.tag_size_m, camera->cam);
      if (!pose) throw std::runtime_error(where + ": the board is not found in '" + image_path.string() + "'");
      s.c_M_t = *pose;
    } else {
      throw std::invalid_argument(where + ": needs 'c_M_t' or 'image'");
    }
    stations.push_back(s);
  }
  const bool in_hand = o.setup == "eye-in-hand";
  const auto r = perception::calibrate_hand_eye(stations, in_hand ? perception::HandEyeSetup::kEyeInHand
                                                                  : perception::HandEyeSetup::kEyeToHand);
  const char* key = in_hand ? "e_M_c" : "b_M_s";
  YAML::Emitter out;
  out.SetDoublePrecision(10);
  out << YAML::BeginMap << YAML::Key << key << YAML::Value;
  emit_pose_yaml(out, r.solution);
  out << YAML::Key << (in_hand ? "b_M_t" : "e_M_t") << YAML::Value;
  emit_pose_yaml(out, r.board_pose);
  out << YAML::Key << "residual_rms" << YAML::Value << YAML::BeginMap << YAML::Key << "translation_m" << YAML::Value
      << r.translation_rms_m << YAML::Key << "rotation_rad" << YAML::Value << r.rotation_rms_rad << YAML::EndMap;
  out << YAML::EndMap;
  write_yaml_file(out, o.output);
  json residuals = json::array();
  for (std::size_t i = 0; i < stations.size(); ++i) {
    residuals.push_back({{"station", i}, {"translation_m", r.translation_residual_m[i]}, {"rotation_rad", r.rotation_residual_rad[i]}});
  }
  const json report = {{key, pose_json(r.solution)}, {"stations", residuals},
                       {"residual_rms", {{"translation_m", r.translation_rms_m}, {"rotation_rad", r.rotation_rms_rad}}},
                       {"output", o.output.string()}};
  if (!o.json.empty()) write_json_report(report, o.json);
  if (o.json != "-") {
    const auto t = r.solution.getTranslationVector();
    std::printf("%s: t = (%.4f, %.4f, %.4f) m; loop residual RMS %.2f mm / %.3f deg over %zu stations\nwritten to %s\n", key,
                t[0], t[1], t[2], 1000 * r.translation_rms_m, vpMath::deg(r.rotation_rms_rad), stations.size(), o.output.c_str());
    for (std::size_t i = 0; i < stations.size(); ++i) {
      std::printf("  station %2zu: %.2f mm, %.3f deg\n", i, 1000 * r.translation_residual_m[i], vpMath::deg(r.rotation_residual_rad[i]));
    }
  }
  return kExitOk;
}

// ---------------------------------------------------------------------------------------------
struct BundleOptions {
  fs::path camera;
  int master_tag = -1;
  double tag_size_m = 0;
  std::string family = "36h11";
  std::string name = "bundle";
  std::vector<std::string> images;
  fs::path output = "bundle.yaml";
  std::string json;
};

int run_bundle(const BundleOptions& o) {
  const auto camera = load_camera_file(o.camera);
  if (!(o.tag_size_m > 0)) throw std::invalid_argument("--tag-size must be > 0");
  const auto family = perception::parse_tag_family(o.family);
  auto detector = detector_for(family);
  const auto files = expand_image_inputs(o.images);
  std::vector<std::vector<perception::TagDetection>> detections;
  {
    ProgressBar progress("detect tags", files.size());
    for (const auto& file : files) {
      detections.push_back(detector->detect(read_grey_image(file)));
      progress.advance();
    }
  }
  const auto r = perception::calibrate_tag_bundle(detections, camera.cam, o.tag_size_m, o.master_tag);
  // A scene registry with one object whose frame is the master tag's frame: each tag's
  // t_M_o is the inverse of its pose in the master frame.
  YAML::Emitter out;
  out.SetDoublePrecision(10);
  out << YAML::Comment("tag bundle calibrated by vbc calibrate bundle; object frame = master tag " +
                       std::to_string(o.master_tag) + " frame");
  out << YAML::BeginMap << YAML::Key << "objects" << YAML::Value << YAML::BeginSeq;
  out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << o.name;
  out << YAML::Key << "tags" << YAML::Value << YAML::BeginSeq;
  for (const auto& [id, m_M_t] : r.m_M_t) {
    out << YAML::BeginMap << YAML::Key << "id" << YAML::Value << id;
    out << YAML::Key << "family" << YAML::Value << std::string(perception::family_name(family));
    out << YAML::Key << "size" << YAML::Value << o.tag_size_m;
    out << YAML::Key << "t_M_o" << YAML::Value;
    emit_pose_yaml(out, m_M_t.inverse());
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap << YAML::EndSeq << YAML::EndMap;
  write_yaml_file(out, o.output);
  json tags = json::array();
  for (const auto& [id, m_M_t] : r.m_M_t) tags.push_back({{"id", id}, {"m_M_t", pose_json(m_M_t)}, {"views", r.views_per_tag.at(id)}});
  const json report = {{"master_tag", o.master_tag}, {"tags", tags}, {"initial_rms_px", r.initial_rms_px},
                       {"reprojection_rms_px", r.rms_px}, {"images_used", r.c_M_m.size()}, {"output", o.output.string()}};
  if (!o.json.empty()) write_json_report(report, o.json);
  if (o.json != "-") {
    std::printf("bundle of %zu tags in the frame of tag %d from %zu images: reprojection RMS %.3f px (%.3f before refinement)\nwritten to %s\n",
                r.m_M_t.size(), o.master_tag, r.c_M_m.size(), r.rms_px, r.initial_rms_px, o.output.c_str());
  }
  return kExitOk;
}

}  // namespace

void add_calibrate_command(CLI::App& root, CommandBody& body) {
  auto* cal = root.add_subcommand("calibrate", "Offline calibration: intrinsics, extrinsics, hand-eye, tag bundles");
  cal->require_subcommand(1);

  auto in = std::make_shared<IntrinsicsOptions>();
  auto* c = cal->add_subcommand("intrinsics", "Camera intrinsics from images of a board");
  c->add_option("--board", in->board, "board YAML, apriltag:FILE.yaml, chessboard:COLSxROWS:SQUARE or circles:COLSxROWS:SPACING")->required();
  c->add_option("images", in->images, "images or folders of images")->required();
  c->add_option("-o,--output", in->output, "camera file to write")->capture_default_str();
  c->add_option("--distortion", in->distortion, "none, or radial (ViSP kud/kdu; OpenCV k1..k3)")->check(CLI::IsMember({"none", "radial"}))->capture_default_str();
  c->add_option("--format", in->format, "visp (XML) or opencv (ROS/OpenCV YAML)")->check(CLI::IsMember({"visp", "opencv"}))->capture_default_str();
  c->add_option("--name", in->name, "camera name in the file")->capture_default_str();
  c->add_option("--json", in->json, "write the report as JSON to FILE ('-' for stdout)");
  c->callback([in, &body] { body = [in] { return run_intrinsics(*in); }; });

  auto ex = std::make_shared<ExtrinsicsOptions>();
  c = cal->add_subcommand("extrinsics", "Pose w_M_s of a fixed camera in the world (table) frame");
  c->add_option("--camera", ex->camera, "camera file (ViSP XML or ROS YAML)")->required();
  c->add_option("--reference-tag", ex->reference_tag, "id of the tag that defines the world frame");
  c->add_option("--tag-size", ex->tag_size_m, "black-square edge of the reference tag, m");
  c->add_option("--family", ex->family, "tag family")->capture_default_str();
  c->add_option("--board", ex->board, "a board that defines the world frame, instead of one tag");
  c->add_option("images", ex->images, "images or folders of images")->required();
  c->add_option("-o,--output", ex->output, "YAML to write")->capture_default_str();
  c->add_option("--json", ex->json, "write the report as JSON to FILE ('-' for stdout)");
  c->callback([ex, &body] { body = [ex] { return run_extrinsics(*ex); }; });

  auto he = std::make_shared<HandEyeOptions>();
  c = cal->add_subcommand("hand-eye", "e_M_c of a wrist camera, or b_M_s of a fixed camera seeing a board on the flange");
  c->add_option("--stations", he->stations, "YAML list of stations {b_M_e: {t, tu}, c_M_t: {t, tu} | image: PATH}")->required();
  c->add_option("--setup", he->setup, "eye-in-hand or eye-to-hand")->check(CLI::IsMember({"eye-in-hand", "eye-to-hand"}))->capture_default_str();
  c->add_option("--camera", he->camera, "camera file, for image stations");
  c->add_option("--board", he->board, "board seen in image stations");
  c->add_option("--tag-id", he->tag_id, "single tag seen in image stations (with --tag-size)");
  c->add_option("--tag-size", he->tag_size_m, "black-square edge of that tag, m");
  c->add_option("--family", he->family, "tag family")->capture_default_str();
  c->add_option("-o,--output", he->output, "YAML to write")->capture_default_str();
  c->add_option("--json", he->json, "write the report as JSON to FILE ('-' for stdout)");
  c->callback([he, &body] { body = [he] { return run_hand_eye(*he); }; });

  auto bu = std::make_shared<BundleOptions>();
  c = cal->add_subcommand("bundle", "Relative poses of several tags on one object, as a scene registry");
  c->add_option("--camera", bu->camera, "camera file (ViSP XML or ROS YAML)")->required();
  c->add_option("--master-tag", bu->master_tag, "id of the tag whose frame is the object frame")->required();
  c->add_option("--tag-size", bu->tag_size_m, "black-square edge of the tags, m")->required();
  c->add_option("--family", bu->family, "tag family")->capture_default_str();
  c->add_option("--name", bu->name, "object name in the registry")->capture_default_str();
  c->add_option("images", bu->images, "images or folders of images")->required();
  c->add_option("-o,--output", bu->output, "registry YAML to write")->capture_default_str();
  c->add_option("--json", bu->json, "write the report as JSON to FILE ('-' for stdout)");
  c->callback([bu, &body] { body = [bu] { return run_bundle(*bu); }; });
}

}  // namespace vbc::app
