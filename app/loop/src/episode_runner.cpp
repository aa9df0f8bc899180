#include "vbc/app/loop/episode_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <stdexcept>

#include <opencv2/videoio.hpp>
#include <visp3/core/vpVelocityTwistMatrix.h>

#include "vbc/app/io/scene_sampling.hpp"
#include "vbc/app/loop/evaluation_report.hpp"
#include "vbc/app/loop/expert_policy.hpp"
#include "vbc/app/loop/learned_policy.hpp"
#include "vbc/app/loop/noisy_encoders.hpp"
#include "vbc/app/loop/object_roi.hpp"
#include "vbc/app/loop/recorded_results.hpp"
#include "vbc/app/loop/scripted_policy.hpp"
#include "vbc/common/atomic_file.hpp"
#include "vbc/control/phase.hpp"
#include "vbc/policy/episode_writer.hpp"
#include "vbc/sim/renderer.hpp"
#include "vbc/sim/world.hpp"

namespace vbc::app {

namespace fs = std::filesystem;

Policy::~Policy() = default;

std::vector<std::string> Policy::uses() const {
  std::vector<std::string> u;
  if (uses_images()) u.emplace_back("cameras");
  if (uses_ground_truth()) u.emplace_back("ground truth");
  u.emplace_back("arm state and kinematics");
  return u;
}

std::unique_ptr<Policy> make_policy(const std::string& name, const PolicyOptions& options) {
  constexpr perception::RegionSearchConfig kFullFrame{1};
  if (fs::is_directory(name)) {
    LearnedPolicyConfig config;
    config.decider.fallback = !options.no_fallback;
    if (options.full_frame_detection) config.scene_search = config.wrist_search = kFullFrame;
    return std::make_unique<LearnedPolicy>(name, config);
  }
  if (options.goal_dwell_s != 0 && name != "expert") {
    throw std::invalid_argument("--goal-dwell applies to the expert (--policy expert), not to '" + name + "'");
  }
  if (options.no_fallback) {
    throw std::invalid_argument("--no-fallback applies to the learned policy (--policy MODEL_DIR), not to '" +
                                name + "'");
  }
  if (name == "scripted") {
    if (options.full_frame_detection) {
      throw std::invalid_argument("--full-frame-detection applies to the expert and the learned policy, which "
                                  "detect tags, not to 'scripted'");
    }
    return std::make_unique<ScriptedPolicy>();
  }
  if (name == "expert") {
    ExpertConfig config;
    if (options.full_frame_detection) config.scene_search = config.wrist_search = kFullFrame;
    config.goal_dwell_s = options.goal_dwell_s;
    return std::make_unique<ExpertPolicy>(config);
  }
  throw std::invalid_argument("--policy = " + name +
                              ". Violated constraint: a known policy (scripted, expert) or a "
                              "model directory (model.json, model.onnx)");
}

void Observation::need(std::size_t camera, const cv::Rect& region) const {
  if (camera >= frames.size() || frames[camera] == nullptr) return;
  std::optional<ScopedStage> stage;
  if (profile != nullptr && cameras != nullptr) stage.emplace(profile, "render " + (*cameras)[camera].name);
  frames[camera]->render(region);
}

void Observation::need_all(std::size_t camera) const {
  if (camera >= frames.size() || frames[camera] == nullptr) return;
  need(camera, cv::Rect(0, 0, frames[camera]->image().cols, frames[camera]->image().rows));
}

namespace {

// A policy that reports the object class it decided for each tag id (`classified`, the
// learned policy's object head) has them judged here, against the scene it cannot see: the counts
// replace the list, so that a report sums them over episodes.
void judge_object_classes(nlohmann::json& stats, const std::vector<sim::ObjectConfig>& objects) {
  for (auto it = stats.begin(); it != stats.end(); ++it) {
    if (!it.value().is_object() || !it.value().contains("classified")) continue;
    int judged = 0, correct = 0;
    for (const auto& [tag, cls] : it.value()["classified"].items()) {
      for (const sim::ObjectConfig& o : objects) {
        if (o.distractor || std::to_string(o.tag.id) != tag) continue;
        ++judged;
        correct += cls.get<std::string>() == o.class_name;
      }
    }
    it.value().erase("classified");
    it.value()["objects_classified"] = judged;
    it.value()["objects_classified_correctly"] = correct;
  }
}

// The profile's sub-stage of a physics step, by the objects the step must integrate.
const char* physics_state_stage(const sim::World& world) {
  if (world.grasped_object() >= 0) return "physics/holding an object";
  for (std::size_t i = 0; i < world.object_count(); ++i) {
    if (!world.object_asleep(i)) return "physics/objects awake";
  }
  return "physics/objects asleep";
}

// What the profile holds for these stages so far, summed (zero without a profile).
StageProfile::Totals stage_totals(const StageProfile* profile, const std::vector<std::string>& stages) {
  StageProfile::Totals sum;
  if (profile == nullptr) return sum;
  for (const std::string& s : stages) {
    const auto it = profile->stages().find(s);
    if (it == profile->stages().end()) continue;
    sum.cpu_s += it->second.cpu_s;
    sum.wall_s += it->second.wall_s;
  }
  return sum;
}

// Each tag's box in the image of `view` (empty when not in view), in the order of `tags`: what
// an occlusion burst covers.
std::vector<cv::Rect> tag_boxes(const std::vector<sim::TagPlacement>& tags, const sim::CameraView& view) {
  std::vector<cv::Rect> boxes;
  const vpHomogeneousMatrix c_M_w = view.w_M_c.inverse();
  for (const sim::TagPlacement& t : tags) {
    boxes.push_back(project_tag_box(c_M_w * t.w_M_t, t.tag.size, view.cam, cv::Size(int(view.width), int(view.height))));
  }
  return boxes;
}

policy::CameraSpec camera_spec(const ScenarioCamera& c) {
  policy::CameraSpec s;
  s.name = c.name;
  s.width_px = int(c.view.width);
  s.height_px = int(c.view.height);
  s.px = c.view.cam.get_px();
  s.py = c.view.cam.get_py();
  s.u0 = c.view.cam.get_u0();
  s.v0 = c.view.cam.get_v0();
  return s;
}

}  // namespace

struct EpisodeRunner::Impl {
  Scenario scenario;
  RunOptions options;
  std::unique_ptr<sim::Renderer> renderer;
  cv::VideoWriter video;
  fs::path video_temp;
  bool video_frames = false;
  int scene_camera = -1;
  int wrist_camera = -1;  // recorded only with options.record_wrist
  ObjectWindow record_window;  // of options.record_roi
  // The scenario as a ground-truth policy is told it this episode (the drawn cell and camera
  // poses), and the previous episode's, which a policy may still read while it is reset.
  std::unique_ptr<Scenario> episode_scenario, previous_scenario;

  sim::Renderer& ensure_renderer() {
    if (!renderer) renderer = std::make_unique<sim::Renderer>(scenario.render);
    return *renderer;
  }
};

EpisodeRunner::EpisodeRunner(Scenario scenario, RunOptions options)
    : impl_(std::make_unique<Impl>()) {
  impl_->scenario = std::move(scenario);
  impl_->options = std::move(options);
  impl_->scene_camera = first_camera(impl_->scenario, false);
  if ((!impl_->options.video.empty() || !impl_->options.record_dir.empty()) &&
      impl_->scene_camera < 0) {
    throw std::invalid_argument("scenario '" + impl_->scenario.path +
                                "': recording needs a fixed (scene) camera");
  }
  if (impl_->options.record_wrist && !impl_->options.record_dir.empty()) {
    impl_->wrist_camera = first_camera(impl_->scenario, true);
    if (impl_->wrist_camera < 0) {
      throw std::invalid_argument("scenario '" + impl_->scenario.path +
                                  "': --wrist needs a wrist camera (cameras[].mount: wrist)");
    }
  }
  const std::optional<ObjectWindow> window = window_of_roi(impl_->options.record_roi);
  if (!window) {
    throw std::invalid_argument("RunOptions::record_roi = '" + impl_->options.record_roi +
                                "'. Violated constraint: object_window or table_window");
  }
  impl_->record_window = *window;
  if (impl_->options.video_every < 1) {
    throw std::invalid_argument("RunOptions::video_every = " + std::to_string(impl_->options.video_every) +
                                ". Violated constraint: video_every >= 1");
  }
  if (!impl_->options.video.empty()) {
    const fs::path& v = impl_->options.video;
    if (v.has_parent_path() && !fs::is_directory(v.parent_path())) {
      throw std::invalid_argument("--video " + v.string() + ": folder '" +
                                  v.parent_path().string() + "' does not exist");
    }
    const sim::CameraView& view = impl_->scenario.cameras[impl_->scene_camera].view;
    impl_->video_temp = common::temporary_sibling(v);
    impl_->video.open(impl_->video_temp.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'),
                      impl_->scenario.control_rate / impl_->options.video_every,
                      cv::Size(int(view.width), int(view.height)));
    if (!impl_->video.isOpened()) {
      throw std::runtime_error("--video " + v.string() + ": OpenCV cannot open an mp4 writer");
    }
  }
}

EpisodeRunner::~EpisodeRunner() {
  try {
    finish();
  } catch (...) {
    // Destructors do not throw; finish() reports errors when called explicitly.
  }
}

void EpisodeRunner::finish() {
  Impl& m = *impl_;
  if (!m.video.isOpened()) return;
  m.video.release();
  if (m.video_frames) {
    common::commit_file(m.video_temp, m.options.video);
  } else {
    std::error_code ec;
    fs::remove(m.video_temp, ec);
  }
}

EpisodeResult EpisodeRunner::run(Policy& policy, std::uint64_t seed, std::optional<int> record_index) {
  Impl& m = *impl_;
  const Scenario& sc = m.scenario;
  const auto wall0 = std::chrono::steady_clock::now();
  EpisodeResult result;
  StageProfile* profile = m.options.profile ? &result.profile : nullptr;
  const double cpu0 = process_cpu_seconds();
  const EpisodeScene scene = sample_scene(sc, seed);
  const sim::SimConfig& cfg = scene.cell;
  const sim::RenderConfig& render_config = scene.render;
  sim::World world(cfg);
  // A policy with ground truth is told the episode's cell; one without only the scenario
  // (templates of a family, nominal camera poses), as a real robot would be.
  m.previous_scenario = std::move(m.episode_scenario);
  m.episode_scenario = std::make_unique<Scenario>(sc);
  m.episode_scenario->sim = cfg;
  m.episode_scenario->cameras = scene.cameras;
  const bool told_truth = policy.uses_ground_truth();
  const Scenario& told = told_truth ? *m.episode_scenario : sc;
  policy.reset(told, seed);

  const bool record = !m.options.record_dir.empty();
  const bool video_open = m.video.isOpened();
  const bool render = policy.uses_images() || record || video_open;
  if (render) m.ensure_renderer().set_config(render_config);

  GroundTruth truth;
  truth.w_M_b = world.w_M_b();
  truth.e_M_tcp = world.w_M_e().inverse() * world.w_M_tcp();
  for (const sim::ObjectConfig& o : cfg.objects) truth.objects.push_back({o.name, o.class_name, o, o.w_M_o});
  // GroundTruth::objects lists the cell's objects in order, distractors included (their
  // config says so): policies skip them, the success check ignores them.
  for (const sim::BinConfig& b : cfg.bins) truth.bins.push_back({b.name, b});

  std::unique_ptr<policy::EpisodeWriter> writer;
  if (record) {
    policy::DatasetInfo info;
    std::set<std::string> classes;
    for (const sim::ObjectConfig& o : sc.sim.objects) classes.insert(o.class_name);
    info.object_classes.assign(classes.begin(), classes.end());
    for (const auto& p : control::kPhaseNames) info.action_classes.emplace_back(p);
    info.fps = sc.control_rate;
    info.cameras.push_back(camera_spec(sc.cameras[m.scene_camera]));
    if (m.wrist_camera >= 0) info.cameras.push_back(camera_spec(sc.cameras[m.wrist_camera]));
    info.source = "vbc sim --policy " + policy.name();
    info.roi = m.options.record_roi;
    policy::EpisodeInfo ep;
    ep.seed = seed;
    ep.scenario = sc.name;
    for (const sim::ObjectConfig& o : cfg.objects) {
      if (!o.distractor) ep.objects.push_back({o.name, o.class_name});
    }
    ep.camera = camera_spec(scene.cameras[m.scene_camera]);  // where it was this episode
    writer = std::make_unique<policy::EpisodeWriter>(m.options.record_dir, info, ep, record_index);
  }

  const bool on_demand = policy.renders_on_demand() && !m.options.faults.touches_pixels();
  std::vector<std::string> render_stage;  // "render <camera>", built once, not per tick
  for (const ScenarioCamera& c : sc.cameras) render_stage.push_back("render " + c.name);
  const double dt = 1.0 / sc.control_rate;
  const double t0 = world.time();
  Observation obs;
  // Faults: their own stream from the seed; the policy gets the arm through noisy encoders.
  const FaultSpec& faults = m.options.faults;
  FaultInjector injector(faults, seed, sc.cameras.size(), sc.time_limit);
  NoisyEncoders encoders(world.arm());
  obs.arm = faults.encoder > 0 ? static_cast<const sim::ArmInterface*>(&encoders) : &world.arm();
  vpColVector last_qdot(unsigned(world.arm().dof()), 0.0);
  obs.cameras = &told.cameras;
  obs.e_M_tcp = truth.e_M_tcp;
  obs.profile = profile;
  result.seed = seed;
  bool done = false;
  long tick = 0;
  // Steps the world; a stall ends the episode as it stands (false), recorded in the result.
  auto step_or_stall = [&](double seconds) {
    try {
      ScopedStage stage(profile, "physics");
      // Which contacts the integrator resolves: they set its step (BENCHMARKS.md "sim").
      ScopedStage state(profile, profile != nullptr ? physics_state_stage(world) : "");
      world.step(seconds);
      return true;
    } catch (const sim::SimulationStalled& e) {
      result.stalled = true;
      result.stall = e.what();
      return false;
    }
  };
  while (world.time() - t0 < sc.time_limit - 1e-9) {
    obs.t = world.time() - t0;
    obs.w_M_c.clear();
    for (const ScenarioCamera& c : told.cameras) {
      obs.w_M_c.push_back(c.on_wrist ? world.w_M_c() : c.view.w_M_c);
    }
    obs.images.assign(sc.cameras.size(), cv::Mat());
    obs.frames.assign(sc.cameras.size(), nullptr);
    std::vector<cv::Mat> recorded_images(sc.cameras.size());  // the clean frames of recorded cameras
    std::vector<sim::FrameOnDemand> frames(sc.cameras.size());  // this tick's, read in act()
    const bool want_video = video_open && tick % m.options.video_every == 0;
    if (render) {
      const auto visuals = std::make_shared<const std::vector<sim::Visual>>(world.visuals());
      const std::vector<sim::TagPlacement> tags = faults.occlusion > 0 ? world.tags() : std::vector<sim::TagPlacement>{};
      for (std::size_t i = 0; i < sc.cameras.size(); ++i) {
        // What the policy sees does not depend on what is recorded: a frame's noise is named
        // by its tick and camera, a lost frame is drawn for every camera every tick, and a
        // frame rendered only for a recording is not shown to the policy.
        const bool recorded = ((record || want_video) && int(i) == m.scene_camera) ||
                              (record && int(i) == m.wrist_camera);
        const bool wanted = policy.wants_image(i, tick);
        const bool lost = injector.drop_frame();
        if (!recorded && (!wanted || lost)) continue;
        sim::CameraView view = scene.cameras[i].view;  // where the camera really is
        if (scene.cameras[i].on_wrist) {
          view.w_M_c = obs.w_M_c[i];
        } else if (int(i) == m.scene_camera) {
          view.w_M_c = view.w_M_c * injector.drift(obs.t);
        }
        const std::uint64_t noise_key = static_cast<std::uint64_t>(tick) * sc.cameras.size() + i;
        ScopedStage stage(profile, render_stage[i]);
        if (on_demand && !recorded) {
          frames[i] = m.renderer->begin_frame(visuals, view, noise_key);
          obs.images[i] = frames[i].image();
          obs.frames[i] = &frames[i];
        } else {
          obs.images[i] = m.renderer->render(*visuals, view, nullptr, noise_key);
        }
        if (recorded) recorded_images[i] = obs.images[i];  // a recording keeps the clean frame
        if (!wanted || lost) {  // recorded, but not seen
          obs.images[i] = cv::Mat();
          continue;
        }
        if (faults.touches_pixels()) {
          cv::Mat seen = recorded ? obs.images[i].clone() : obs.images[i];
          injector.degrade(seen, tag_boxes(tags, view), obs.t);
          obs.images[i] = injector.delayed(i, seen);
        }
      }
    }
    if (faults.encoder > 0) encoders.set_offsets(injector.encoder_noise(world.arm().dof()));
    if (policy.uses_ground_truth()) {
      for (std::size_t i = 0; i < truth.objects.size(); ++i) truth.objects[i].w_M_o = world.w_M_o(i);
      truth.grasped = world.grasped_object();
      obs.truth = &truth;
    } else {
      obs.truth = nullptr;
    }
    Action action;
    {
      // The policy's time, less what it spent rendering on demand (in "render <camera>").
      const StageProfile::Totals render0 = stage_totals(profile, render_stage);
      const double cpu0 = profile != nullptr ? process_cpu_seconds() : 0.0;
      const auto wall0 = std::chrono::steady_clock::now();
      action = policy.act(obs);
      if (profile != nullptr) {
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
        const StageProfile::Totals render1 = stage_totals(profile, render_stage);
        profile->add("policy", process_cpu_seconds() - cpu0 - (render1.cpu_s - render0.cpu_s),
                     wall - (render1.wall_s - render0.wall_s));
      }
    }
    ++tick;
    // The worst command, against the arm's speed limits and as a change of speed per second.
    if (action.qdot.size() == world.arm().dof()) {
      const sim::JointLimits& lim = world.arm().limits();
      for (unsigned k = 0; k < action.qdot.size(); ++k) {
        result.max_speed_fraction = std::max(result.max_speed_fraction, std::abs(action.qdot[k]) / lim.qdot_max[k]);
        result.max_acceleration = std::max(result.max_acceleration, std::abs(action.qdot[k] - last_qdot[k]) / dt);
      }
      last_qdot = action.qdot;
    }
    if (render && m.scene_camera >= 0) {
      ScopedStage stage(profile, "recording");
      const cv::Mat& frame = recorded_images[m.scene_camera];  // empty unless recorded this tick
      if (want_video) {
        m.video.write(frame);
        m.video_frames = true;
      }
      if (writer) {
        policy::FrameLabels labels;
        labels.t = obs.t;
        labels.action = action.phase;
        labels.target_object = action.target_object;
        for (std::size_t i = 0; i < cfg.objects.size(); ++i) {
          if (cfg.objects[i].name != action.target_object || cfg.objects[i].distractor) continue;
          labels.target_class = cfg.objects[i].class_name;
          const sim::CameraView& view = scene.cameras[m.scene_camera].view;
          const vpHomogeneousMatrix w_M_tag = world.w_M_o(i) * sim::object_M_tag(cfg.objects[i]);
          labels.roi_px = project_object_window(view.w_M_c.inverse(), w_M_tag.getTranslationVector(), view.cam,
                                                cv::Size(int(view.width), int(view.height)), m.record_window);
        }
        const vpColVector q = world.arm().q(), dq = world.arm().qdot();
        labels.q.assign(q.data, q.data + q.size());
        labels.dq.assign(dq.data, dq.data + dq.size());
        if (action.qdot.size() == world.arm().dof()) {
          const vpColVector v_c = vpVelocityTwistMatrix(world.arm().e_M_c().inverse()) *
                                  world.arm().e_J_e() * action.qdot;
          for (unsigned k = 0; k < 6; ++k) labels.v_c[k] = v_c[k];
        }
        labels.gripper = 1.0 - std::clamp(action.gripper / world.arm().gripper_max_opening(), 0.0, 1.0);
        writer->add_frame(frame, labels, m.wrist_camera >= 0 ? recorded_images[m.wrist_camera] : cv::Mat());
      }
    }
    if (action.done) {
      done = true;
      break;
    }
    if (world.arm().command(action.qdot, action.gripper) == sim::CommandStatus::kRejected) {
      world.arm().command(vpColVector(unsigned(world.arm().dof()), 0.0), action.gripper);
    }
    if (!step_or_stall(dt)) break;
    if (world.grasped_object() >= 0 && injector.slip(dt)) {
      world.slip_grasp();
      ++result.grasps_slipped;
    }
  }
  result.timed_out = !done && !result.stalled;
  result.duration_s = world.time() - t0;
  // Settle with the arm held still, then judge (a stalled simulation is judged as it stands).
  world.arm().command(vpColVector(unsigned(world.arm().dof()), 0.0),
                      world.arm().gripper_opening() + 0.01);
  if (!result.stalled) step_or_stall(sc.success.settle_time);
  result.sim_time_s = world.time();
  result.integrator_steps = world.integrator_steps();
  result.grasps_overloaded = world.grasps_overloaded();

  double wall_top = 0;
  for (const sim::BinConfig& b : cfg.bins) wall_top = std::max(wall_top, b.wall_height);
  result.arm_clear = world.grasped_object() < 0 &&
                     world.w_M_tcp()[2][3] > wall_top + sc.success.arm_clearance;
  bool all = true;
  for (std::size_t i = 0; i < cfg.objects.size(); ++i) {
    const sim::ObjectConfig& o = cfg.objects[i];
    if (o.distractor) continue;  // scenery: wherever it ends up
    const vpHomogeneousMatrix w_M_o = world.w_M_o(i);
    Placement p;
    p.object = o.name;
    p.class_name = o.class_name;
    const bool resting = world.object_speed(i) < sc.success.max_speed &&
                         w_M_o[2][3] < sim::half_height(o) + 0.01 &&
                         world.grasped_object() != int(i);
    double best = -1;
    for (const sim::BinConfig& b : cfg.bins) {
      const vpColVector p_k = b.w_M_k.inverse() * vpColVector({w_M_o[0][3], w_M_o[1][3], 0.0, 1.0});
      const bool inside = std::abs(p_k[0]) <= b.inner_size[0] / 2 - sc.success.margin &&
                          std::abs(p_k[1]) <= b.inner_size[1] / 2 - sc.success.margin;
      const bool accepts = std::find(b.classes.begin(), b.classes.end(), o.class_name) != b.classes.end();
      if (inside && resting) {
        p.bin = b.name;
        p.correct = accepts;
      }
      if (accepts && best < 0) best = std::hypot(p_k[0], p_k[1]);
    }
    p.error_m = best;
    all = all && p.correct;
    result.placed.push_back(p);
  }
  result.success = all && result.arm_clear && !result.stalled;
  result.policy_stats = policy.episode_stats();
  judge_object_classes(result.policy_stats, cfg.objects);
  if (writer) {
    // The report's record beside the frames: a rerun of the same `sim --record` reuses it.
    writer->finish(result.success,
                   {{kResultFile, result_file_text(report_meta(sc, policy, m.options.faults), episode_record(result))}});
  }
  result.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  result.resident_mib = process_resident_mib();
  result.open_files = process_open_files();
  if (profile != nullptr) profile->add("episode", process_cpu_seconds() - cpu0, result.wall_time_s);
  return result;
}

}  // namespace vbc::app
