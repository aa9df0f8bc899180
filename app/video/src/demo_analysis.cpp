#include "vbc/app/video/demo_analysis.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>

#include <opencv2/imgproc.hpp>
#include <visp3/core/vpImageConvert.h>

#include "vbc/app/io/annotate.hpp"
#include "vbc/app/io/annotation_writer.hpp"
#include "vbc/app/io/frame_source.hpp"
#include "vbc/app/io/scenario_registry.hpp"
#include "vbc/app/loop/object_roi.hpp"
#include "vbc/app/video/held_object_tracker.hpp"
#include "vbc/app/video/phase_segmentation.hpp"
#include "vbc/control/phase.hpp"
#include "vbc/perception/scene_estimator.hpp"
#include "vbc/perception/tag_detector.hpp"
#include "vbc/perception/tag_tracker.hpp"
#include "vbc/policy/phase_filter.hpp"

namespace vbc::app {

namespace {

namespace fs = std::filesystem;
namespace vp = vbc::perception;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The start pose from the first sightings: median position, the yaw of the sighting nearest it.
vpHomogeneousMatrix start_pose(const std::vector<vpHomogeneousMatrix>& seen) {
  std::vector<double> x, y, z;
  for (const auto& M : seen) {
    x.push_back(M[0][3]);
    y.push_back(M[1][3]);
    z.push_back(M[2][3]);
  }
  const double mx = median(x), my = median(y), mz = median(z);
  std::size_t best = 0;
  for (std::size_t i = 1; i < seen.size(); ++i) {
    if (std::hypot(x[i] - mx, y[i] - my) < std::hypot(x[best] - mx, y[best] - my)) best = i;
  }
  const double yaw = std::atan2(seen[best][1][0], seen[best][0][0]);
  return vpHomogeneousMatrix(mx, my, mz, 0, 0, yaw);
}

// The pose of an object resting upright on the table, from its tag seen in a fixed camera: the
// ray through the tag's centre (whose direction a small tag's pose gives far better than its
// depth) meets the plane of the tag's height when resting; yaw from the pose.
vpHomogeneousMatrix on_table(const vpHomogeneousMatrix& c_M_w, const vpHomogeneousMatrix& c_M_o,
                             const vpHomogeneousMatrix& o_M_t, double rest_z) {
  const vpHomogeneousMatrix w_M_c = c_M_w.inverse();
  const vpHomogeneousMatrix w_M_o = w_M_c * c_M_o;
  const vpHomogeneousMatrix c_M_t = c_M_o * o_M_t;
  const double tag_z = rest_z + o_M_t[2][3];
  double d[3];
  for (int i = 0; i < 3; ++i) d[i] = w_M_c[i][0] * c_M_t[0][3] + w_M_c[i][1] * c_M_t[1][3] + w_M_c[i][2] * c_M_t[2][3];
  if (std::fabs(d[2]) < 1e-9) return w_M_o;  // ray parallel to the table: keep the pose
  const double s = (tag_z - w_M_c[2][3]) / d[2];
  if (!(s > 0)) return w_M_o;
  const double x = w_M_c[0][3] + s * d[0] - (w_M_o[0][2] * o_M_t[2][3]);
  const double y = w_M_c[1][3] + s * d[1] - (w_M_o[1][2] * o_M_t[2][3]);
  return vpHomogeneousMatrix(x, y, rest_z, 0, 0, std::atan2(w_M_o[1][0], w_M_o[0][0]));
}

int head_index(const policy::ModelInfo& info, const std::string& name) {
  for (std::size_t h = 0; h < info.heads.size(); ++h) {
    if (info.heads[h].name == name) return static_cast<int>(h);
  }
  return -1;
}

// The class is voted while the object rests where it started, as the demonstrations the model
// learned from show it before it is handled (in a bin, among its walls, it looks otherwise).
bool at_start(const ObjectTrack& track, int frame) {
  if (track.points.empty() || track.points.back().frame != frame) return true;  // no world pose
  const auto& a = track.points.front();
  const auto& b = track.points.back();
  return std::hypot(b.x - a.x, b.y - a.y) < 0.015;
}

// What the annotated video draws on one frame, kept until the phases of the whole video are
// decoded (the second pass draws them).
struct FrameOverlay {
  std::vector<vp::TrackedTag> tags;
  std::optional<vpHomogeneousMatrix> c_M_w;
  std::vector<std::pair<std::string, vpHomogeneousMatrix>> items;  // (registry name, c_M_o)
  std::vector<bool> seen;                                          // per object
  std::vector<std::optional<vpHomogeneousMatrix>> hidden_at;       // c_M_t of the last sighting
  std::vector<std::optional<cv::Rect>> followed;                   // the held object's window
  std::vector<std::string> classes;                                // per object, as classified then
};

}  // namespace

void DemoAnalysisConfig::validate() const {
  if (start_frames < 1) {
    throw std::invalid_argument("DemoAnalysisConfig::start_frames = " + std::to_string(start_frames) +
                                ". Violated constraint: start_frames >= 1");
  }
  if (!(hidden_window_s >= 0)) {
    throw std::invalid_argument("DemoAnalysisConfig::hidden_window_s = " + std::to_string(hidden_window_s) +
                                ". Violated constraint: hidden_window_s >= 0");
  }
  if (!(quad_decimate >= 1)) {
    throw std::invalid_argument("DemoAnalysisConfig::quad_decimate = " + std::to_string(quad_decimate) +
                                ". Violated constraint: quad_decimate >= 1");
  }
  phases.validate();
  segmentation.validate();
  if (threads < 1) {
    throw std::invalid_argument("DemoAnalysisConfig::threads = " + std::to_string(threads) +
                                ". Violated constraint: threads >= 1");
  }
}

DemoAnalysis analyse_demo(const fs::path& video, const CameraFile& camera,
                          const vp::SceneRegistry& registry, const Scenario& scenario,
                          const SceneMatch& match, policy::PolicyModel* model,
                          const fs::path& annotated, const DemoAnalysisConfig& config,
                          const ProgressFactory& progress) {
  config.validate();
  const auto wall0 = std::chrono::steady_clock::now();
  const sim::SimConfig& cell = scenario.sim;

  vp::TagDetectorConfig dc;
  dc.families.clear();
  auto add_family = [&](vp::TagFamily f) {
    if (std::find(dc.families.begin(), dc.families.end(), f) == dc.families.end()) dc.families.push_back(f);
  };
  if (registry.world_tag) add_family(registry.world_tag->family);
  for (const auto& item : registry.items) {
    for (const auto& t : item.tags) add_family(t.family);
  }
  dc.quad_decimate = config.quad_decimate;
  dc.threads = config.threads;
  vp::TagDetector detector(dc);
  const auto tag_size = [&](vp::TagFamily f, int id) -> std::optional<double> {
    if (const auto* m = registry.find_tag(f, id)) return m->size_m;
    return std::nullopt;
  };
  vp::TagTrackerConfig tc;
  tc.max_lost_frames = 0;  // detections only: poses of tracked tags do not follow depth
  vp::TagTracker tracker(tc, camera.cam, tag_size);
  vp::SceneEstimator estimator(registry, camera.cam);

  // registry item name -> (is bin, index into match)
  std::map<std::string, std::pair<bool, std::size_t>> slot;
  for (std::size_t k = 0; k < match.objects.size(); ++k) slot[registry.items[match.objects[k].registry].name] = {false, k};
  for (std::size_t k = 0; k < match.bins.size(); ++k) slot[registry.items[match.bins[k].registry].name] = {true, k};

  DemoAnalysis out;
  int object_head = -1, action_head = -1;
  std::vector<policy::PhaseFilter> filters;
  if (model) {
    object_head = head_index(model->info(), "object");
    action_head = head_index(model->info(), "action");
    out.model_object_classes = model->info().heads.at(static_cast<std::size_t>(object_head)).classes;
  }
  for (const auto& m : match.objects) {
    DemoObject o;
    const sim::ObjectConfig& oc = cell.objects[m.scenario];
    o.name = oc.name;
    o.registry_name = registry.items[m.registry].name;
    o.registry_class = registry.items[m.registry].class_name.empty() ? oc.class_name
                                                                     : registry.items[m.registry].class_name;
    o.track.object = oc.name;
    o.track.rest_z = sim::half_height(oc);
    o.class_votes.assign(out.model_object_classes.size(), 0);
    o.class_score.assign(out.model_object_classes.size(), 0.0);
    o.phase_first_s.assign(control::kPhaseCount, -1.0);
    out.objects.push_back(o);
    if (model) filters.emplace_back(model->info().heads.at(static_cast<std::size_t>(action_head)).classes.size(), config.phases);
  }
  std::vector<std::vector<vpHomogeneousMatrix>> first_objects(match.objects.size()), first_bins(match.bins.size());
  std::vector<std::size_t> classified(match.objects.size(), 0);
  std::vector<vpHomogeneousMatrix> tag_in_object;  // o_M_t of each object's first tag
  for (const auto& m : match.objects) tag_in_object.push_back(registry.items[m.registry].tags.front().t_M_o.inverse());

  FrameSource frames(video);
  if (!frames.is_video()) {
    throw std::invalid_argument("--video '" + video.string() + "': not a video file (.mp4, .avi, ...)");
  }
  out.fps = frames.fps();
  std::vector<FrameOverlay> overlays;  // with `annotated`: one per frame
  std::set<std::string> unknown;
  std::optional<vpHomogeneousMatrix> c_M_w;
  // Per object: where its tag was last seen (c_M_t) and when.
  std::vector<std::optional<std::pair<double, vpHomogeneousMatrix>>> last_tag(match.objects.size());
  const std::optional<ObjectWindow> window = model ? window_of_roi(model->info().roi) : std::nullopt;
  const bool windows = window.has_value();
  // The object being handled, while the gripper hides its tag: its window follows it by
  // appearance from the last sighting (its box and window then, in the frame before).
  std::vector<HeldObjectTracker> held(match.objects.size());
  std::vector<cv::Rect> last_box(match.objects.size()), last_window(match.objects.size());
  std::vector<int> last_seen_frame(match.objects.size(), -2);
  std::vector<std::size_t> last_phase(match.objects.size(), 0);  // filtered, at its last crop
  cv::Mat previous;
  // For the decoding after the last frame: each object's action probabilities per frame, and
  // when it was first followed (handled) or first seen away from where it started.
  std::vector<std::vector<std::optional<std::vector<float>>>> action_probabilities(match.objects.size());
  std::vector<int> first_followed(match.objects.size(), -1), first_moved(match.objects.size(), -1);
  const auto bar = start_progress(progress, "perceive", frames.total());
  cv::Mat bgr;
  std::string source;
  while (frames.next(&bgr, &source)) {
    const int frame = static_cast<int>(out.frames);
    const double t = frame / out.fps;
    check_frame_size(bgr, camera.width, camera.height, static_cast<std::size_t>(frame), video.string());
    const vpImage<unsigned char> image = to_grey(bgr);
    const vp::TrackerFrame tracked = tracker.update(image, detector.detect(image));
    std::vector<vp::TagObservation> observations;
    for (const vp::TrackedTag& tag : tracked.tags) {
      const bool world = registry.world_tag && registry.world_tag->family == tag.family &&
                         registry.world_tag->id == tag.id;
      if (!world && !registry.find_tag(tag.family, tag.id)) {
        unknown.insert(std::string(vp::family_name(tag.family)) + ":" + std::to_string(tag.id));
      }
      if (!tag.pose) continue;
      observations.push_back({tag.family, tag.id, tag.corners, tag.pose->c_M_t, tag.pose->reprojection_rms_px, false});
    }
    if (!tracked.tags.empty()) ++out.frames_with_tags;
    const vp::SceneEstimate estimate = estimator.estimate(observations);
    if (estimate.world_tag_seen && estimate.c_M_w) {
      c_M_w = estimate.c_M_w;
      ++out.frames_with_world;
    }

    // Objects and bins in the world; crops for the model.
    std::vector<cv::Mat> crops;
    std::vector<std::size_t> crop_of;
    std::vector<bool> votes_class;  // the crop shows the object where it started
    std::vector<std::pair<std::size_t, vpHomogeneousMatrix>> seen_objects;  // (k, c_M_o)
    for (const vp::ItemEstimate& item : estimate.items) {
      const auto it = slot.find(item.name);
      if (it == slot.end()) continue;
      const auto [is_bin, k] = it->second;
      if (!is_bin) seen_objects.emplace_back(k, item.c_M_o);
      if (!c_M_w) continue;
      const vpHomogeneousMatrix w_M_o = c_M_w->inverse() * item.c_M_o;
      if (is_bin) {
        if (first_bins[k].size() < std::size_t(config.start_frames)) first_bins[k].push_back(w_M_o);
        continue;
      }
      DemoObject& o = out.objects[k];
      o.track.points.push_back({frame, t, w_M_o[0][3], w_M_o[1][3], w_M_o[2][3]});
      if (first_objects[k].size() < std::size_t(config.start_frames)) {
        first_objects[k].push_back(on_table(*c_M_w, item.c_M_o, tag_in_object[k], o.track.rest_z));
      }
    }
    std::vector<bool> seen_now(match.objects.size(), false);
    for (const auto& [k, c_M_o] : seen_objects) {
      ++out.objects[k].frames_seen;
      seen_now[k] = true;
      last_tag[k] = {t, c_M_o * tag_in_object[k]};
      if (!model) continue;
      // The model's own crop: the class-agnostic window, or (models trained before windows)
      // the object's projected box.
      const cv::Rect box = project_object_box(cell.objects[match.objects[k].scenario], c_M_o, camera.cam, bgr.size());
      const cv::Rect roi = windows ? project_tag_window(c_M_w, last_tag[k]->second, camera.cam, bgr.size(), *window) : box;
      held[k].stop();
      last_box[k] = box;
      last_window[k] = roi;
      last_seen_frame[k] = frame;
      if (roi.area() <= 0) continue;
      crops.push_back(model->crop(bgr, roi));
      crop_of.push_back(k);
      votes_class.push_back(at_start(out.objects[k].track, frame));
    }
    std::vector<std::optional<cv::Rect>> followed(match.objects.size());
    for (std::size_t k = 0; model && windows && k < match.objects.size(); ++k) {
      if (seen_now[k] || !last_tag[k]) continue;
      const bool handled = last_phase[k] >= std::size_t(control::Phase::kDescend) &&
                           last_phase[k] < std::size_t(control::Phase::kRelease);
      if (handled && !held[k].active() && last_seen_frame[k] == frame - 1 && !previous.empty()) {
        held[k].start(previous, last_box[k], last_window[k], !window->from_table);
      }
      followed[k] = held[k].update(bgr);
      if (followed[k] && first_followed[k] < 0) first_followed[k] = frame;
      if (!followed[k] && t - last_tag[k]->first > config.hidden_window_s) continue;
      const cv::Rect roi = followed[k] ? *followed[k] : project_tag_window(c_M_w, last_tag[k]->second, camera.cam, bgr.size(), *window);
      if (roi.area() <= 0) continue;
      crops.push_back(model->crop(bgr, roi));
      crop_of.push_back(k);
      votes_class.push_back(false);
    }
    for (auto& per_frame : action_probabilities) per_frame.emplace_back();
    for (std::size_t k = 0; k < match.objects.size(); ++k) {
      if (seen_now[k] && first_moved[k] < 0 && !at_start(out.objects[k].track, frame)) first_moved[k] = frame;
    }
    std::vector<std::string> labels(match.objects.size());
    if (!crops.empty()) {
      const std::vector<cv::Mat> heads = model->predict(crops);
      const cv::Mat& obj = heads[static_cast<std::size_t>(object_head)];
      const cv::Mat& act = heads[static_cast<std::size_t>(action_head)];
      for (std::size_t n = 0; n < crop_of.size(); ++n) {
        DemoObject& o = out.objects[crop_of[n]];
        int best = 0;
        for (int c = 0; c < obj.cols; ++c) {
          if (obj.at<float>(int(n), c) > obj.at<float>(int(n), best)) best = c;
        }
        if (votes_class[n]) {  // the class from frames that show the object where it started
          for (int c = 0; c < obj.cols; ++c) o.class_score[std::size_t(c)] += obj.at<float>(int(n), c);
          ++o.class_votes[std::size_t(best)];
          ++classified[crop_of[n]];
        } else {
          best = static_cast<int>(std::max_element(o.class_score.begin(), o.class_score.end()) - o.class_score.begin());
        }
        std::vector<float> p(act.ptr<float>(int(n)), act.ptr<float>(int(n)) + act.cols);
        action_probabilities[crop_of[n]].back() = p;
        const std::size_t phase = filters[crop_of[n]].update(p);
        last_phase[crop_of[n]] = phase;
        labels[crop_of[n]] = out.model_object_classes[std::size_t(best)];
      }
    }

    if (!annotated.empty()) {
      FrameOverlay o;
      o.tags = tracked.tags;
      o.c_M_w = c_M_w;
      for (const vp::ItemEstimate& item : estimate.items) o.items.emplace_back(item.name, item.c_M_o);
      o.seen = seen_now;
      o.followed = followed;
      o.classes = labels;
      for (std::size_t k = 0; k < match.objects.size(); ++k) {
        o.hidden_at.push_back(!seen_now[k] && last_tag[k] ? std::optional(last_tag[k]->second) : std::nullopt);
      }
      overlays.push_back(std::move(o));
    }
    previous = bgr.clone();
    ++out.frames;
    bar->advance(1);
  }
  bar->finish();
  out.duration_s = out.frames / out.fps;
  if (model) {
    // The handling order: when each object was first followed in the gripper, else first seen
    // away from its start; objects neither followed nor moved were not handled.
    std::vector<std::pair<int, std::size_t>> when;
    for (std::size_t k = 0; k < match.objects.size(); ++k) {
      const int f = first_followed[k] >= 0 ? first_followed[k] : first_moved[k];
      if (f >= 0) when.emplace_back(f, k);
    }
    std::sort(when.begin(), when.end());
    for (const auto& [f, k] : when) out.handling_order.push_back(k);
    const std::size_t phases = model->info().heads.at(static_cast<std::size_t>(action_head)).classes.size();
    out.segmentation = segment_phases(action_probabilities, out.handling_order, phases, config.segmentation);
    const auto first = first_frames(out.segmentation, match.objects.size(), phases);
    // A head trained to name the phase ahead names it before it begins.
    const double ahead = model->info().action_lookahead_s;
    for (std::size_t k = 0; k < match.objects.size(); ++k) {
      for (std::size_t p = 0; p < phases && p < out.objects[k].phase_first_s.size(); ++p) {
        out.objects[k].phase_first_s[p] =
            first[k][p] < 0 ? -1.0 : std::min(out.duration_s, first[k][p] > 0 ? first[k][p] / out.fps + ahead : 0.0);
      }
    }
  }
  out.unknown_tags.assign(unknown.begin(), unknown.end());
  for (std::size_t k = 0; k < out.objects.size(); ++k) {
    if (classified[k] > 0) {
      for (double& s : out.objects[k].class_score) s /= double(classified[k]);
    }
    out.start.objects.push_back(first_objects[k].empty() ? std::nullopt
                                                         : std::optional(start_pose(first_objects[k])));
  }
  for (std::size_t k = 0; k < match.bins.size(); ++k) {
    out.start.bins.push_back(first_bins[k].empty() ? std::nullopt : std::optional(start_pose(first_bins[k])));
    const sim::BinConfig& b = cell.bins[match.bins[k].scenario];
    BinRegion region;
    region.bin = b.name;
    region.w_M_k = out.start.bins.back() ? *out.start.bins.back() : b.w_M_k;
    region.size_x = b.inner_size[0];
    region.size_y = b.inner_size[1];
    out.bins.push_back(region);
  }
  if (!annotated.empty()) {
    // Second pass: the video again, with each object's decoded phase (none outside its
    // stretch of the handling).
    AnnotationWriter writer(annotated, false, out.fps);
    FrameSource again(video);
    const auto draw_bar = start_progress(progress, "annotate", overlays.size());
    std::size_t frame = 0;
    while (frame < overlays.size() && again.next(&bgr, &source)) {
      const FrameOverlay& o = overlays[frame];
      const auto label = [&](std::size_t k) {
        if (o.classes[k].empty()) return out.objects[k].registry_class;
        std::string phase = "none";
        if (frame < out.segmentation.size() && out.segmentation[frame].object == int(k)) {
          phase = control::kPhaseNames[std::size_t(out.segmentation[frame].phase) % control::kPhaseCount];
        }
        return o.classes[k] + " / " + phase;
      };
      cv::Mat img = bgr.clone();
      const int thick = line_thickness(img);
      for (const vp::TrackedTag& tag : o.tags) {
        const auto size = tag_size(tag.family, tag.id);
        const bool world = registry.world_tag && registry.world_tag->id == tag.id &&
                           registry.world_tag->family == tag.family;
        draw_tag(img, tag, &camera.cam, world ? registry.world_tag->size_m : size.value_or(0.0), thick);
      }
      if (o.c_M_w) draw_axes(img, camera.cam, *o.c_M_w, 0.1, thick);
      for (const auto& [name, c_M_o] : o.items) {
        const auto it = slot.find(name);
        if (it == slot.end() || c_M_o[2][3] <= 0) continue;
        const auto p = project_point(camera.cam, c_M_o, 0, 0, 0);
        const std::string text = it->second.first ? name : name + ": " + label(it->second.second);
        draw_label(img, text, cv::Point(int(p.x) + 8, int(p.y) + 8),
                   it->second.first ? cv::Scalar(255, 255, 0) : cv::Scalar(255, 255, 255), thick);
      }
      for (std::size_t k = 0; k < match.objects.size(); ++k) {  // hidden: followed, or where last seen
        if (o.seen[k] || o.classes[k].empty() || !o.hidden_at[k] || (*o.hidden_at[k])[2][3] <= 0) continue;
        if (o.followed[k]) {
          const cv::Rect& r = *o.followed[k];
          cv::rectangle(img, r, cv::Scalar(200, 200, 255), thick);
          draw_label(img, out.objects[k].name + " (held): " + label(k), cv::Point(r.x + r.width + 4, r.y),
                     cv::Scalar(200, 200, 255), thick);
          continue;
        }
        const auto p = project_point(camera.cam, *o.hidden_at[k], 0, 0, 0);
        draw_label(img, out.objects[k].name + " (hidden): " + label(k), cv::Point(int(p.x) + 8, int(p.y) + 8),
                   cv::Scalar(200, 200, 255), thick);
      }
      char banner[96];
      std::snprintf(banner, sizeof banner, "frame %zu  t %.2f s  %s", frame, double(frame) / out.fps,
                    model ? "classes/actions: model" : "classes: scene file (no model)");
      draw_label(img, banner, cv::Point(4, 4), cv::Scalar(255, 255, 255), thick);
      writer.write(img);
      ++frame;
      draw_bar->advance(1);
    }
    draw_bar->finish();
    writer.commit();
  }
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

}  // namespace vbc::app
