#pragma once
/// @file
/// Runs simulated episodes of a scenario with a policy: the composition of sim (world,
/// renderer) and a Policy, one tick per camera frame; judges success and reports it.
/// Policies plug in through the Policy interface: the built-in `scripted` one (ground truth),
/// the control issue's visual-servo `expert`, later a learned policy.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>

#include "vbc/app/io/scenario_file.hpp"
#include "vbc/app/loop/faults.hpp"
#include "vbc/app/loop/stage_profile.hpp"
#include "vbc/sim/arm_interface.hpp"
#include "vbc/sim/frame_on_demand.hpp"

namespace vbc::app {

/// Ground truth of the scene, given only to policies that ask for it (Policy::uses_ground_truth).
struct GroundTruth {
  struct Object {
    std::string name, class_name;
    sim::ObjectConfig config;   ///< shape, size, tag
    vpHomogeneousMatrix w_M_o;
  };
  struct Bin {
    std::string name;
    sim::BinConfig config;  ///< classes, inner size, walls, tag, pose w_M_k
  };
  std::vector<Object> objects;
  std::vector<Bin> bins;
  vpHomogeneousMatrix w_M_b;     ///< arm base in the world
  vpHomogeneousMatrix e_M_tcp;   ///< TCP (between the pads) in the flange frame
  int grasped = -1;              ///< index of the held object, or -1
};

/// What a policy sees at one tick.
struct Observation {
  double t = 0;                         ///< simulated time since the episode start [s]
  const sim::ArmInterface* arm = nullptr;  ///< joint state, kinematics (read only here)
  /// Rendered images (BGR, CV_8UC3), one per scenario camera, in the scenario's order;
  /// an empty Mat for a camera not rendered this tick (Policy::wants_image). cameras[i] gives
  /// their intrinsics and pose.
  std::vector<cv::Mat> images;
  /// For a policy that renders_on_demand(): frames[i] is the frame images[i] shows, which is
  /// black until the parts read are asked for (need()); null where images[i] is whole.
  std::vector<sim::FrameOnDemand*> frames;
  const std::vector<ScenarioCamera>* cameras = nullptr;
  std::vector<vpHomogeneousMatrix> w_M_c;  ///< pose of each camera now (wrist ones move)
  /// The gripper TCP (between the pads) in the flange frame: the tool's calibration, constant,
  /// given to every policy (as e_M_c is, through the arm).
  vpHomogeneousMatrix e_M_tcp;
  const GroundTruth* truth = nullptr;      ///< null unless the policy uses ground truth
  /// Where the policy times its stages (ScopedStage, names "policy/<stage>"); null: not profiled.
  StageProfile* profile = nullptr;

  /// Makes `region` of camera `camera`'s image real before it is read (timed as "render
  /// <camera>"); nothing to do where the image is whole.
  void need(std::size_t camera, const cv::Rect& region) const;
  /// Makes the whole image of camera `camera` real.
  void need_all(std::size_t camera) const;
};

/// A policy's output at one tick.
struct Action {
  vpColVector qdot;          ///< joint velocities [rad/s], size arm dof
  double gripper = 0.08;     ///< opening between the pads [m]
  bool done = false;         ///< the policy considers the task finished
  std::string phase;         ///< label of the current action (control::Phase names), for records
  std::string target_object;  ///< name of the object it works on, empty if none
};

/// A policy: one call per tick. Must not throw inside act() for expected situations (return
/// a zero command instead); reset() may throw on bad set-up.
class Policy {
 public:
  virtual ~Policy();
  virtual std::string name() const = 0;
  /// True if the policy needs GroundTruth (the scripted expert); false for image policies.
  virtual bool uses_ground_truth() const = 0;
  /// True if the policy needs rendered images.
  virtual bool uses_images() const = 0;
  /// Whether the policy looks at camera `camera` (index into the scenario's cameras) on tick
  /// `tick` (0 for the first act() of an episode). Rendering is most of an episode's cost, so
  /// the runner renders only these (and the scene camera when recording). Default: every
  /// camera on every tick if uses_images().
  virtual bool wants_image(std::size_t camera, long tick) const {
    (void)camera;
    (void)tick;
    return uses_images();
  }
  /// Whether the policy asks for the parts of each image it reads (Observation::need()):
  /// the runner then renders only those, on demand. Default: false, whole images.
  virtual bool renders_on_demand() const { return false; }
  /// What the policy bases its decisions on, for the report, e.g. {"scene camera", "wrist
  /// camera", "ground truth: phase and class"}. Default: from uses_images() and
  /// uses_ground_truth().
  virtual std::vector<std::string> uses() const;
  /// Called at the start of each episode.
  virtual void reset(const Scenario& scenario, std::uint64_t seed) = 0;
  virtual Action act(const Observation& obs) = 0;
  /// The current episode's own figures for the report (since the last reset()), such as the
  /// learned policy's phase transitions or the expert's grasps. A report over many episodes
  /// adds the numbers and concatenates the arrays (evaluation_report.hpp). Default: none.
  virtual nlohmann::json episode_stats() const { return nlohmann::json::object(); }
  /// Settings of the policy the report states once, merged into the summed episode_stats
  /// (e.g. {"learned": {"scene_every_ticks": 3}}). Default: none.
  virtual nlohmann::json report_config() const { return nlohmann::json::object(); }
  /// Called once after the last episode of a run (the expert writes its pending plot).
  virtual void finish_run() {}
};

/// Where one object ended.
struct Placement {
  std::string object, class_name;
  std::string bin;      ///< the bin whose inside it rests in; empty if none
  bool correct = false; ///< it rests, released, in a bin that accepts its class
  double error_m = 0;   ///< horizontal distance from its centre to the centre of its class's bin
};

/// One episode's result.
struct EpisodeResult {
  std::uint64_t seed = 0;
  bool success = false;
  double duration_s = 0;   ///< simulated time until the policy finished (or the time limit)
  double sim_time_s = 0;   ///< simulated time including settling
  double wall_time_s = 0;
  /// The process when the episode ended: resident memory [MiB] and open file descriptors
  /// (a long evaluation must keep both flat). Like the wall time, not part of the record.
  double resident_mib = 0;
  int open_files = 0;
  bool timed_out = false;
  bool arm_clear = false;
  long long integrator_steps = 0;  ///< steps the physics integrator took
  /// The physics stalled (sim::SimulationStalled): the episode ended there, as a failure.
  bool stalled = false;
  std::string stall;  ///< what stalled, when stalled
  std::vector<Placement> placed;
  nlohmann::json policy_stats = nlohmann::json::object();  ///< Policy::episode_stats() at the end
  /// The most extreme command of the episode: the largest joint speed as a fraction of its
  /// limit, and the largest change of a joint's commanded speed per second [rad/s^2].
  double max_speed_fraction = 0;
  double max_acceleration = 0;
  int grasps_slipped = 0;  ///< grasps broken by the slip fault
  int grasps_overloaded = 0;  ///< grasps broken by a load beyond the pads' hold (GraspConfig::limit_load)
  StageProfile profile;  ///< with RunOptions::profile: the episode's time per stage
};

/// Options of a run.
struct RunOptions {
  std::filesystem::path record_dir;  ///< if set: an episode dataset (policy::EpisodeWriter)
  bool record_wrist = false;         ///< the dataset also gets the wrist camera (wrist.mp4)
  /// The window the dataset's frames.csv roi_* frame (policy::DatasetInfo::roi, window_of_roi):
  /// "object_window" or "table_window" (`vbc collect --window`).
  std::string record_roi = "object_window";
  std::filesystem::path video;       ///< if set: one scene-camera video of all episodes (mp4)
  /// The video gets every this many ticks (its frame rate: control_rate / video_every); a
  /// 640x480 render costs about 9 ms of CPU on llvmpipe, as much as the physics of a tick.
  int video_every = 1;
  /// Time every stage of the loop (physics, each camera's rendering, the policy's stages,
  /// recording) into EpisodeResult::profile.
  bool profile = false;
  /// Faults injected into every episode, drawn from its seed (faults.hpp); none by default.
  FaultSpec faults;
};

/// Runs episodes of one scenario. Rendering happens only when the policy uses images or a
/// recording is asked for. Not copyable; one thread.
class EpisodeRunner {
 public:
  EpisodeRunner(Scenario scenario, RunOptions options = {});
  ~EpisodeRunner();
  EpisodeRunner(const EpisodeRunner&) = delete;
  EpisodeRunner& operator=(const EpisodeRunner&) = delete;

  /// Runs the episode of `seed` to the end (policy done or time limit), settles, judges.
  /// `record_index`: where a recorded episode goes (episodes/<index>), default the next free
  /// index of the dataset; parallel collection gives each episode its index up front.
  /// @throws std::runtime_error if the simulation fails or an output cannot be written.
  EpisodeResult run(Policy& policy, std::uint64_t seed, std::optional<int> record_index = std::nullopt);
  /// Closes the video (renaming it into place). Also done by the destructor.
  void finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The policies by name: "scripted" (ground truth, DLS inverse kinematics), "expert" (visual
/// servo, ground-truth phase and class), or a model directory: the learned policy
/// (learned_policy.hpp). New policies add a branch here.
/// @throws std::invalid_argument naming the policy and the known ones; std::runtime_error for
/// a model directory without a readable model.
/// Options of make_policy that change a policy's behaviour (and so its report).
struct PolicyOptions {
  bool no_fallback = false;  ///< learned policy: only the CNN moves the phase on
  /// Expert and learned policy: search every camera frame whole for tags, instead of the
  /// windows around the tags last seen (slower; for comparison).
  bool full_frame_detection = false;
  /// Expert: hold at each phase's goal this long, the frames labelled with the next phase
  /// (ExpertConfig::goal_dwell_s; `vbc collect --goal-dwell`) [s].
  double goal_dwell_s = 0;
};
std::unique_ptr<Policy> make_policy(const std::string& name, const PolicyOptions& options = {});

}  // namespace vbc::app
