#pragma once
/// @file
/// The learned policy (`vbc sim --policy MODEL_DIR`): behaviour cloning in the loop, without
/// ground truth.
///
/// Every `scene_every` ticks (10 Hz at sort3's 30 Hz) it looks at the scene camera: detects
/// the AprilTags, places the camera in the world with the table's reference tag (the
/// scenario's camera pose is only nominal: a re-mounted camera moves), takes each object tag's
/// pose and crops the image around it with one class-agnostic window (a fixed metric box
/// around the tag, object_roi.hpp), as the training data was cropped, and runs the CNN
/// (policy::PolicyModel, OpenCV DNN). The object head names each object's class: its
/// probabilities are summed over class_frames frames, one crop per frame; the class chooses
/// the bin (the scenario's bins and the classes they accept) and the grasp geometry. The
/// action head, on the window of the object being handled (while the gripper hides its tag,
/// the window follows the gripper), feeds PhaseDecider (the PhaseFilter's ordered vote and the
/// skill's completion), which chooses the phase; ServoDriver runs control's PickPlaceSkill on
/// the wrist camera, as the expert does. Objects are handled nearest to the arm base first;
/// one already inside a bin (as its tag last showed the bin) is left there. Any tag that is
/// neither a bin's nor the reference tag is an object, so a scene family's drawn objects and
/// tag ids need no listing.
///
/// Inputs: the scene and wrist images, the arm (joints, kinematics, gripper sensor), the tool
/// calibration e_M_tcp, and from the scenario the cameras (nominal poses), the arm base pose,
/// the reference tag's place, the bins, the object tags' family and size and each class's
/// shape. Never the objects' poses, classes or number.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vbc/app/loop/episode_runner.hpp"
#include "vbc/app/loop/fallen_object_search.hpp"
#include "vbc/app/loop/loop_detector.hpp"
#include "vbc/app/loop/phase_decider.hpp"
#include "vbc/control/joint_homing.hpp"
#include "vbc/control/skill_config.hpp"
#include "vbc/perception/region_tag_detector.hpp"
#include "vbc/perception/tag_detector.hpp"

namespace vbc::app {

/// RegionSearchConfig{10} with full_search_after_miss.
perception::RegionSearchConfig wrist_search_config();

/// The learned policy's skill: the expert's (SkillConfig's defaults, the pace its demonstrations
/// were recorded at) with twice the gains of the servo on the object's tag (approach and
/// pre-grasp, approach_gain_scale 2): 2 to 3 s less per object, which an episode under
/// `--faults slip` needs for its recoveries. The phases that hold the object, the descend and
/// the grasp keep the expert's pace: twice their gains too put a can on its bin's wall in about
/// one episode in twenty (BENCHMARKS.md, "gripper slip").
control::SkillConfig learned_skill_config();

struct LearnedPolicyConfig {
  control::SkillConfig skill = learned_skill_config();  ///< servo and phase machine (period = 1 / rate)
  /// Families are taken from the scenario; see loop_detector_config() for the rest.
  perception::TagDetectorConfig detector = loop_detector_config();
  /// Detection in windows around the tags last seen, per camera: a full search of the scene
  /// camera every 10th look (1 s at the default scene_every), of the wrist camera every 10th
  /// tick (a third of a second).
  perception::RegionSearchConfig scene_search{10};
  /// The wrist camera's: the frame after a tag went missing from its window is searched whole
  /// (a tag that moved farther than the window's margin is found again a frame later).
  perception::RegionSearchConfig wrist_search = wrist_search_config();
  PhaseDeciderConfig decider;              ///< the CNN phase vote and the skill's completion
  /// Between objects the arm returns to its start posture in joint space (as the expert).
  control::JointHomingConfig home;
  int scene_every = 3;      ///< look at the scene camera every this many ticks (>= 1)
  int class_frames = 5;     ///< classified scene frames before an object's class is settled
  double give_up_s = 5.0;   ///< done when no object tag was seen for this long [s]
  /// A target that fell from the gripper (`--faults slip`): sightings this long after the fall
  /// are of it at rest [s]; not seen then, the wrist camera looks for it around where it fell
  /// (FallenObjectSearch), search_after_s later, once the arm is home.
  double fall_settle_s = 1.0;
  double search_after_s = 1.0;
  FallenSearchConfig search;
  /// A placed object seen by the scene camera this long after it was let go [s] with its
  /// centre 1 cm beyond every bin's outer wall (it dropped beside the bin when the grasp broke
  /// in place) is taken again, once.
  double place_check_s = 1.0;
  /// A grasp that closed on nothing takes the object again as the runner-up class when that
  /// class drew at least this share of its votes (the CNN was unsure; seed 13230 took a can for
  /// a pen at 2.66 of 5 votes and missed it three times).
  double runner_up_share = 0.25;

  /// @throws std::invalid_argument "LearnedPolicyConfig::<field> = <v>. Violated constraint: ..."
  void validate() const;
};

class LearnedPolicy : public Policy {
 public:
  /// Loads `model_dir` (model.onnx, model.json).
  /// @throws std::runtime_error naming the directory when the model is missing or malformed;
  /// std::invalid_argument for an invalid config.
  explicit LearnedPolicy(const std::filesystem::path& model_dir, LearnedPolicyConfig config = {});
  ~LearnedPolicy() override;

  std::string name() const override;
  bool uses_ground_truth() const override { return false; }
  bool uses_images() const override { return true; }
  std::vector<std::string> uses() const override;
  /// The wrist camera every tick, the scene camera every scene_every ticks.
  bool wants_image(std::size_t camera, long tick) const override;
  /// It reads its tag search windows and its CNN crops: only those are rendered.
  bool renders_on_demand() const override { return true; }
  /// @throws std::invalid_argument when the model's classes do not fit the scenario
  /// (match_classes), or the scenario lacks a scene or a wrist camera.
  void reset(const Scenario& scenario, std::uint64_t seed) override;
  Action act(const Observation& obs) override;

  /// Counts over every episode so far: phase transitions decided with the CNN and by the
  /// fallback, scene frames classified, crops run, objects given up, tours after an approach
  /// lost its tag, placed objects taken again from outside every bin.
  nlohmann::json stats() const;
  /// {"learned": {...}}: the counts of stats() for the current episode alone.
  nlohmann::json episode_stats() const override;
  /// {"learned": {"scene_every_ticks": n, "fallback_enabled": true|false}}.
  nlohmann::json report_config() const override;

 private:
  struct Episode;
  Action decide(const Observation& obs);  // act() less the bookkeeping of the command sent
  void look(const Observation& obs);
  void locate_scene_camera(const Observation& obs, const std::vector<perception::TagDetection>& detections);
  vpHomogeneousMatrix bin_pose(std::size_t bin) const;
  void locate_fallen_by_change(const Observation& obs);
  bool choose_target(const Observation& obs);
  bool recover_fallen(const Observation& obs, Action* action);
  void check_placed(const Observation& obs, std::size_t track);
  static constexpr int kCameraFrames = 10;  ///< reference-tag sightings averaged for the camera pose

  std::filesystem::path model_dir_;
  LearnedPolicyConfig config_;
  struct Model;
  std::unique_ptr<Model> model_;
  std::unique_ptr<Episode> ep_;
  long scene_frames_ = 0, crops_ = 0, given_up_ = 0, cnn_ = 0, fallback_ = 0, looked_again_ = 0, placed_again_ = 0;
  long episode_scene_frames0_ = 0, episode_crops0_ = 0, episode_given_up0_ = 0;  // at reset()
  long episode_looked_again0_ = 0, episode_placed_again0_ = 0;
  long blind_at_change_ = 0, episode_blind_at_change0_ = 0;  // unread fallen objects grasped where the scene changed
  long unseen_in_bin_ = 0, episode_unseen_in_bin0_ = 0;      // unread fallen objects taken to lie in their bin
  long reclassified_ = 0, episode_reclassified0_ = 0;        // missed grasps taken again as the runner-up class
};

}  // namespace vbc::app
