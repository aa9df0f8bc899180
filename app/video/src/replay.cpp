#include "vbc/app/video/replay.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <visp3/core/vpImageConvert.h>
#include <visp3/core/vpPoseVector.h>

#include "vbc/app/io/camera_file.hpp"
#include "vbc/app/io/frame_source.hpp"
#include "vbc/app/io/registry_file.hpp"
#include "vbc/app/io/scene_sampling.hpp"
#include "vbc/app/loop/object_roi.hpp"
#include "vbc/app/video/demo_model.hpp"
#include "vbc/app/video/demo_scene.hpp"
#include "vbc/common/atomic_file.hpp"
#include "vbc/control/phase.hpp"
#include "vbc/control/pick_place_skill.hpp"
#include "vbc/perception/scene_estimator.hpp"
#include "vbc/perception/tag_detector.hpp"
#include "vbc/perception/tag_tracker.hpp"
#include "vbc/policy/phase_filter.hpp"
#include "vbc/sim/world.hpp"

namespace vbc::app {

namespace {

namespace fs = std::filesystem;
namespace vp = vbc::perception;
using json = nlohmann::ordered_json;
using control::Phase;

double r6(double v) { return std::round(v * 1e6) / 1e6; }

json vec_json(const vpColVector& v) {
  json a = json::array();
  for (unsigned i = 0; i < v.size(); ++i) a.push_back(r6(v[i]));
  return a;
}

json pose_json(const vpHomogeneousMatrix& M) {
  const vpPoseVector p(M);
  return {{"t", {r6(p[0]), r6(p[1]), r6(p[2])}}, {"tu", {r6(p[3]), r6(p[4]), r6(p[5])}}};
}

bool held_phase(Phase p) { return p >= Phase::kLift && p <= Phase::kRelease; }

}  // namespace

ReplaySummary run_replay(const ReplayOptions& o) {
  const Scenario scenario = load_scenario(o.scenario.string());
  CameraFile camera = load_camera_file(o.camera);
  check_camera(camera, o.camera.string());
  const vp::SceneRegistry registry = load_registry_file(o.scene);
  const SceneMatch match = match_scene(registry, scenario, o.scene.string());
  std::string note;
  std::optional<policy::PolicyModel> model = load_demo_model(o.model, o.model_given, scenario, match, &note);
  const sim::SimConfig& cell = scenario.sim;

  // The arm's fixed geometry (camera and TCP on the flange) from the scenario's URDF.
  vpHomogeneousMatrix e_M_c, e_M_tcp;
  {
    sim::World world(sample_episode(scenario, 0));
    e_M_c = world.arm().e_M_c();
    e_M_tcp = world.w_M_e().inverse() * world.w_M_tcp();
  }
  control::SkillConfig sc;
  sc.servo.period = 1.0 / scenario.control_rate;
  control::PickPlaceSkill skill(sc, camera.cam, e_M_c, e_M_tcp);
  const vpHomogeneousMatrix c_M_tcp = e_M_c.inverse() * e_M_tcp;
  // Free-flying camera: joints = the camera twist.
  vpMatrix identity(6, 6);
  identity.eye();

  vp::TagDetectorConfig dc;
  dc.families.clear();
  for (const auto& item : registry.items) {
    for (const auto& t : item.tags) {
      if (std::find(dc.families.begin(), dc.families.end(), t.family) == dc.families.end()) dc.families.push_back(t.family);
    }
  }
  vp::TagDetector detector(dc);
  const auto tag_size = [&](vp::TagFamily f, int id) -> std::optional<double> {
    if (const auto* m = registry.find_tag(f, id)) return m->size_m;
    if (registry.world_tag && registry.world_tag->family == f && registry.world_tag->id == id) return registry.world_tag->size_m;
    return std::nullopt;
  };
  vp::TagTrackerConfig tc;
  tc.max_lost_frames = 0;
  vp::TagTracker tracker(tc, camera.cam, tag_size);
  vp::SceneEstimator estimator(registry, camera.cam);

  int object_head = -1, action_head = -1;
  std::vector<std::string> classes;
  std::unique_ptr<policy::PhaseFilter> filter;
  if (model) {
    for (std::size_t h = 0; h < model->info().heads.size(); ++h) {
      if (model->info().heads[h].name == "object") object_head = int(h);
      if (model->info().heads[h].name == "action") action_head = int(h);
    }
    classes = model->info().heads[std::size_t(object_head)].classes;
    filter = std::make_unique<policy::PhaseFilter>(control::kPhaseCount);
  }

  std::unique_ptr<common::AtomicFile> file;
  if (o.out != "-") {
    if (o.out.has_parent_path()) fs::create_directories(o.out.parent_path());
    file = std::make_unique<common::AtomicFile>(o.out);
  }
  std::ostream& out = file ? file->stream() : std::cout;
  FrameSource frames(o.video);
  const auto bar = start_progress(o.progress, "replay", frames.total());
  cv::Mat bgr;
  std::string source;
  std::size_t frame = 0, with_tags = 0, with_command = 0;
  std::optional<std::size_t> target;  // index into match.objects
  int phase = -1;  // filtered phase index, -1: unknown
  std::optional<std::pair<std::size_t, Phase>> servo_key;
  std::unique_ptr<control::VisualServo> servo;
  while (frames.next(&bgr, &source)) {
    const double t = double(frame) / frames.fps();
    check_frame_size(bgr, camera.width, camera.height, frame, o.video.string());
    const vpImage<unsigned char> image = to_grey(bgr);
    const vp::TrackerFrame tracked = tracker.update(image, detector.detect(image));
    std::vector<vp::TagObservation> observations;
    json tags = json::array();
    for (const vp::TrackedTag& tag : tracked.tags) {
      tags.push_back(std::string(vp::family_name(tag.family)) + ":" + std::to_string(tag.id));
      if (tag.pose) observations.push_back({tag.family, tag.id, tag.corners, tag.pose->c_M_t, tag.pose->reprojection_rms_px, false});
    }
    with_tags += tracked.tags.empty() ? 0 : 1;
    const vp::SceneEstimate estimate = estimator.estimate(observations);

    // Objects seen, their classes; the target and its phase.
    struct Seen {
      std::size_t k;
      vpHomogeneousMatrix c_M_o;
      std::string cls, source;
      std::vector<float> action;
    };
    std::vector<Seen> seen;
    std::optional<vpHomogeneousMatrix> bin_tag_pose;
    for (const vp::ItemEstimate& item : estimate.items) {
      for (std::size_t k = 0; k < match.objects.size(); ++k) {
        if (registry.items[match.objects[k].registry].name != item.name) continue;
        const sim::ObjectConfig& oc = cell.objects[match.objects[k].scenario];
        seen.push_back({k, item.c_M_o, oc.class_name, "scene file", {}});
      }
    }
    if (model) {
      std::vector<cv::Mat> crops;
      std::vector<std::size_t> of;
      for (std::size_t n = 0; n < seen.size(); ++n) {
        const vpHomogeneousMatrix o_M_t = registry.items[match.objects[seen[n].k].registry].tags.front().t_M_o.inverse();
        const std::optional<ObjectWindow> window = window_of_roi(model->info().roi);
        const cv::Rect roi =
            window ? project_tag_window(estimate.c_M_w, seen[n].c_M_o * o_M_t, camera.cam, bgr.size(), *window)
                : project_object_box(cell.objects[match.objects[seen[n].k].scenario], seen[n].c_M_o, camera.cam, bgr.size());
        if (roi.area() <= 0) continue;
        crops.push_back(model->crop(bgr, roi));
        of.push_back(n);
      }
      if (!crops.empty()) {
        const auto heads = model->predict(crops);
        for (std::size_t i = 0; i < of.size(); ++i) {
          const cv::Mat& p = heads[std::size_t(object_head)];
          int best = 0;
          for (int c = 1; c < p.cols; ++c) best = p.at<float>(int(i), c) > p.at<float>(int(i), best) ? c : best;
          seen[of[i]].cls = classes[std::size_t(best)];
          seen[of[i]].source = "model";
          const cv::Mat& a = heads[std::size_t(action_head)];
          seen[of[i]].action.assign(a.ptr<float>(int(i)), a.ptr<float>(int(i)) + a.cols);
        }
      }
    }
    if (!(target && phase >= 0 && held_phase(Phase(phase)))) {
      double best = 1e18;
      std::optional<std::size_t> next;
      for (const Seen& s : seen) {
        const double x = s.c_M_o[0][3] / s.c_M_o[2][3], y = s.c_M_o[1][3] / s.c_M_o[2][3];
        if (x * x + y * y < best) {
          best = x * x + y * y;
          next = s.k;
        }
      }
      if (next && next != target && filter) filter->reset();
      if (next) target = next;
    }
    const Seen* ts = nullptr;
    for (const Seen& s : seen) ts = target && s.k == *target ? &s : ts;
    if (filter && ts && !ts->action.empty()) phase = int(filter->update(ts->action));

    json decision = {{"target", nullptr}, {"phase", phase >= 0 ? json(std::string(control::kPhaseNames[std::size_t(phase)])) : json(nullptr)},
                     {"phase_source", model ? "model (PhaseFilter)" : "none (no model)"}};
    json command = {{"kind", "none"}, {"v_c", nullptr}, {"gripper", sc.gripper_open}};
    if (target) {
      const sim::ObjectConfig& oc = cell.objects[match.objects[*target].scenario];
      const std::string cls = ts ? ts->cls : oc.class_name;
      const sim::BinConfig* bin = nullptr;
      for (const auto& b : cell.bins) {
        if (!bin && std::find(b.classes.begin(), b.classes.end(), cls) != b.classes.end()) bin = &b;
      }
      decision["target"] = oc.name;
      decision["class"] = cls;
      decision["bin"] = bin ? json(bin->name) : json(nullptr);
      const Phase p = phase >= 0 ? Phase(phase) : Phase::kPreGrasp;
      const bool closed = p >= Phase::kGrasp && p <= Phase::kPlace;
      command["gripper"] = closed ? sc.gripper_closed : sc.gripper_open;
      // The tag to servo on and the TCP height above it, for the servo phases.
      const vp::TagObservation* tag = nullptr;
      double height = 0, size = 0;
      const sim::TagConfig& want = p == Phase::kTransport && bin ? bin->tag : oc.tag;
      for (const auto& ob : observations) {
        if (ob.id == want.id && ob.family == vp::parse_tag_family(want.family)) tag = &ob;
      }
      if (p == Phase::kApproach) height = sc.approach_height;
      if (p == Phase::kPreGrasp) height = sc.pre_grasp_height;
      if (p == Phase::kTransport) height = sc.transport_height;
      size = want.size;
      if (height > 0) {
        if (!tag) {
          command["kind"] = "hold";
          command["reason"] = "tag " + want.family + ":" + std::to_string(want.id) + " not seen";
        } else {
          const std::pair<std::size_t, Phase> key{*target, p};
          if (!servo || servo_key != key) {
            control::ServoConfig c = sc.servo;
            c.tag_size = size;
            servo = std::make_unique<control::VisualServo>(c, camera.cam);
            servo->set_target(skill.desired_tag_pose(height, vpHomogeneousMatrix(),
                                                     p == Phase::kTransport ? 0.0 : sim::grasp_yaw(oc)));
            servo_key = key;
          }
          control::ServoInput in;
          in.corners_px = tag->corners;
          in.c_M_t = tag->c_M_t;
          in.e_J_e = identity;
          const control::ServoResult r = servo->tick(in);
          command["kind"] = "servo";
          command["servo_status"] = std::string(control::status_name(r.status));
          command["v_c"] = vec_json(r.v_c.size() == 6 ? r.v_c : r.qdot);
          command["feature_error"] = r6(r.feature_error);
        }
      } else if (p == Phase::kGrasp || p == Phase::kRelease) {
        command["kind"] = "gripper";
        command["v_c"] = vec_json(vpColVector(6, 0.0));
      } else {
        // Straight move along the TCP's approach axis (its z), expressed in the camera frame.
        const double sign = (p == Phase::kDescend || p == Phase::kPlace) ? 1.0 : -1.0;
        vpColVector v(6, 0.0);
        for (unsigned i = 0; i < 3; ++i) v[i] = sign * sc.move_speed * c_M_tcp[i][2];
        command["kind"] = "move";
        command["v_c"] = vec_json(v);
      }
      with_command += command["v_c"].is_null() ? 0 : 1;
    }
    json objects = json::array();
    for (const Seen& s : seen) {
      objects.push_back({{"object", cell.objects[match.objects[s.k].scenario].name}, {"class", s.cls},
                         {"class_source", s.source}, {"c_M_o", pose_json(s.c_M_o)}});
    }
    out << json{{"frame", frame}, {"t", std::round(t * 1e4) / 1e4}, {"tags", tags}, {"objects", objects},
                {"decision", decision}, {"command", command}}.dump()
        << '\n';
    ++frame;
    bar->advance(1);
  }
  bar->finish();
  if (with_tags == 0) {
    throw std::invalid_argument("no AprilTag of the scene file's families in any of the " + std::to_string(frame) +
                                " frames of '" + o.video.string() + "': nothing to decide on");
  }
  if (file) file->commit();
  return {frame, with_tags, with_command, note};
}

}  // namespace vbc::app
