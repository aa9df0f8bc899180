#include "vbc/app/loop/expert_policy.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>
#include <visp3/core/vpImage.h>
#include <visp3/core/vpImageConvert.h>

#include "vbc/app/io/frame_source.hpp"
#include "vbc/app/loop/command_in_force.hpp"
#include "vbc/app/loop/fallen_object_search.hpp"
#include "vbc/app/loop/flat_tag.hpp"
#include "vbc/app/loop/frame_hold.hpp"
#include "vbc/app/loop/lying_object.hpp"
#include "vbc/app/loop/scene_change.hpp"
#include "vbc/app/loop/search_windows.hpp"
#include "vbc/app/loop/servo_driver.hpp"
#include "vbc/perception/tag_family.hpp"
#include "vbc/perception/tag_pose.hpp"

namespace vbc::app {

using control::Phase;
using control::SkillStatus;

namespace {

// ExpertConfig::plan: the bin of every object (-1 when unplanned) and the order of the steps.
void apply_plan(const Scenario& scenario, const std::vector<ExpertConfig::PlanStep>& plan,
                std::vector<int>* bin_of, std::vector<std::size_t>* order) {
  const sim::SimConfig& cell = scenario.sim;
  bin_of->assign(cell.objects.size(), -1);
  for (std::size_t k = 0; k < plan.size(); ++k) {
    const std::string where = "ExpertConfig::plan[" + std::to_string(k) + "]";
    const auto o = std::find_if(cell.objects.begin(), cell.objects.end(),
                                [&](const sim::ObjectConfig& x) { return x.name == plan[k].object; });
    const auto b = std::find_if(cell.bins.begin(), cell.bins.end(),
                                [&](const sim::BinConfig& x) { return x.name == plan[k].bin; });
    if (o == cell.objects.end() || b == cell.bins.end()) {
      throw std::invalid_argument(where + " = {" + plan[k].object + ", " + plan[k].bin +
                                  "}. Violated constraint: an object and a bin of scenario '" +
                                  scenario.path + "'");
    }
    const auto i = static_cast<std::size_t>(o - cell.objects.begin());
    if ((*bin_of)[i] >= 0) {
      throw std::invalid_argument(where + ".object = " + plan[k].object +
                                  ". Violated constraint: each object planned once");
    }
    (*bin_of)[i] = static_cast<int>(b - cell.bins.begin());
    order->push_back(i);
  }
}

double wrap_half_turn(double a) {  // to [-pi/2, pi/2): an axis, not a direction
  a = std::fmod(a + M_PI / 2, M_PI);
  if (a < 0) a += M_PI;
  return a - M_PI / 2;
}

}  // namespace

nlohmann::json grasp_json(const GraspAlignment& g) {
  return {{"seed", g.seed}, {"object", g.object}, {"horizontal_m", g.horizontal_m},
          {"vertical_m", g.vertical_m}, {"yaw_rad", g.yaw_rad}};
}

nlohmann::json grasp_alignment_report(const std::vector<GraspAlignment>& grasps) {
  std::vector<double> h, v, y;
  nlohmann::json each = nlohmann::json::array();
  for (const GraspAlignment& g : grasps) {
    h.push_back(g.horizontal_m);
    v.push_back(std::fabs(g.vertical_m));
    y.push_back(g.yaw_rad);
    each.push_back(grasp_json(g));
  }
  auto summary = [](std::vector<double> x) {
    const ErrorSummary s = summarize(std::move(x));
    return nlohmann::json{{"count", s.count}, {"mean", s.mean}, {"median", s.median},
                          {"p95", s.p95}, {"max", s.max}};
  };
  return {{"horizontal_m", summary(h)}, {"abs_vertical_m", summary(v)}, {"yaw_rad", summary(y)},
          {"grasps", each}};
}

std::string grasp_alignment_summary(const std::vector<GraspAlignment>& grasps) {
  std::vector<double> h, y;
  for (const GraspAlignment& g : grasps) {
    h.push_back(g.horizontal_m * 1e3);
    y.push_back(g.yaw_rad * 180.0 / M_PI);
  }
  const ErrorSummary sh = summarize(h), sy = summarize(y);
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "grasp alignment over %zu grasps: horizontal mean %.2f, median %.2f, p95 %.2f, "
                "max %.2f mm; yaw mean %.2f, p95 %.2f, max %.2f deg",
                sh.count, sh.mean, sh.median, sh.p95, sh.max, sy.mean, sy.p95, sy.max);
  return buf;
}

struct ExpertPolicy::Episode {
  FrameHold wrist_hold;  // a lost wrist frame: the last detections stand in for a few ticks
  vpColVector sent;  // the joint speeds this policy commanded last
  const Scenario* scenario = nullptr;
  std::uint64_t seed = 0;
  int wrist = -1, scene = -1;  // camera indices
  std::unique_ptr<perception::RegionTagDetector> scene_detector, wrist_detector;
  std::unique_ptr<ServoDriver> driver;  // the wrist camera and the skill, one object at a time
  std::vector<int> bin_of;      // bin of each object; -1: not in the plan, left alone
  std::vector<std::size_t> order;  // objects in the order they are handled
  std::vector<vpHomogeneousMatrix> k_M_slot;  // place point of each object in its bin
  std::vector<bool> handled;
  std::vector<std::pair<perception::TagDetection, vpHomogeneousMatrix>> scene_tags;  // b_M_t
  int target = -1;
  bool object_over = false;
  bool dropped = false;  // the target fell from the gripper: chosen again once seen again
  std::vector<bool> fell;  // per object: it fell from the gripper (and may lie on its side)
  std::vector<std::optional<LyingGrasp>> lying;  // per object that fell: lying, as last seen
  std::optional<LyingGrasp> target_lying;  // the target lies on its side: grasped blind
  // Per object that fell and is not looked for yet: the point below the TCP when it fell, on
  // the table, in the base frame.
  std::vector<std::optional<vpTranslationVector>> fell_at;
  std::vector<double> fell_t;  // per object that fell: when [s]
  cv::Mat scene_at_start;       // the scene camera's first image, the arm at home
  std::vector<vpTranslationVector> start_w;  // per object: where it stood then (world)
  // Per object that fell, not known: where the scene camera's view changed unexplained, seen
  // from home at rest (base frame, on the table): the tour's centre rather than fell_at.
  std::vector<std::optional<vpTranslationVector>> changed_at;
  std::unique_ptr<FallenObjectSearch> search;  // the wrist camera's tour around fell_at
  int searched = -1;  // the object the tour looks for
  bool waiting = false;  // every object left is one the scene camera has not found (yet)
  std::optional<double> still_since;  // waiting at home since
  bool finished = false;
  int attempts = 0;
  Phase phase = Phase::kApproach;
  std::optional<double> goal_since;  // when the skill reached the phase's goal (goal_dwell_s)
  std::optional<control::SkillCommand> last;
  bool was_holding = false;
  long ticks = 0;
  std::vector<ServoTraceSample> trace;
  bool plotted = false;
  std::unique_ptr<control::JointHoming> homing;  // back to the start posture between objects
};

ExpertPolicy::ExpertPolicy(ExpertConfig config) : config_(std::move(config)) {
  control::validate(config_.skill);
  config_.detector.validate();
  config_.scene_search.validate();
  config_.wrist_search.validate();
  if (config_.max_attempts < 1) {
    throw std::invalid_argument("ExpertConfig::max_attempts = " +
                                std::to_string(config_.max_attempts) +
                                ". Violated constraint: max_attempts >= 1");
  }
  config_.home.validate();
  config_.search.validate();
  if (!(config_.fall_settle_s >= 0 && std::isfinite(config_.fall_settle_s))) {
    throw std::invalid_argument("ExpertConfig::fall_settle_s = " + std::to_string(config_.fall_settle_s) +
                                ". Violated constraint: fall_settle_s >= 0");
  }
  if (!(config_.search_after_s >= 0 && std::isfinite(config_.search_after_s))) {
    throw std::invalid_argument("ExpertConfig::search_after_s = " + std::to_string(config_.search_after_s) +
                                ". Violated constraint: search_after_s >= 0");
  }
  if (!(config_.goal_dwell_s >= 0 && std::isfinite(config_.goal_dwell_s))) {
    throw std::invalid_argument("ExpertConfig::goal_dwell_s = " + std::to_string(config_.goal_dwell_s) +
                                ". Violated constraint: goal_dwell_s >= 0");
  }
  if (config_.scene_every < 1) {
    throw std::invalid_argument("ExpertConfig::scene_every = " +
                                std::to_string(config_.scene_every) +
                                ". Violated constraint: scene_every >= 1");
  }
}

ExpertPolicy::~ExpertPolicy() {
  try {
    flush_plot();
  } catch (const std::exception& e) {
    spdlog::warn("expert: {}", e.what());
  }
}

nlohmann::json ExpertPolicy::report_config() const {
  return {{"expert", {{"full_search_every", {{"scene", config_.scene_search.full_search_every},
                                             {"wrist", config_.wrist_search.full_search_every}}},
                      {"goal_dwell_s", config_.goal_dwell_s}}}};
}

nlohmann::json ExpertPolicy::episode_stats() const {
  nlohmann::json mine = nlohmann::json::array();
  if (ep_) {
    for (const GraspAlignment& g : alignments_) {
      if (g.seed == ep_->seed) mine.push_back(grasp_json(g));
    }
  }
  return {{"grasps", mine}};
}

void ExpertPolicy::flush_plot() {
  if (!ep_ || ep_->plotted || plot_dir_.empty() || ep_->trace.empty()) return;
  ep_->plotted = true;
  char name[64];
  std::snprintf(name, sizeof name, "episode_%06llu.png",
                static_cast<unsigned long long>(ep_->seed));
  write_servo_plot(plot_dir_ / name, ep_->trace,
                   "expert, " + ep_->scenario->name + ", seed " + std::to_string(ep_->seed));
}

void ExpertPolicy::reset(const Scenario& scenario, std::uint64_t seed) {
  flush_plot();
  auto ep = std::make_unique<Episode>();
  ep->scenario = &scenario;
  ep->seed = seed;
  ep->wrist = first_camera(scenario, true);
  ep->scene = first_camera(scenario, false);
  if (ep->wrist < 0) {
    throw std::invalid_argument("scenario '" + scenario.path +
                                "': the expert needs a wrist camera (cameras[].mount: wrist)");
  }
  const sim::SimConfig& cell = scenario.sim;
  if (!config_.plan.empty()) apply_plan(scenario, config_.plan, &ep->bin_of, &ep->order);
  for (std::size_t i = 0; i < cell.objects.size() && config_.plan.empty(); ++i) {
    if (cell.objects[i].distractor) {  // scenery: not handled
      ep->bin_of.push_back(-1);
      continue;
    }
    int bin = -1;
    for (std::size_t b = 0; b < cell.bins.size() && bin < 0; ++b) {
      const auto& cls = cell.bins[b].classes;
      if (std::find(cls.begin(), cls.end(), cell.objects[i].class_name) != cls.end()) {
        bin = static_cast<int>(b);
      }
    }
    if (bin < 0) {
      throw std::invalid_argument("scenario '" + scenario.path + "': no bin accepts objects[" +
                                  std::to_string(i) + "] of class '" +
                                  cell.objects[i].class_name + "'");
    }
    ep->bin_of.push_back(bin);
    ep->order.push_back(i);
  }
  // Slots: the objects of one bin side by side along its y axis.
  ep->k_M_slot.resize(cell.objects.size());
  for (std::size_t b = 0; b < cell.bins.size(); ++b) {
    std::vector<std::size_t> mine;
    for (std::size_t i = 0; i < cell.objects.size(); ++i) {
      if (ep->bin_of[i] == static_cast<int>(b)) mine.push_back(i);
    }
    const std::vector<vpHomogeneousMatrix> slots = bin_slots(cell.bins[b], mine.size());
    for (std::size_t j = 0; j < mine.size(); ++j) ep->k_M_slot[mine[j]] = slots[j];
  }
  ep->handled.assign(cell.objects.size(), false);
  ep->fell.assign(cell.objects.size(), false);
  ep->lying.assign(cell.objects.size(), std::nullopt);
  ep->fell_at.assign(cell.objects.size(), std::nullopt);
  ep->fell_t.assign(cell.objects.size(), 0.0);
  ep->changed_at.assign(cell.objects.size(), std::nullopt);
  ep->start_w.assign(cell.objects.size(), vpTranslationVector());
  for (std::size_t i = 0; i < cell.objects.size(); ++i) ep->handled[i] = ep->bin_of[i] < 0;
  perception::TagDetectorConfig d = config_.detector;
  d.families = scenario_tag_families(cell);
  if (d.families.empty()) d.families.push_back(perception::TagFamily::k36h11);
  ep->scene_detector = std::make_unique<perception::RegionTagDetector>(d, config_.scene_search);
  ep->wrist_detector = std::make_unique<perception::RegionTagDetector>(d, config_.wrist_search);
  ep->homing = std::make_unique<control::JointHoming>(config_.home, config_.skill.servo.max_joint_velocity,
                                                      config_.skill.servo.max_joint_acceleration);
  ep_ = std::move(ep);
}

bool ExpertPolicy::wants_image(std::size_t camera, long tick) const {
  if (!ep_) return true;
  if (static_cast<int>(camera) == ep_->wrist) return true;
  return static_cast<int>(camera) == ep_->scene && tick % config_.scene_every == 0;
}

Action ExpertPolicy::act(const Observation& obs) {
  Action action = decide(obs);
  // The command in force: where a homing move or the skill takes over, it starts from it.
  if (ep_) ep_->sent = action.qdot;
  return action;
}

Action ExpertPolicy::decide(const Observation& obs) {
  Action action;
  const sim::ArmInterface* arm = obs.arm;
  if (arm != nullptr) action.qdot = vpColVector(static_cast<unsigned int>(arm->dof()), 0.0);
  if (!ep_ || arm == nullptr || obs.truth == nullptr || obs.cameras == nullptr) return action;
  Episode& ep = *ep_;
  const GroundTruth& truth = *obs.truth;
  const std::size_t n = truth.objects.size();
  if (ep.handled.size() != n || ep.bin_of.size() != n) return action;  // not this scenario
  try {
    auto placed = [&](std::size_t i) {
      const sim::BinConfig& bin = truth.bins.at(static_cast<std::size_t>(ep.bin_of[i])).config;
      const vpHomogeneousMatrix k_M_o = bin.w_M_k.inverse() * truth.objects[i].w_M_o;
      // As the episode's success counts it: inside the walls, and down on the floor (an object
      // that fell onto a wall's rim is not placed). One still falling into it is not yet.
      return std::fabs(k_M_o[0][3]) < 0.5 * bin.inner_size[0] &&
             std::fabs(k_M_o[1][3]) < 0.5 * bin.inner_size[1] &&
             truth.objects[i].w_M_o[2][3] < sim::half_height(truth.objects[i].config) + 0.01 &&
             truth.grasped != static_cast<int>(i);
    };
    // A fallen object the scene camera has not found, whose tour has not started: where the
    // scene changed since the start, and no bin, object start or known object explains it.
    auto locate_by_change = [&](const cv::Mat& image, const vpHomogeneousMatrix& w_M_c) {
      std::vector<Footprint> explained;
      for (const auto& b : truth.bins) explained.push_back(bin_footprint(b.config, b.config.w_M_k));
      for (std::size_t k = 0; k < n; ++k) {
        explained.push_back(object_footprint(truth.objects[k].config, ep.start_w[k]));
        if (const auto it = std::find_if(ep.scene_tags.begin(), ep.scene_tags.end(),
                                         [&](const auto& e) { return same_tag(e.first, truth.objects[k].config.tag); });
            it != ep.scene_tags.end() && static_cast<int>(k) != ep.target) {
          explained.push_back(object_footprint(truth.objects[k].config, (truth.w_M_b * it->second).getTranslationVector()));
        }
      }
      const ScenarioCamera& cam = (*obs.cameras)[static_cast<std::size_t>(ep.scene)];
      for (std::size_t i = 0; i < n; ++i) {
        if (!ep.fell_at[i] || ep.changed_at[i]) continue;
        ep.changed_at[i] = fallen_object_by_change(ep.scene_at_start, image, cam.view.cam, w_M_c, truth.w_M_b,
                                                   truth.objects[i].config, explained);
        if (!ep.changed_at[i]) continue;
        spdlog::debug("expert: t {:.2f} s, the scene changed at ({:.3f}, {:.3f}) m in the base frame: {} may lie there",
                      obs.t, (*ep.changed_at[i])[0], (*ep.changed_at[i])[1], truth.objects[i].name);
      }
    };
    const double period = 1.0 / ep.scenario->control_rate;
    const vpHomogeneousMatrix e_M_c = arm->e_M_c();
    if (!ep.search) ep.search = std::make_unique<FallenObjectSearch>(config_.skill, e_M_c, config_.search);

    // Fixed scene camera: rough tag poses in the arm base, kept when a tag is hidden.
    if (ep.scene >= 0 && ep.ticks % config_.scene_every == 0 &&
        static_cast<std::size_t>(ep.scene) < obs.images.size() && !obs.images[ep.scene].empty()) {
      const ScenarioCamera& cam = (*obs.cameras)[static_cast<std::size_t>(ep.scene)];
      std::vector<perception::TagDetection> scene_tags;
      const bool at_rest_home = ep.ticks == 0 || (ep.waiting && ep.still_since && !ep.search->active());
      if (at_rest_home) obs.need_all(static_cast<std::size_t>(ep.scene));
      if (ep.ticks == 0) {
        ep.scene_at_start = obs.images[ep.scene].clone();
        for (std::size_t k = 0; k < n; ++k) ep.start_w[k] = truth.objects[k].w_M_o.getTranslationVector();
      }
      if (at_rest_home && ep.ticks > 0) locate_by_change(obs.images[ep.scene], obs.w_M_c[ep.scene]);
      need_search_windows(obs, static_cast<std::size_t>(ep.scene), *ep.scene_detector);
      {
        ScopedStage stage(obs.profile, "policy/tag detection scene");
        scene_tags = ep.scene_detector->detect(to_grey(obs.images[ep.scene]));
      }
      ScopedStage stage(obs.profile, "policy/tag pose scene");
      for (const perception::TagDetection& d : scene_tags) {
        double size = 0;
        int object = -1;
        for (std::size_t k = 0; k < truth.objects.size(); ++k) {
          const sim::ObjectConfig& o = truth.objects[k].config;
          if (o.distractor || !same_tag(d, o.tag)) continue;
          size = o.tag.size;
          object = static_cast<int>(k);
        }
        for (const auto& b : truth.bins) size = same_tag(d, b.config.tag) ? b.config.tag.size : size;
        if (size <= 0) continue;
        // A fallen object still bouncing or rolling: its pose is not where it will lie.
        if (object >= 0 && ep.fell[static_cast<std::size_t>(object)] &&
            obs.t - ep.fell_t[static_cast<std::size_t>(object)] < config_.fall_settle_s) {
          continue;
        }
        try {
          const perception::TagPose pose = perception::estimate_tag_pose(d.corners, cam.view.cam, size);
          const vpHomogeneousMatrix b_M_t = truth.w_M_b.inverse() * level_tag_pose(pose, obs.w_M_c[ep.scene]);
          if (object >= 0 && ep.fell[static_cast<std::size_t>(object)]) {
            ep.lying[static_cast<std::size_t>(object)] =
                lying_grasp(truth.objects[static_cast<std::size_t>(object)].config, pose, obs.w_M_c[ep.scene]);
          }
          auto it = std::find_if(ep.scene_tags.begin(), ep.scene_tags.end(), [&](const auto& e) {
            return e.first.family == d.family && e.first.id == d.id;
          });
          if (it != ep.scene_tags.end()) it->second = b_M_t; else ep.scene_tags.emplace_back(d, b_M_t);
        } catch (const std::exception&) {
        }
      }
    }
    if (ep.ticks == 0) ep.homing->set_home(arm->q());
    ++ep.ticks;
    // The scene camera's pose of a tag, the skill's start for an approach.
    auto scene_pose = [&](const sim::TagConfig& tag) -> std::optional<vpHomogeneousMatrix> {
      for (const auto& [d, b_M_t] : ep.scene_tags) {
        if (same_tag(d, tag)) return b_M_t;
      }
      return std::nullopt;
    };
    auto known = [&](std::size_t i) { return scene_pose(truth.objects[i].config.tag).has_value(); };

    // Phase (ground truth: held, dropped, placed) and the next object.
    const bool held = ep.target >= 0 && truth.grasped == ep.target;
    if (!ep.finished && ep.target >= 0 && ep.last) {
      const Phase before = ep.phase;
      auto retry = [&](Phase from) {
        if (++ep.attempts >= config_.max_attempts) {
          ep.object_over = true;
          spdlog::debug("expert: giving up {}", truth.objects[static_cast<std::size_t>(ep.target)].name);
          return ep.phase;
        }
        ep.driver->restart_phase();
        ep.goal_since.reset();
        return from;
      };
      const control::SkillCommand& last = *ep.last;
      if (last.status == SkillStatus::kFailed) {
        spdlog::debug("expert: {} failed ({}), attempt {}", control::phase_name(ep.phase),
                      control::failure_name(last.failure), ep.attempts + 1);
        ep.phase = retry(held ? Phase::kLift : Phase::kApproach);
      } else if (!held && (ep.phase == Phase::kLift || ep.phase == Phase::kTransport ||
                           ep.phase == Phase::kPlace)) {
        if (placed(static_cast<std::size_t>(ep.target))) {
          ep.phase = Phase::kRetreat;
        } else {
          // Dropped (a slipped grasp): where it lay is stale. Forget it, and take the object
          // again (not an attempt of the skill's) once the scene camera finds it where it fell.
          const sim::TagConfig& tag = truth.objects[static_cast<std::size_t>(ep.target)].config.tag;
          ep.scene_tags.erase(std::remove_if(ep.scene_tags.begin(), ep.scene_tags.end(),
                                             [&](const auto& e) { return same_tag(e.first, tag); }),
                              ep.scene_tags.end());
          spdlog::debug("expert: t {:.2f} s, {} dropped in {}, waiting to see it again", obs.t,
                        truth.objects[static_cast<std::size_t>(ep.target)].name, control::phase_name(ep.phase));
          ep.dropped = true;
          ep.fell[static_cast<std::size_t>(ep.target)] = true;
          ep.fell_t[static_cast<std::size_t>(ep.target)] = obs.t;
          ep.fell_at[static_cast<std::size_t>(ep.target)] = table_point_below(truth.w_M_b, arm->b_M_e() * truth.e_M_tcp);
          ep.lying[static_cast<std::size_t>(ep.target)].reset();
          ep.object_over = true;
        }
      } else if (last.status == SkillStatus::kPhaseDone || ep.goal_since) {
        if (!ep.goal_since) ep.goal_since = obs.t;
        if (obs.t - *ep.goal_since >= config_.goal_dwell_s - 1e-9) {
          if (ep.phase == Phase::kRetreat) {
            ep.object_over = true;
            ep.goal_since.reset();
          } else {
            ep.phase = *control::next_phase(ep.phase);
          }
        }
      }
      if (ep.phase != before) {
        ep.goal_since.reset();
        spdlog::debug("expert: t {:.2f} s, {}: {} -> {}", obs.t, truth.objects[static_cast<std::size_t>(ep.target)].name,
                      control::phase_name(before), control::phase_name(ep.phase));
      }
    }
    if (!ep.finished && (ep.target < 0 || ep.object_over)) {
      if (ep.target >= 0 && !ep.dropped) ep.handled[static_cast<std::size_t>(ep.target)] = true;
      ep.object_over = false;
      ep.dropped = false;
      ep.target = -1;
      // The next object of the order that the scene camera has found: one it has not (a tag
      // it cannot decode yet, under blur, or an object that fell) waits until it has.
      bool unseen = false;
      for (std::size_t k = 0; k < ep.order.size() && ep.target < 0; ++k) {
        const std::size_t i = ep.order[k];
        if (ep.handled[i] || placed(i)) continue;
        if (known(i)) ep.target = static_cast<int>(i); else unseen = true;
      }
      if (ep.target < 0 && !unseen) {
        ep.finished = true;
      } else if (ep.target < 0) {
        if (!ep.waiting) {  // out of the scene camera's way, then still
          ep.homing->start(command_in_force(ep.sent, arm->qdot()));
          ep.still_since.reset();
          spdlog::debug("expert: waiting for the scene camera to find the objects left");
        }
        ep.waiting = true;
      } else {
        ep.waiting = false;
        ep.search->stop();
        ep.searched = -1;
        const sim::ObjectConfig& o = truth.objects[static_cast<std::size_t>(ep.target)].config;
        const sim::BinConfig& bin = truth.bins[static_cast<std::size_t>(ep.bin_of[static_cast<std::size_t>(ep.target)])].config;
        ep.driver = std::make_unique<ServoDriver>(
            config_.skill, (*obs.cameras)[static_cast<std::size_t>(ep.wrist)].view.cam, e_M_c, truth.e_M_tcp);
        // A fallen object lying on its side shows no tag on top: grasped blind, from the scene
        // camera's estimate of its tag on a side.
        const auto i = static_cast<std::size_t>(ep.target);
        ep.target_lying = ep.lying[i];
        if (ep.target_lying) spdlog::debug("expert: {} lies on its side, grasped blind", o.name);
        ep.driver->start(o.tag, bin.tag,
                         ep.target_lying ? lying_pick_place_task(*ep.target_lying, bin, ep.k_M_slot[i])
                                         : pick_place_task(o, bin, ep.k_M_slot[i]),
                         period);
        ep.phase = Phase::kApproach;
        ep.goal_since.reset();
        ep.attempts = 0;
        ep.last.reset();
        ep.homing->start(command_in_force(ep.sent, arm->qdot()));
      }
    }
    auto wrist_tags = [&](std::vector<perception::TagDetection>* tags) {
      return detect_tags(obs, static_cast<std::size_t>(ep.wrist), *ep.wrist_detector, ep.wrist_hold, "policy/tag detection wrist", tags);
    };
    if (ep.waiting) {
      // A fallen object the scene camera has not found where it fell: once the scene camera
      // has had its looks from a clear view, the wrist camera tours the place it fell from.
      if (!ep.homing->active() && !ep.still_since) {
        ep.still_since = obs.t;
        ep.scene_detector->reset();  // the next look searches the whole frame, from a clear view
      }
      if (!ep.search->active() && ep.still_since && obs.t - *ep.still_since >= config_.search_after_s) {
        for (std::size_t i = 0; i < n && !ep.search->active(); ++i) {
          if (!ep.fell_at[i] || ep.handled[i] || placed(i) || known(i)) continue;
          spdlog::debug("expert: t {:.2f} s, looking for {} with the wrist camera{}", obs.t, truth.objects[i].name,
                        ep.changed_at[i] ? " where the scene changed" : " where it fell");
          ep.search->start(ep.changed_at[i] ? *ep.changed_at[i] : *ep.fell_at[i], *arm,
                           command_in_force(ep.sent, arm->qdot()));
          ep.fell_at[i].reset();  // one tour per fall
          ep.changed_at[i].reset();
          ep.searched = static_cast<int>(i);
        }
      }
      if (ep.search->active()) {
        const auto i = static_cast<std::size_t>(ep.searched);
        const sim::ObjectConfig& o = truth.objects[i].config;
        std::vector<perception::TagDetection> tags;
        ep.wrist_detector->reset();  // the whole image every tick of the tour: nothing to track yet
        const std::optional<FallenSighting> found =
            wrist_tags(&tags) ? sight_fallen_object(tags, o.tag, o, (*obs.cameras)[static_cast<std::size_t>(ep.wrist)].view.cam,
                                                    truth.w_M_b * arm->b_M_e() * e_M_c)
                              : std::nullopt;
        if (found) {
          ep.lying[i] = found->lying;
          ep.scene_tags.emplace_back(found->detection, truth.w_M_b.inverse() * found->w_M_t);
          spdlog::debug("expert: t {:.2f} s, the wrist camera found {} at viewpoint {}{}", obs.t,
                        truth.objects[i].name, ep.search->viewpoint(), ep.lying[i] ? ", lying on its side" : "");
          ep.search->stop();
        }
        if (ep.search->active()) {
          action.qdot = ep.search->tick(*arm, period);
          action.gripper = config_.skill.gripper_open;
          action.phase = std::string(control::phase_name(Phase::kApproach));
          action.target_object = truth.objects[i].name;
          return action;
        }
        ep.homing->start(command_in_force(ep.sent, arm->qdot()));  // found or not: home, then wait
        ep.still_since.reset();
      }
      const auto qdot = ep.homing->active() ? ep.homing->tick(arm->q(), period) : std::nullopt;
      action.qdot = qdot ? *qdot : braking_stop(ep.sent, arm->dof(), config_.skill.servo.max_joint_acceleration, period);
      action.gripper = config_.skill.gripper_open;
      action.phase = std::string(control::phase_name(Phase::kRetreat));
      return action;
    }
    if (ep.finished) {  // at rest first, within the acceleration limit
      action.qdot = braking_stop(ep.sent, arm->dof(), config_.skill.servo.max_joint_acceleration, period);
      action.done = action.qdot.frobeniusNorm() == 0;
      action.phase = std::string(control::phase_name(Phase::kRetreat));
      action.gripper = config_.skill.gripper_open;
      flush_plot();
      return action;
    }

    const auto t = static_cast<std::size_t>(ep.target);
    if (ep.homing->active()) {
      if (const auto qdot = ep.homing->tick(arm->q(), period)) {
        action.qdot = *qdot;
        action.gripper = config_.skill.gripper_open;
        action.phase = std::string(control::phase_name(Phase::kApproach));
        action.target_object = truth.objects[t].name;
        ep.trace.push_back({obs.t, Phase::kApproach, false, 0, 0, 0});
        return action;
      }
    }

    // Perception on the wrist image.
    const sim::ObjectConfig& o = truth.objects[t].config;
    const sim::BinConfig& bin = truth.bins[static_cast<std::size_t>(ep.bin_of[t])].config;
    std::vector<perception::TagDetection> tags;
    const bool wrist_seen = wrist_tags(&tags);
    ScopedStage servo_stage(obs.profile, "policy/servo");
    if (ep.sent.size() == arm->dof()) ep.driver->continue_from(ep.sent);  // after homing: from its command
    std::optional<vpHomogeneousMatrix> b_M_target;
    if (!held) b_M_target = ep.target_lying ? truth.w_M_b.inverse() * ep.target_lying->w_M_top : scene_pose(o.tag);
    const control::SkillCommand cmd =
        ep.driver->tick(wrist_seen ? &tags : nullptr, *arm, b_M_target, scene_pose(bin.tag), ep.phase);
    ep.last = cmd;
    action.qdot = cmd.qdot;
    action.gripper = cmd.gripper;
    // Holding at a goal (goal_dwell_s), the expert has already decided the next phase; after a
    // retreat that is the next object's approach, seen in this object's window (the learned
    // policy's skill waits there until its CNN names a phase past the retreat).
    action.phase = std::string(
        control::phase_name(ep.goal_since ? control::next_phase(cmd.phase).value_or(Phase::kApproach) : cmd.phase));
    action.target_object = truth.objects[t].name;
    ep.trace.push_back({obs.t, cmd.phase, cmd.servoing, cmd.servo.feature_error,
                        cmd.servo.position_error, cmd.servo.rotation_error});

    // Grasp alignment (ground truth) when the grasp closes on the target.
    const bool holding_target = truth.grasped == ep.target;
    if (holding_target && !ep.was_holding) {
      const vpHomogeneousMatrix w_M_tcp = truth.w_M_b * arm->b_M_e() * truth.e_M_tcp;
      const vpHomogeneousMatrix& w_M_o = truth.objects[t].w_M_o;
      GraspAlignment g;
      g.seed = ep.seed;
      g.object = truth.objects[t].name;
      // from the intended grasp point: grasp_offset along the object's x (a pen's length)
      const vpHomogeneousMatrix o_M_tcp = w_M_o.inverse() * w_M_tcp;
      g.horizontal_m = std::hypot(std::fabs(o_M_tcp[0][3]) - grasp_offset(o), o_M_tcp[1][3]);
      g.vertical_m = w_M_o[2][3] - w_M_tcp[2][3];
      g.yaw_rad = std::fabs(wrap_half_turn(std::atan2(w_M_tcp[1][0], w_M_tcp[0][0]) -
                                           std::atan2(w_M_o[1][0], w_M_o[0][0]) - sim::grasp_yaw(o)));
      alignments_.push_back(g);
    }
    ep.was_holding = holding_target;
  } catch (const std::exception& e) {
    spdlog::warn("expert: tick failed, braking to a stop: {}", e.what());
    action.qdot = braking_stop(ep_->sent, action.qdot.size(), config_.skill.servo.max_joint_acceleration,
                               1.0 / ep_->scenario->control_rate);
  }
  return action;
}

}  // namespace vbc::app
