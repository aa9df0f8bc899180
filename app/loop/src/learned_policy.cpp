#include "vbc/app/loop/learned_policy.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpImageConvert.h>

#include "vbc/app/io/class_bins.hpp"
#include "vbc/app/io/frame_source.hpp"
#include "vbc/app/loop/command_in_force.hpp"
#include "vbc/app/loop/fallen_object_search.hpp"
#include "vbc/app/loop/flat_tag.hpp"
#include "vbc/app/loop/frame_hold.hpp"
#include "vbc/app/loop/lying_object.hpp"
#include "vbc/app/loop/object_roi.hpp"
#include "vbc/app/loop/scene_change.hpp"
#include "vbc/app/loop/search_windows.hpp"
#include "vbc/app/loop/servo_driver.hpp"
#include "vbc/perception/tag_family.hpp"
#include "vbc/perception/tag_pose.hpp"
#include "vbc/policy/policy_model.hpp"

namespace vbc::app {

using control::Phase;

namespace {

// The object's pose from the tag on its top face (where sim mounts it: sim::object_M_tag).
vpHomogeneousMatrix object_from_tag(const sim::ObjectConfig& o, const vpHomogeneousMatrix& w_M_t) {
  return w_M_t * sim::object_M_tag(o).inverse();
}

// Whether the object's centre lies within the bin's inner walls, widened by `margin` [m].
bool inside_bin(const sim::BinConfig& b, const vpHomogeneousMatrix& w_M_k, const vpHomogeneousMatrix& w_M_o,
                double margin = 0) {
  const vpHomogeneousMatrix k_M_o = w_M_k.inverse() * w_M_o;
  return std::fabs(k_M_o[0][3]) < 0.5 * b.inner_size[0] + margin &&
         std::fabs(k_M_o[1][3]) < 0.5 * b.inner_size[1] + margin;
}

// A point given in the arm's base frame, as a pose in the world (no rotation).
vpHomogeneousMatrix world_point(const vpHomogeneousMatrix& w_M_b, const vpTranslationVector& b_p) {
  return w_M_b * vpHomogeneousMatrix(b_p, vpRotationMatrix());
}

// Clearly off the bin: its centre beyond the bin's outer wall by 1 cm. A sighting of an object
// inside, half hidden by a wall or the gripper, can be off by a few millimetres across it.
bool off_bin(const sim::BinConfig& b, const vpHomogeneousMatrix& w_M_k, const vpHomogeneousMatrix& w_M_o) {
  return !inside_bin(b, w_M_k, w_M_o, b.wall_thickness + 0.01);
}

}  // namespace

control::SkillConfig learned_skill_config() {
  control::SkillConfig c;
  c.approach_gain_scale = 2.0;
  return c;
}

perception::RegionSearchConfig wrist_search_config() {
  perception::RegionSearchConfig c{10};
  c.full_search_after_miss = true;
  return c;
}

void LearnedPolicyConfig::validate() const {
  control::validate(skill);
  detector.validate();
  scene_search.validate();
  wrist_search.validate();
  decider.validate();
  auto fail = [](const char* field, double value, const char* rule) {
    std::ostringstream msg;
    msg << "LearnedPolicyConfig::" << field << " = " << value << ". Violated constraint: " << rule;
    throw std::invalid_argument(msg.str());
  };
  if (scene_every < 1) fail("scene_every", scene_every, "scene_every >= 1");
  if (class_frames < 1) fail("class_frames", class_frames, "class_frames >= 1");
  if (!(give_up_s > 0)) fail("give_up_s", give_up_s, "give_up_s > 0");
  if (!(fall_settle_s >= 0 && std::isfinite(fall_settle_s))) fail("fall_settle_s", fall_settle_s, "fall_settle_s >= 0");
  if (!(search_after_s >= 0 && std::isfinite(search_after_s))) fail("search_after_s", search_after_s, "search_after_s >= 0");
  if (!(place_check_s >= 0 && std::isfinite(place_check_s))) fail("place_check_s", place_check_s, "place_check_s >= 0");
  if (!(runner_up_share > 0 && runner_up_share <= 0.5)) fail("runner_up_share", runner_up_share, "0 < runner_up_share <= 0.5");
  home.validate();
  search.validate();
}

struct LearnedPolicy::Model {
  policy::PolicyModel net;
  // model.json "action_model": the network whose action head reads the target's window (its
  // own window kind); absent: net's.
  std::optional<policy::PolicyModel> action;
  int action_head = -1;  // of `action`
};

// An object known only by its tag, as the scene camera sees it.
struct Track {
  sim::TagConfig tag;
  vpHomogeneousMatrix w_M_t;
  long seen_tick = -1;
  vpTranslationVector start_w;  // where it was first seen (world)
  std::vector<double> votes;  // per model class
  int class_frames = 0;
  bool handled = false;
  // When it was let go in its bin (-1: not placed, or its place checked): a later sighting
  // clearly off every bin (check_placed) makes it a target again, once.
  double placed_t = -1;
  bool placed_again = false;
  bool fell = false;                // it fell from the gripper, and may lie on its side
  std::optional<LyingGrasp> lying;  // lying on its side, as last seen since it fell
  // Classes a grasp that closed on nothing ruled out (decide()): cls() is the best of the others.
  std::vector<bool> ruled_out;
  int cls() const {
    int best = -1;
    for (std::size_t c = 0; c < votes.size(); ++c) {
      if (c < ruled_out.size() && ruled_out[c]) continue;
      if (best < 0 || votes[c] > votes[static_cast<std::size_t>(best)]) best = static_cast<int>(c);
    }
    return best >= 0 ? best : static_cast<int>(std::max_element(votes.begin(), votes.end()) - votes.begin());
  }
  // The runner-up class, when it drew at least `share` of the votes of the classes left.
  std::optional<int> close_runner_up(double share) const {
    const int first = cls();
    double total = 0;
    int second = -1;
    for (std::size_t c = 0; c < votes.size(); ++c) {
      if (c < ruled_out.size() && ruled_out[c]) continue;
      total += votes[c];
      if (static_cast<int>(c) == first) continue;
      if (second < 0 || votes[c] > votes[static_cast<std::size_t>(second)]) second = static_cast<int>(c);
    }
    if (second < 0 || !(total > 0) || votes[static_cast<std::size_t>(second)] < share * total) return std::nullopt;
    return second;
  }
};

struct LearnedPolicy::Episode {
  FrameHold wrist_hold;  // a lost wrist frame: the last detections stand in for a few ticks
  vpColVector sent;  // the joint speeds this policy commanded last
  const Scenario* scenario = nullptr;
  int wrist = -1, scene = -1;
  ClassBins classes;
  std::vector<sim::TagConfig> known_tags;  // object tags listed in the scenario (family, id, size)
  double default_tag_size = 0;             // the object tags' size when they all share one
  std::unique_ptr<perception::RegionTagDetector> scene_detector, wrist_detector;
  std::unique_ptr<PhaseDecider> decider;
  std::unique_ptr<ServoDriver> driver;
  std::unique_ptr<control::JointHoming> homing;  // back to the start posture between objects
  std::vector<Track> tracks;
  std::vector<std::optional<vpHomogeneousMatrix>> w_M_bin_tag;  // per bin, last seen
  // The scene camera in the world, from the table's reference tag: the mean of the first
  // kCameraFrames sightings (the camera is fixed, the scenario's pose only nominal).
  std::optional<vpHomogeneousMatrix> w_M_scene;
  vpColVector camera_sum = vpColVector(6, 0.0);
  int camera_frames = 0;
  std::optional<vpHomogeneousMatrix> tcp_M_tag;  // the target's tag relative to the TCP while held
  // Where the target's window was last put (its tag seen, or held in the gripper) and on
  // which tick: once let go out of sight, the window stays where the gripper let it go.
  std::optional<vpHomogeneousMatrix> w_M_window;
  long window_tick = -1;
  vpHomogeneousMatrix k_M_slot;  // the target's place in its bin
  // The target fell from the gripper: the skill waits, out of the scene camera's way, until a
  // camera has seen it where it fell (the scene camera, else the wrist camera's tour).
  struct Fall {
    vpTranslationVector b_point;  // below the TCP when it fell, on the table, base frame
    double t = 0;
    long settled_tick = 0;  // sightings from this tick on are of the object at rest
    bool searched = false;
    bool looked_at_rest = false;  // the scene camera has looked with the arm home, at rest
    // Not a fall: the approach lost the target's tag (the object tilted, leaning or hidden).
    // The wrist camera tours around its last sighting at once; the failed attempt counts.
    bool lost = false;
    // Where that look saw the scene changed unexplained (base frame, on the table): the
    // tour's centre rather than b_point.
    std::optional<vpTranslationVector> changed_at;
  };
  std::optional<Fall> fall;
  cv::Mat scene_at_start;  // the scene camera's first frame
  std::unique_ptr<FallenObjectSearch> search;
  std::optional<LyingGrasp> target_lying;  // the skill grasps the target blind, lying
  bool stop_before_skill = false;           // a tour found the target: brake, then the skill
  std::vector<int> started_in_bin;
  int target = -1;
  std::optional<control::SkillCommand> last;
  bool was_holding = false;
  bool finished = false;
  std::string waiting_for;  // why no object was chosen, logged when it changes
  long ticks = 0;
  double last_object_seen_t = 0;
};

LearnedPolicy::LearnedPolicy(const std::filesystem::path& model_dir, LearnedPolicyConfig config)
    : model_dir_(model_dir), config_(std::move(config)) {
  config_.validate();
  model_ = std::make_unique<Model>(Model{policy::PolicyModel::load(model_dir), std::nullopt, -1});
  if (const std::string& sub = model_->net.info().action_model; !sub.empty()) {
    model_->action = policy::PolicyModel::load(model_dir / sub);
    const auto& heads = model_->action->info().heads;
    for (std::size_t h = 0; h < heads.size(); ++h) {
      if (heads[h].name == policy::kActionHead) model_->action_head = static_cast<int>(h);
    }
    std::vector<std::string> phases(control::kPhaseNames.begin(), control::kPhaseNames.end());
    if (model_->action_head < 0 || heads[static_cast<std::size_t>(model_->action_head)].classes != phases) {
      throw std::runtime_error("model '" + (model_dir / sub).string() +
                               "' (the action_model of '" + model_dir.string() + "') has no action head of the skill's phases");
    }
    spdlog::info("learned: the action head is '{}' ({} window)", (model_dir / sub).string(), model_->action->info().roi);
  }
  if (model_->net.info().channels == 1) {
    spdlog::info("learned: model '{}' was trained on grey images; each colour crop is converted to grey",
                 model_dir.string());
  }
}

LearnedPolicy::~LearnedPolicy() = default;

std::string LearnedPolicy::name() const { return "learned:" + model_dir_.string(); }

std::vector<std::string> LearnedPolicy::uses() const {
  return {"scene camera: tags, its own pose from the reference tag, CNN object class and action phase",
          "wrist camera: tags (visual servo)",
          "arm state, kinematics and gripper sensor",
          "scenario: camera intrinsics and nominal poses, arm base pose, reference tag place, bins and "
          "the classes they accept, object tag sizes, each class's shape"};
}

bool LearnedPolicy::wants_image(std::size_t camera, long tick) const {
  if (!ep_) return true;
  if (static_cast<int>(camera) == ep_->wrist) return true;
  return static_cast<int>(camera) == ep_->scene && tick % config_.scene_every == 0;
}

void LearnedPolicy::reset(const Scenario& scenario, std::uint64_t seed) {
  (void)seed;
  auto ep = std::make_unique<Episode>();
  ep->scenario = &scenario;
  ep->wrist = first_camera(scenario, true);
  ep->scene = first_camera(scenario, false);
  if (ep->wrist < 0 || ep->scene < 0) {
    throw std::invalid_argument("scenario '" + scenario.path +
                                "': the learned policy needs a scene camera (mount: fixed) and a "
                                "wrist camera (mount: wrist)");
  }
  ep->classes = match_classes(model_->net.info(), model_dir_.string(), scenario);
  const sim::SimConfig& cell = scenario.sim;
  perception::TagDetectorConfig d = config_.detector;
  d.families = scenario_tag_families(cell);
  for (const auto& o : cell.objects) {
    ep->known_tags.push_back(o.tag);
    if (ep->default_tag_size == 0) ep->default_tag_size = o.tag.size;
    if (ep->default_tag_size != o.tag.size) ep->default_tag_size = -1;  // sizes differ: by id only
  }
  ep->scene_detector = std::make_unique<perception::RegionTagDetector>(d, config_.scene_search);
  ep->wrist_detector = std::make_unique<perception::RegionTagDetector>(d, config_.wrist_search);
  ep->decider = std::make_unique<PhaseDecider>(config_.decider);
  ep->homing = std::make_unique<control::JointHoming>(config_.home, config_.skill.servo.max_joint_velocity,
                                                      config_.skill.servo.max_joint_acceleration);
  ep->w_M_bin_tag.assign(cell.bins.size(), std::nullopt);
  ep->started_in_bin.assign(cell.bins.size(), 0);
  if (ep_) {
    cnn_ += ep_->decider->cnn_transitions();
    fallback_ += ep_->decider->fallback_transitions();
  }
  ep_ = std::move(ep);
  episode_scene_frames0_ = scene_frames_;
  episode_crops0_ = crops_;
  episode_given_up0_ = given_up_;
  episode_looked_again0_ = looked_again_;
  episode_placed_again0_ = placed_again_;
  episode_blind_at_change0_ = blind_at_change_;
  episode_unseen_in_bin0_ = unseen_in_bin_;
  episode_reclassified0_ = reclassified_;
}

nlohmann::json LearnedPolicy::episode_stats() const {
  const long cnn = ep_ ? ep_->decider->cnn_transitions() : 0;
  const long fallback = ep_ ? ep_->decider->fallback_transitions() : 0;
  // Which phases the CNN ends itself, and which wait for the fallback.
  nlohmann::json by_phase = nlohmann::json::object();
  for (std::size_t p = 0; p < control::kPhaseCount; ++p) {
    const auto phase = static_cast<control::Phase>(p);
    by_phase[std::string(control::phase_name(phase))] = {{"cnn", ep_ ? ep_->decider->cnn_transitions(phase) : 0},
                                            {"fallback", ep_ ? ep_->decider->fallback_transitions(phase) : 0}};
  }
  // The object head's decision on each object it classified (the vote's majority, before any
  // later correction), by tag id (unique among a scene's object tags): the episode runner
  // judges them against the scene.
  nlohmann::json classified = nlohmann::json::object();
  for (std::size_t k = 0; ep_ && k < ep_->tracks.size(); ++k) {
    const Track& t = ep_->tracks[k];
    if (t.class_frames < config_.class_frames || t.votes.empty()) continue;
    const auto best = static_cast<std::size_t>(std::max_element(t.votes.begin(), t.votes.end()) - t.votes.begin());
    classified[std::to_string(t.tag.id)] = ep_->classes.classes[best];
  }
  return {{"learned",
           {{"phase_transitions", {{"cnn", cnn}, {"fallback", fallback}, {"from", by_phase}}},
            {"classified", classified},
            {"scene_frames", scene_frames_ - episode_scene_frames0_},
            {"crops", crops_ - episode_crops0_},
            {"objects_given_up", given_up_ - episode_given_up0_},
            {"tags_lost_looked_for", looked_again_ - episode_looked_again0_},
            {"placed_taken_again", placed_again_ - episode_placed_again0_},
            {"blind_where_scene_changed", blind_at_change_ - episode_blind_at_change0_},
            {"unseen_fell_into_bin", unseen_in_bin_ - episode_unseen_in_bin0_},
            {"taken_as_runner_up_class", reclassified_ - episode_reclassified0_}}}};
}

nlohmann::json LearnedPolicy::report_config() const {
  return {{"learned",
           {{"scene_every_ticks", config_.scene_every},
            {"approach_gain_scale", config_.skill.approach_gain_scale},
            {"fallback_enabled", config_.decider.fallback},
            {"full_search_every", {{"scene", config_.scene_search.full_search_every},
                                   {"wrist", config_.wrist_search.full_search_every}}}}}};
}

nlohmann::json LearnedPolicy::stats() const {
  long cnn = cnn_, fallback = fallback_;
  if (ep_) {
    cnn += ep_->decider->cnn_transitions();
    fallback += ep_->decider->fallback_transitions();
  }
  return {{"phase_transitions", {{"cnn", cnn}, {"fallback", fallback}}},
          {"scene_frames", scene_frames_},
          {"crops", crops_},
          {"objects_given_up", given_up_},
          {"tags_lost_looked_for", looked_again_},
          {"placed_taken_again", placed_again_},
          {"blind_where_scene_changed", blind_at_change_},
          {"unseen_fell_into_bin", unseen_in_bin_},
          {"taken_as_runner_up_class", reclassified_},
          {"scene_every_ticks", config_.scene_every}};
}

// The scene camera: tag poses, object tracks, the CNN on their crops.
void LearnedPolicy::look(const Observation& obs) {
  Episode& ep = *ep_;
  const sim::SimConfig& cell = ep.scenario->sim;
  const ScenarioCamera& cam = (*obs.cameras)[static_cast<std::size_t>(ep.scene)];
  const cv::Mat& frame = obs.images[static_cast<std::size_t>(ep.scene)];
  ++scene_frames_;
  std::vector<std::size_t> seen;
  std::vector<perception::TagDetection> detections;
  const bool fallen_unseen_at_rest = ep.fall && !ep.fall->lost && !ep.fall->searched && !ep.fall->changed_at &&
                                     !ep.homing->active() && obs.t - ep.fall->t >= config_.fall_settle_s;
  if (ep.ticks == 0 || fallen_unseen_at_rest) obs.need_all(static_cast<std::size_t>(ep.scene));
  if (ep.ticks == 0) ep.scene_at_start = frame.clone();  // the arm at home, nothing moved yet
  if (fallen_unseen_at_rest) locate_fallen_by_change(obs);
  need_search_windows(obs, static_cast<std::size_t>(ep.scene), *ep.scene_detector);
  {
    ScopedStage stage(obs.profile, "policy/tag detection scene");
    detections = ep.scene_detector->detect(to_grey(frame));
  }
  std::optional<ScopedStage> pose_stage(std::in_place, obs.profile, "policy/tag pose and tracks scene");
  locate_scene_camera(obs, detections);
  const vpHomogeneousMatrix w_M_s = ep.w_M_scene ? *ep.w_M_scene : obs.w_M_c[static_cast<std::size_t>(ep.scene)];
  for (const perception::TagDetection& d : detections) {
    std::optional<std::size_t> bin;
    for (std::size_t b = 0; b < cell.bins.size(); ++b) {
      if (same_tag(d, cell.bins[b].tag)) bin = b;
    }
    if (same_tag(d, cell.table.reference_tag)) continue;
    sim::TagConfig tag;
    if (bin) {
      tag = cell.bins[*bin].tag;
    } else {
      tag.family = std::string(perception::family_name(d.family));
      tag.id = d.id;
      tag.size = ep.default_tag_size;
      for (const sim::TagConfig& k : ep.known_tags) {
        if (same_tag(d, k)) tag.size = k.size;
      }
      if (tag.size <= 0) continue;  // an unlisted tag, and no common object tag size
    }
    try {
      const perception::TagPose pose = perception::estimate_tag_pose(d.corners, cam.view.cam, tag.size);
      const vpHomogeneousMatrix w_M_t = level_tag_pose(pose, w_M_s);
      if (bin) {
        ep.w_M_bin_tag[*bin] = w_M_t;
        continue;
      }
      auto it = std::find_if(ep.tracks.begin(), ep.tracks.end(),
                             [&](const Track& t) { return same_tag(d, t.tag); });
      if (it == ep.tracks.end()) {
        Track t;
        t.tag = tag;
        t.votes.assign(ep.classes.classes.size(), 0.0);
        t.start_w = w_M_t.getTranslationVector();
        ep.tracks.push_back(t);
        it = ep.tracks.end() - 1;
      }
      it->w_M_t = w_M_t;
      it->seen_tick = ep.ticks;
      if (it->handled && it->placed_t >= 0 && obs.t - it->placed_t >= config_.place_check_s) {
        check_placed(obs, static_cast<std::size_t>(it - ep.tracks.begin()));
      }
      if (it->fell) it->lying = lying_grasp(ep.classes.geometry[static_cast<std::size_t>(it->cls())], pose, w_M_s);
      seen.push_back(static_cast<std::size_t>(it - ep.tracks.begin()));
      ep.last_object_seen_t = obs.t;
    } catch (const std::exception&) {
    }
  }
  pose_stage.reset();

  // Crops: one class-agnostic window per unsettled object seen now, and the target's. A model
  // trained on the objects' own boxes (model.json "roi": "object_box", models made before
  // windows) is shown what it learned: an unsettled object once per class shape, the vote
  // going to the class that recognises its own crop.
  struct Crop {
    std::size_t track;
    bool target;    // its action feeds the phase decider; else its class votes
    int framed_by;  // object_box: the class whose shape framed it; -1: the target's class
  };
  std::vector<Crop> which;
  std::vector<cv::Mat> crops;
  std::optional<cv::Mat> action_crop;  // the target's, for the separate action model
  const cv::Size size(frame.cols, frame.rows);
  const vpHomogeneousMatrix s_M_w = w_M_s.inverse();
  const bool windows = window_of_roi(model_->net.info().roi).has_value();
  auto add_crop = [&](std::size_t k, bool target, const vpHomogeneousMatrix& w_M_tag, int framed_by) {
    const policy::PolicyModel& net = target && model_->action ? *model_->action : model_->net;
    const std::optional<ObjectWindow> window = window_of_roi(net.info().roi);
    cv::Rect roi;
    if (window) {
      roi = project_object_window(s_M_w, w_M_tag.getTranslationVector(), cam.view.cam, size, *window);
    } else {
      const int c = framed_by >= 0 ? framed_by : ep.tracks[k].cls();
      const sim::ObjectConfig& shape = ep.classes.geometry[static_cast<std::size_t>(c)];
      roi = project_object_box(shape, s_M_w * object_from_tag(shape, w_M_tag), cam.view.cam, size);
    }
    if (roi.area() <= 0) return;
    obs.need(static_cast<std::size_t>(ep.scene), net.crop_source(size, roi));
    if (target && model_->action) {
      action_crop = net.crop(frame, roi);
      return;
    }
    which.push_back({k, target, framed_by});
    crops.push_back(net.crop(frame, roi));
  };
  for (std::size_t k : seen) {
    Track& t = ep.tracks[k];
    if (t.class_frames >= config_.class_frames || static_cast<int>(k) == ep.target) continue;
    if (windows) {
      add_crop(k, false, t.w_M_t, -1);
    } else {
      for (std::size_t c = 0; c < ep.classes.classes.size(); ++c) add_crop(k, false, t.w_M_t, static_cast<int>(c));
    }
    ++t.class_frames;
  }
  if (ep.target >= 0) {
    const auto k = static_cast<std::size_t>(ep.target);
    const Track& t = ep.tracks[k];
    if (t.seen_tick != ep.ticks && ep.tcp_M_tag && obs.arm != nullptr && obs.arm->holding()) {
      // The gripper hides the tag: it is where the grasp put it relative to the TCP.
      ep.w_M_window = ep.scenario->sim.arm.w_M_b * obs.arm->b_M_e() * obs.e_M_tcp * *ep.tcp_M_tag;
      ep.window_tick = ep.ticks;
    } else if (!ep.w_M_window || t.seen_tick >= ep.window_tick) {
      ep.w_M_window = t.w_M_t;  // seen now, or last seen after the gripper let it go
      ep.window_tick = ep.ticks;
    }  // else where the gripper let it go, not seen since (released into a bin, dropped)
    add_crop(k, true, *ep.w_M_window, -1);
  }
  if (crops.empty() && !action_crop) return;
  crops_ += static_cast<long>(crops.size()) + (action_crop ? 1 : 0);
  std::vector<cv::Mat> out, action_out;
  {
    ScopedStage stage(obs.profile, "policy/cnn");
    if (!crops.empty()) out = model_->net.predict(crops);
    if (action_crop) action_out = model_->action->predict({*action_crop});
  }
  if (action_crop) {
    which.push_back({static_cast<std::size_t>(ep.target), true, -1});
  }
  for (std::size_t i = 0; i < which.size(); ++i) {
    const bool own = !(which[i].target && action_crop);  // a row of `out`, else of action_out
    const int row = own ? static_cast<int>(i) : 0;
    if (!which[i].target) {
      const cv::Mat& objects = out[static_cast<std::size_t>(ep.classes.object_head)];
      std::vector<double>& votes = ep.tracks[which[i].track].votes;
      if (which[i].framed_by >= 0) {
        votes[static_cast<std::size_t>(which[i].framed_by)] += objects.at<float>(row, which[i].framed_by);
      } else {
        for (std::size_t c = 0; c < votes.size(); ++c) votes[c] += objects.at<float>(row, static_cast<int>(c));
      }
    } else {
      const cv::Mat& actions = own ? out[static_cast<std::size_t>(ep.classes.action_head)]
                                   : action_out[static_cast<std::size_t>(model_->action_head)];
      std::vector<float> p(static_cast<std::size_t>(actions.cols));
      for (int j = 0; j < actions.cols; ++j) p[static_cast<std::size_t>(j)] = actions.at<float>(row, j);
      ep.decider->observe(p);
      if (spdlog::should_log(spdlog::level::trace)) {  // what the CNN says against what the skill does
        const auto best = static_cast<std::size_t>(std::max_element(p.begin(), p.end()) - p.begin());
        spdlog::trace("learned: t {:.2f} s, skill in {} ({}), frame says {} ({:.2f}), filter {}", obs.t,
                      control::phase_name(ep.decider->phase()), ep.last && ep.last->status == control::SkillStatus::kPhaseDone ? "at goal" : "working",
                      control::phase_name(static_cast<control::Phase>(best)), p[best], control::phase_name(ep.decider->cnn_phase()));
      }
    }
  }
}

// The scene camera's pose from the table's reference tag, whose place in the world the
// scenario gives; until it is seen, the scenario's nominal camera pose is used.
void LearnedPolicy::locate_scene_camera(const Observation& obs, const std::vector<perception::TagDetection>& detections) {
  Episode& ep = *ep_;
  if (ep.camera_frames >= kCameraFrames) return;
  const sim::TableConfig& table = ep.scenario->sim.table;
  const ScenarioCamera& cam = (*obs.cameras)[static_cast<std::size_t>(ep.scene)];
  for (const perception::TagDetection& d : detections) {
    if (!same_tag(d, table.reference_tag)) continue;
    try {
      const perception::TagPose pose = perception::estimate_tag_pose(d.corners, cam.view.cam, table.reference_tag.size);
      const vpHomogeneousMatrix w_M_tag = table.w_M_r * vpHomogeneousMatrix(0, 0, sim::kReferenceTagLift, 0, 0, 0);
      const vpPoseVector p(w_M_tag * pose.c_M_t.inverse());
      for (unsigned i = 0; i < 6; ++i) ep.camera_sum[i] += p[i];
      ++ep.camera_frames;
      vpPoseVector mean;
      for (unsigned i = 0; i < 6; ++i) mean[i] = ep.camera_sum[i] / ep.camera_frames;
      ep.w_M_scene = vpHomogeneousMatrix(mean);
    } catch (const std::exception&) {
    }
  }
}

// Where the scene camera's view changed since the start and no bin, object start or object
// seen elsewhere explains it: where the fallen target may lie with its tag turned away.
void LearnedPolicy::locate_fallen_by_change(const Observation& obs) {
  Episode& ep = *ep_;
  Episode::Fall& fall = *ep.fall;
  fall.looked_at_rest = true;
  const sim::SimConfig& cell = ep.scenario->sim;
  std::vector<Footprint> explained;
  for (std::size_t b = 0; b < cell.bins.size(); ++b) explained.push_back(bin_footprint(cell.bins[b], bin_pose(b)));
  for (std::size_t k = 0; k < ep.tracks.size(); ++k) {
    const Track& t = ep.tracks[k];
    const sim::ObjectConfig& geometry = ep.classes.geometry[static_cast<std::size_t>(t.cls())];
    explained.push_back(object_footprint(geometry, t.start_w));
    if (static_cast<int>(k) != ep.target) explained.push_back(object_footprint(geometry, t.w_M_t.getTranslationVector()));
  }
  const std::size_t scene = static_cast<std::size_t>(ep.scene);
  const vpHomogeneousMatrix w_M_s = ep.w_M_scene ? *ep.w_M_scene : obs.w_M_c[scene];
  const Track& target = ep.tracks[static_cast<std::size_t>(ep.target)];
  fall.changed_at = fallen_object_by_change(ep.scene_at_start, obs.images[scene], (*obs.cameras)[scene].view.cam, w_M_s,
                                            cell.arm.w_M_b, ep.classes.geometry[static_cast<std::size_t>(target.cls())],
                                            explained);
  if (!fall.changed_at) return;
  spdlog::debug("learned: t {:.2f} s, the scene changed at ({:.3f}, {:.3f}) m in the base frame: tag {} may lie there",
                obs.t, (*fall.changed_at)[0], (*fall.changed_at)[1], target.tag.id);
}

// A bin's centre in the world: from its tag as the scene camera last saw it, else where the
// scenario puts it.
vpHomogeneousMatrix LearnedPolicy::bin_pose(std::size_t b) const {
  const sim::BinConfig& bin = ep_->scenario->sim.bins[b];
  return ep_->w_M_bin_tag[b] ? *ep_->w_M_bin_tag[b] * sim::bin_M_tag(bin).inverse() : bin.w_M_k;
}

// A placed object seen again, place_check_s after it was let go: clearly off every bin, it is a
// target again (once: an object that will not stay in a bin is not chased). One on a rim is
// left: a sighting of one inside a bin is not that precise.
void LearnedPolicy::check_placed(const Observation& obs, std::size_t track) {
  Episode& ep = *ep_;
  Track* t = &ep.tracks[track];
  const sim::SimConfig& cell = ep.scenario->sim;
  const vpHomogeneousMatrix w_M_o = object_from_tag(ep.classes.geometry[static_cast<std::size_t>(t->cls())], t->w_M_t);
  bool off_every_bin = true;
  for (std::size_t b = 0; b < cell.bins.size(); ++b) off_every_bin &= off_bin(cell.bins[b], bin_pose(b), w_M_o);
  t->placed_t = -1;
  if (!off_every_bin || t->placed_again) return;
  t->handled = false;
  t->placed_again = true;
  t->fell = true;  // let go above a bin, it may lie on its side
  ep.finished = false;
  ++placed_again_;
  spdlog::debug("learned: t {:.2f} s, tag {} came to rest outside every bin, at ({:.3f}, {:.3f}) m: taken again",
                obs.t, t->tag.id, w_M_o[0][3], w_M_o[1][3]);
}

// The next object: settled class, not handled, not already in a bin; nearest the base first.
bool LearnedPolicy::choose_target(const Observation& obs) {
  Episode& ep = *ep_;
  const sim::SimConfig& cell = ep.scenario->sim;
  const vpHomogeneousMatrix& w_M_b = cell.arm.w_M_b;
  int best = -1;
  double best_d = 1e9;
  auto wait = [&](const std::string& why) {
    if (why != ep.waiting_for) spdlog::debug("learned: t {:.2f} s, no object chosen: {}", obs.t, why);
    ep.waiting_for = why;
    return false;
  };
  for (std::size_t k = 0; k < ep.tracks.size(); ++k) {
    const Track& t = ep.tracks[k];
    if (t.handled) continue;
    if (t.class_frames < config_.class_frames) {  // wait until every class is settled
      return wait("tag " + std::to_string(t.tag.id) + " classified in " + std::to_string(t.class_frames) +
                  " of " + std::to_string(config_.class_frames) + " frames");
    }
    const vpHomogeneousMatrix w_M_o = object_from_tag(ep.classes.geometry[static_cast<std::size_t>(t.cls())], t.w_M_t);
    bool in_a_bin = false;
    for (std::size_t b = 0; b < cell.bins.size(); ++b) in_a_bin |= inside_bin(cell.bins[b], bin_pose(b), w_M_o);
    if (in_a_bin) continue;
    const double d = std::hypot(w_M_o[0][3] - w_M_b[0][3], w_M_o[1][3] - w_M_b[1][3]);
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(k);
    }
  }
  if (best < 0) return wait(std::to_string(ep.tracks.size()) + " object(s) seen, each handled or in a bin");
  ep.waiting_for.clear();
  const Track& t = ep.tracks[static_cast<std::size_t>(best)];
  const auto c = static_cast<std::size_t>(t.cls());
  const auto b = static_cast<std::size_t>(ep.classes.bin[c]);
  // Slots: as many as objects of this bin's classes are in view; the next free one.
  std::size_t for_bin = 0;
  for (const Track& o : ep.tracks) for_bin += ep.classes.bin[static_cast<std::size_t>(o.cls())] == static_cast<int>(b);
  const std::vector<vpHomogeneousMatrix> slots = bin_slots(cell.bins[b], std::max<std::size_t>(for_bin, 1));
  const vpHomogeneousMatrix& k_M_slot =
      slots[std::min<std::size_t>(static_cast<std::size_t>(ep.started_in_bin[b]), slots.size() - 1)];
  ++ep.started_in_bin[b];
  if (!ep.driver) {
    const ScenarioCamera& wrist = (*obs.cameras)[static_cast<std::size_t>(ep.wrist)];
    ep.driver = std::make_unique<ServoDriver>(config_.skill, wrist.view.cam, obs.arm->e_M_c(), obs.e_M_tcp);
  }
  ep.k_M_slot = k_M_slot;
  ep.target_lying = t.fell ? t.lying : std::nullopt;  // taken again after it came to rest outside a bin
  ep.driver->start(t.tag, cell.bins[b].tag,
                   ep.target_lying ? lying_pick_place_task(*ep.target_lying, cell.bins[b], k_M_slot)
                                   : pick_place_task(ep.classes.geometry[c], cell.bins[b], k_M_slot),
                   1.0 / ep.scenario->control_rate);
  ep.decider->start_object();
  ep.homing->start(command_in_force(ep.sent, obs.arm->qdot()));  // at once home for the first object
  ep.target = best;
  ep.last.reset();
  ep.tcp_M_tag.reset();
  ep.w_M_window.reset();
  spdlog::debug("learned: target tag {} as '{}' (votes {:.2f}) into '{}'", t.tag.id, ep.classes.classes[c],
                t.votes[c], cell.bins[b].name);
  return true;
}

// The target fell: home, out of the scene camera's way; once the scene camera has seen it at
// rest, or the wrist camera's tour around where it fell has (or has not), the skill takes it
// again from approach, blind if it lies on its side (after a homing move). Returns true when
// the policy goes on this tick; false with `action` set while it waits.
bool LearnedPolicy::recover_fallen(const Observation& obs, Action* action) {
  Episode& ep = *ep_;
  const sim::ArmInterface& arm = *obs.arm;
  const double period = 1.0 / ep.scenario->control_rate;
  Track& t = ep.tracks[static_cast<std::size_t>(ep.target)];
  Episode::Fall& fall = *ep.fall;
  // A lost tag is only looked for by the tour: the scene camera's sighting is what failed.
  bool found = !fall.lost && t.seen_tick >= fall.settled_tick;
  if (!found && ep.search && ep.search->active()) {
    const auto wrist = static_cast<std::size_t>(ep.wrist);
    std::vector<perception::TagDetection> tags;
    ep.wrist_detector->reset();  // the whole image every tick of the tour: nothing to track yet
    if (detect_tags(obs, wrist, *ep.wrist_detector, ep.wrist_hold, "policy/tag detection wrist", &tags)) {
      const std::optional<FallenSighting> sighting =
          sight_fallen_object(tags, t.tag, ep.classes.geometry[static_cast<std::size_t>(t.cls())],
                              (*obs.cameras)[wrist].view.cam, ep.scenario->sim.arm.w_M_b * arm.b_M_e() * arm.e_M_c());
      if (sighting) {
        t.w_M_t = sighting->w_M_t;
        t.lying = sighting->lying;
        t.seen_tick = ep.ticks;
        found = true;
        spdlog::debug("learned: t {:.2f} s, the wrist camera found tag {}{}", obs.t, t.tag.id,
                      t.lying ? ", lying on its side" : "");
      }
    }
  }
  const bool tour_over = fall.searched && !(ep.search && ep.search->active());
  const auto c = static_cast<std::size_t>(t.cls());
  const auto b = static_cast<std::size_t>(ep.classes.bin[c]);
  const sim::BinConfig& bin = ep.scenario->sim.bins[b];
  const vpHomogeneousMatrix w_M_o = object_from_tag(ep.classes.geometry[c], t.w_M_t);
  if (tour_over && !found && fall.changed_at && !t.lying) {
    // No camera reads its tag: most likely it faces the table. Grasped blind where the scene
    // changed; a retry after a failed grasp takes it there again.
    const vpHomogeneousMatrix& w_M_b = ep.scenario->sim.arm.w_M_b;
    const vpTranslationVector w_p = world_point(w_M_b, *fall.changed_at).getTranslationVector();
    std::vector<vpHomogeneousMatrix> w_M_bins;
    for (std::size_t k = 0; k < ep.scenario->sim.bins.size(); ++k) w_M_bins.push_back(bin_pose(k));
    t.lying = unseen_grasp(ep.classes.geometry[c], w_p,
                           unseen_grasp_yaw(w_p, w_M_b.getTranslationVector(), ep.scenario->sim.bins, w_M_bins));
    if (t.lying) ++blind_at_change_;
  }
  // Dropped above its bin, and nothing changed outside the bins nor did any camera read its tag:
  // it lies in the bin, its tag hidden by the walls or turned away.
  const bool unseen_in_bin =
      tour_over && !found && !fall.lost && !fall.changed_at &&
      inside_bin(bin, bin_pose(b), world_point(ep.scenario->sim.arm.w_M_b, fall.b_point));
  const bool seen_in_bin =
      found && inside_bin(bin, bin_pose(b), w_M_o) && w_M_o[2][3] < sim::half_height(ep.classes.geometry[c]) + 0.02;
  if (seen_in_bin || unseen_in_bin) {
    // It fell into its bin (in transport, above it), down to its floor, not onto a rim: placed.
    spdlog::debug("learned: t {:.2f} s, tag {} fell into its bin{}", obs.t, t.tag.id,
                  unseen_in_bin ? ": dropped above it, not seen outside" : "");
    if (unseen_in_bin) ++unseen_in_bin_;
    t.handled = true;
    t.placed_t = obs.t;
    ep.target = -1;
    ep.fall.reset();
    if (ep.search) ep.search->stop();
    ep.homing->start(command_in_force(ep.sent, arm.qdot()));
    const auto qdot = ep.homing->tick(arm.q(), period);
    action->qdot = qdot ? *qdot : braking_stop(ep.sent, arm.dof(), config_.skill.servo.max_joint_acceleration, period);
    action->gripper = config_.skill.gripper_open;
    action->phase = std::string(control::phase_name(Phase::kRetreat));
    return false;
  }
  if (found || tour_over) {
    // Found by the tour, the wrist camera looks at it from close by: the skill starts there,
    // from rest. Otherwise the arm is at home or on its way, or wherever the tour ended.
    const bool toured_to_it = found && ep.search && ep.search->active();
    ep.target_lying = t.lying;
    ep.driver->start(t.tag, bin.tag,
                     t.lying ? lying_pick_place_task(*t.lying, bin, ep.k_M_slot)
                             : pick_place_task(ep.classes.geometry[c], bin, ep.k_M_slot),
                     period);
    if (!fall.lost) ep.decider->start_object();  // a slip is not a failed attempt; a lost tag is
    ep.last.reset();
    ep.tcp_M_tag.reset();
    ep.w_M_window.reset();
    if (ep.search) ep.search->stop();
    ep.fall.reset();
    if (toured_to_it) {
      ep.stop_before_skill = true;
    } else {
      ep.homing->start(command_in_force(ep.sent, arm.qdot()));
    }
    spdlog::debug("learned: t {:.2f} s, tag {} taken again{}", obs.t, t.tag.id,
                  found    ? (t.lying ? ", lying on its side: blind" : "")
                  : t.lying ? ", not seen again: blind where the scene changed"
                            : ", not seen again");
    return true;  // homing, or stopping, from this tick on
  }
  action->gripper = config_.skill.gripper_open;
  action->phase = std::string(control::phase_name(Phase::kApproach));
  if (ep.search && ep.search->active()) {
    action->qdot = ep.search->tick(arm, period);
    return false;
  }
  const auto qdot = ep.homing->active() ? ep.homing->tick(arm.q(), period) : std::nullopt;
  action->qdot = qdot ? *qdot : braking_stop(ep.sent, arm.dof(), config_.skill.servo.max_joint_acceleration, period);
  // A lost tag has nothing to settle: the tour starts at once.
  const bool settled = fall.looked_at_rest && obs.t - fall.t >= config_.fall_settle_s + config_.search_after_s;
  if (!qdot && (fall.lost || settled)) {
    // Not seen at rest from a clear view: the wrist camera looks around where the scene
    // changed, else where it fell.
    if (!ep.search) ep.search = std::make_unique<FallenObjectSearch>(config_.skill, arm.e_M_c(), config_.search);
    // The tour's first command comes next tick, after this one's stop.
    ep.search->start(fall.changed_at ? *fall.changed_at : fall.b_point, arm, action->qdot);
    fall.searched = true;
    spdlog::debug("learned: t {:.2f} s, looking for tag {} with the wrist camera {}", obs.t, t.tag.id,
                  fall.changed_at ? "where the scene changed" : fall.lost ? "where it was last seen" : "where it fell");
  }
  return false;
}

Action LearnedPolicy::act(const Observation& obs) {
  Action action = decide(obs);
  // The command in force: where a homing move or the skill takes over, it starts from it.
  if (ep_) ep_->sent = action.qdot;
  return action;
}

Action LearnedPolicy::decide(const Observation& obs) {
  Action action;
  const sim::ArmInterface* arm = obs.arm;
  if (arm != nullptr) action.qdot = vpColVector(static_cast<unsigned int>(arm->dof()), 0.0);
  action.gripper = config_.skill.gripper_open;
  if (!ep_ || arm == nullptr || obs.cameras == nullptr) return action;
  Episode& ep = *ep_;
  try {
    const auto scene = static_cast<std::size_t>(ep.scene);
    if (ep.ticks % config_.scene_every == 0 && scene < obs.images.size() && !obs.images[scene].empty()) {
      look(obs);
    }
    if (ep.ticks == 0) ep.homing->set_home(arm->q());
    ++ep.ticks;

    if (!ep.finished && ep.target >= 0 && !ep.fall) {
      const PhaseDecision d = ep.decider->update(ep.last ? &*ep.last : nullptr, arm->holding(), obs.t);
      const bool failed = ep.last && ep.last->status == control::SkillStatus::kFailed;
      if (d.change != PhaseChange::kNone) {
        static constexpr const char* kWhy[] = {"", "cnn", "fallback", "retry", "release"};
        spdlog::debug("learned: t {:.2f} s, tag {}: {} ({}{}{}), cnn at {}", obs.t,
                      ep.tracks[static_cast<std::size_t>(ep.target)].tag.id,
                      d.object_done ? "done" : d.object_failed ? "given up" : control::phase_name(d.phase),
                      kWhy[static_cast<int>(d.change)], failed ? ": " : "",
                      failed ? control::failure_name(ep.last->failure) : "", control::phase_name(ep.decider->cnn_phase()));
      }
      if (d.restart_skill) ep.driver->restart_phase();
      if (d.change == PhaseChange::kRetry && ep.was_holding && !arm->holding() && !d.object_failed) {
        // Dropped: where it lies now is for the cameras to find, not the last sighting's.
        Episode::Fall fall;
        fall.b_point = table_point_below(ep.scenario->sim.arm.w_M_b, arm->b_M_e() * obs.e_M_tcp);
        fall.t = obs.t;
        fall.settled_tick = ep.ticks + static_cast<long>(std::ceil(config_.fall_settle_s * ep.scenario->control_rate));
        ep.fall = fall;
        Track& t = ep.tracks[static_cast<std::size_t>(ep.target)];
        t.fell = true;
        t.lying.reset();
        ep.homing->start(command_in_force(ep.sent, arm->qdot()));
        spdlog::debug("learned: t {:.2f} s, tag {} dropped, waiting to see it again", obs.t, t.tag.id);
      }
      // A failed phase retried with nothing ever held: the attempt failed before the grasp held.
      const bool failed_empty_handed = d.change == PhaseChange::kRetry && failed && !arm->holding() && !ep.was_holding;
      const bool lost_tag = failed_empty_handed && !d.object_failed &&
                            ep.last->failure == control::SkillFailure::kFeaturesLost &&
                            (ep.last->phase == Phase::kApproach || ep.last->phase == Phase::kPreGrasp);
      if (lost_tag) {
        // A retry from where the tag was lost sees what the failed attempt saw: look again first.
        const Track& t = ep.tracks[static_cast<std::size_t>(ep.target)];
        const vpTranslationVector w_t = t.w_M_t.getTranslationVector();
        Episode::Fall lost;
        lost.lost = true;
        lost.b_point = (ep.scenario->sim.arm.w_M_b.inverse() * vpHomogeneousMatrix(w_t[0], w_t[1], 0, 0, 0, 0))
                           .getTranslationVector();
        lost.t = obs.t;
        ep.fall = lost;
        ++looked_again_;
        spdlog::debug("learned: t {:.2f} s, tag {} lost in {}, looking for it with the wrist camera", obs.t,
                      t.tag.id, control::phase_name(ep.last->phase));
      }
      // A grasp that closed on nothing, of an object whose class the CNN was unsure of: the pads
      // went where that class's shape would be. Taken again as the runner-up class.
      const bool missed_grasp = failed_empty_handed && ep.last->phase == Phase::kGrasp && !ep.target_lying;
      if (missed_grasp) {
        Track& t = ep.tracks[static_cast<std::size_t>(ep.target)];
        if (const std::optional<int> other = t.close_runner_up(config_.runner_up_share)) {
          const auto was = static_cast<std::size_t>(t.cls());
          spdlog::debug("learned: t {:.2f} s, tag {}: the grasp as '{}' missed; taken again as '{}' (votes {:.2f} to {:.2f})",
                        obs.t, t.tag.id, ep.classes.classes[was], ep.classes.classes[static_cast<std::size_t>(*other)],
                        t.votes[was], t.votes[static_cast<std::size_t>(*other)]);
          t.ruled_out.resize(t.votes.size(), false);
          t.ruled_out[was] = true;
          ++reclassified_;
          ep.target = -1;  // chosen again, with its new class's grasp, bin and attempts
        }
      }
      if (ep.target >= 0 && (d.object_done || d.object_failed)) {
        Track& t = ep.tracks[static_cast<std::size_t>(ep.target)];
        t.handled = true;
        if (d.object_done) t.placed_t = obs.t;
        given_up_ += d.object_failed ? 1 : 0;
        ep.target = -1;
      }
    }
    if (!ep.finished && ep.target < 0 && !choose_target(obs)) {
      const bool settling = std::any_of(ep.tracks.begin(), ep.tracks.end(), [&](const Track& t) {
        return !t.handled && t.class_frames < config_.class_frames;
      });
      if (!settling && (!ep.tracks.empty() || obs.t - ep.last_object_seen_t > config_.give_up_s)) {
        ep.finished = true;
      }
    }
    const double period = 1.0 / ep.scenario->control_rate;
    // No object to handle (yet, or any more): come to rest within the acceleration limit,
    // then, if every object is done, say so.
    const vpColVector rest = braking_stop(ep.sent, arm->dof(), config_.skill.servo.max_joint_acceleration, period);
    if (ep.finished) {
      action.qdot = rest;
      action.done = rest.frobeniusNorm() == 0;
      action.phase = std::string(control::phase_name(Phase::kRetreat));
      return action;
    }
    if (ep.target < 0) {  // still classifying what the scene camera shows
      action.qdot = rest;
      return action;
    }
    if (ep.fall && !recover_fallen(obs, &action)) return action;
    if (ep.homing->active()) {
      if (const auto qdot = ep.homing->tick(arm->q(), 1.0 / ep.scenario->control_rate)) {
        action.qdot = *qdot;  // the skill waits: no command of it yet, so the phase stays
        action.phase = std::string(control::phase_name(Phase::kApproach));
        return action;
      }
    }
    if (ep.stop_before_skill) {
      // The skill takes over from rest: its servo, started from the tour's moving command,
      // exceeded the acceleration limit by 4e-5 rad/s^2 (seed 7607 at slip=0.3).
      if (rest.frobeniusNorm() > 0) {
        action.qdot = rest;
        action.phase = std::string(control::phase_name(Phase::kApproach));
        return action;
      }
      ep.stop_before_skill = false;
    }

    const Track& t = ep.tracks[static_cast<std::size_t>(ep.target)];
    const vpHomogeneousMatrix b_M_w = ep.scenario->sim.arm.w_M_b.inverse();
    std::optional<vpHomogeneousMatrix> b_M_target, b_M_bin;
    if (!arm->holding()) b_M_target = b_M_w * (ep.target_lying ? ep.target_lying->w_M_top : t.w_M_t);
    const auto b = static_cast<std::size_t>(ep.classes.bin[static_cast<std::size_t>(t.cls())]);
    const sim::BinConfig& bin = ep.scenario->sim.bins[b];
    // The bin tag as last seen by the scene camera, else where the scenario puts it.
    b_M_bin = b_M_w * bin_pose(b) * sim::bin_M_tag(bin);

    const auto wrist = static_cast<std::size_t>(ep.wrist);
    std::vector<perception::TagDetection> tags;
    const bool wrist_seen = detect_tags(obs, wrist, *ep.wrist_detector, ep.wrist_hold, "policy/tag detection wrist", &tags);
    ScopedStage servo_stage(obs.profile, "policy/servo");
    if (ep.sent.size() == arm->dof()) ep.driver->continue_from(ep.sent);  // after homing: from its command
    const control::SkillCommand cmd =
        ep.driver->tick(wrist_seen ? &tags : nullptr, *arm, b_M_target, b_M_bin, ep.decider->phase());
    ep.last = cmd;
    action.qdot = cmd.qdot;
    action.gripper = cmd.gripper;
    action.phase = std::string(control::phase_name(cmd.phase));

    // Where the object's tag sits in the gripper, for its crop while the gripper hides it.
    const bool holding = arm->holding();
    if (holding && !ep.was_holding) {
      const vpHomogeneousMatrix w_M_tcp = ep.scenario->sim.arm.w_M_b * arm->b_M_e() * obs.e_M_tcp;
      ep.tcp_M_tag = w_M_tcp.inverse() * t.w_M_t;
    }
    ep.was_holding = holding;
  } catch (const std::exception& e) {
    spdlog::warn("learned: tick failed, braking to a stop: {}", e.what());
    action.qdot = braking_stop(ep_->sent, action.qdot.size(), config_.skill.servo.max_joint_acceleration,
                               1.0 / ep_->scenario->control_rate);
  }
  return action;
}

}  // namespace vbc::app
