#pragma once
/// @file
/// The visual-servo expert (`vbc sim --policy expert`): each tick the wrist camera image is
/// searched for AprilTags (perception's TagDetector), the target's and the bin's tag poses are
/// estimated (estimate_tag_pose), and control's PickPlaceSkill turns them into joint
/// velocities and a gripper command. A fixed scene camera, when the scenario has one, gives
/// the tags' rough poses so the arm can steer toward a tag the wrist camera does not see yet.
/// Ground truth is used only to choose the phase (held? dropped? placed?) and the object's
/// class (hence its bin and grasp height): what the learned policy will replace.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "vbc/app/io/servo_plot.hpp"
#include "vbc/app/loop/episode_runner.hpp"
#include "vbc/app/loop/fallen_object_search.hpp"
#include "vbc/app/loop/loop_detector.hpp"
#include "vbc/control/joint_homing.hpp"
#include "vbc/control/pick_place_skill.hpp"
#include "vbc/perception/region_tag_detector.hpp"
#include "vbc/perception/tag_detector.hpp"

namespace vbc::app {

/// Settings of the expert.
struct ExpertConfig {
  control::SkillConfig skill;              ///< servo and phase machine (period = 1 / rate)
  /// Families are taken from the scenario; see loop_detector_config() for the rest.
  perception::TagDetectorConfig detector = loop_detector_config();
  /// Detection in windows around the tags last seen, per camera. The scene camera's tags
  /// stand still but for the one handled: a full search every 4th look (2 s).
  perception::RegionSearchConfig scene_search{4};
  /// The wrist camera: a full search every 10th tick (a third of a second at 30 Hz) finds the
  /// tags that come into view.
  perception::RegionSearchConfig wrist_search{10};
  int max_attempts = 3;       ///< tries per object (a failed phase restarts it)
  int scene_every = 15;       ///< re-detect in the scene camera every this many ticks
  /// Demonstrations for the learned policy (`vbc collect --goal-dwell`): at the goal of each
  /// phase, hold this long before moving on, the frames labelled with the next phase (after
  /// the retreat: approach, the next object's, in this object's window) [s]. The learned policy's skill waits at a goal until its CNN names a later phase;
  /// without these frames the demonstrations show a goal only as the last frames of its own
  /// phase, and the CNN names the phase it is in. 0: move on at once (the evaluated expert).
  double goal_dwell_s = 0;
  /// Between objects the arm returns to its start posture in joint space, within the skill's
  /// velocity and acceleration limits: steering straight from a bin to the next object could
  /// fold the arm.
  control::JointHomingConfig home;
  /// An object that fell from the gripper (`--faults slip`): the scene camera's sightings this
  /// long after the fall are of it at rest [s] (earlier ones, of it still bouncing or rolling,
  /// are ignored). One the scene camera has not found where it fell: the wrist camera looks for
  /// it around the point it fell from, once the expert has waited still at home
  /// search_after_s for the scene camera [s].
  double fall_settle_s = 1.0;
  FallenSearchConfig search;
  double search_after_s = 1.0;
  /// One step of an explicit plan: put the object of this name into the bin of this name.
  struct PlanStep {
    std::string object, bin;
  };
  /// Empty (default): every object goes to the first bin that accepts its class, in the
  /// scenario's order. Otherwise exactly these steps, in this order (`vbc run`: the task shown
  /// in a demonstration); objects not in the plan are left alone. reset() throws
  /// std::invalid_argument for a name the scenario lacks or an object planned twice.
  std::vector<PlanStep> plan;
};

/// How the gripper met an object at grasp (ground truth), for the alignment report.
struct GraspAlignment {
  std::uint64_t seed = 0;
  std::string object;
  double horizontal_m = 0;  ///< TCP to the intended grasp point (the centre; a pen: off-centre
                            ///< along its length), in the object's horizontal plane [m]
  double vertical_m = 0;    ///< along the vertical [m]
  double yaw_rad = 0;       ///< pads' axis against the object's grasp axis, modulo pi [rad]
};

/// One grasp as the report lists it: {"seed", "object", "horizontal_m", "vertical_m", "yaw_rad"}.
nlohmann::json grasp_json(const GraspAlignment& grasp);

/// The distribution of grasp alignment errors (count, mean, median, p95, max of the horizontal
/// and vertical offsets [m] and the yaw [rad]) and every grasp, for the JSON report.
nlohmann::json grasp_alignment_report(const std::vector<GraspAlignment>& grasps);
/// One line for humans: "grasp alignment over N grasps: horizontal mean ... mm, ...".
std::string grasp_alignment_summary(const std::vector<GraspAlignment>& grasps);

/// The visual-servo expert policy.
class ExpertPolicy : public Policy {
 public:
  explicit ExpertPolicy(ExpertConfig config = {});
  ~ExpertPolicy() override;

  std::string name() const override { return "expert"; }
  bool uses_ground_truth() const override { return true; }
  bool uses_images() const override { return true; }
  std::vector<std::string> uses() const override {
    return {"wrist camera: tags (visual servo)", "scene camera: tags (rough poses)",
            "ground truth: phase and class", "arm state and kinematics"};
  }
  /// The wrist camera every tick, the scene camera every scene_every ticks.
  bool wants_image(std::size_t camera, long tick) const override;
  /// It reads only its tag search windows: those are rendered, not the whole frames.
  bool renders_on_demand() const override { return true; }
  /// @throws std::invalid_argument for an invalid config, a scenario without a wrist camera,
  /// an object no bin accepts or an unknown tag family.
  void reset(const Scenario& scenario, std::uint64_t seed) override;
  Action act(const Observation& obs) override;

  /// Writes one servo-error PNG per episode into `dir` (episode_<seed>.png).
  void set_plot_dir(std::filesystem::path dir) { plot_dir_ = std::move(dir); }
  /// Grasp alignments of every episode run so far.
  const std::vector<GraspAlignment>& grasp_alignments() const { return alignments_; }
  /// Writes the pending plot (done automatically when an episode ends or the next starts).
  void flush_plot();
  /// {"grasps": [...]}: this episode's grasp alignments (grasp_alignment_report's entries).
  nlohmann::json episode_stats() const override;
  /// {"expert": {"full_search_every": {"scene", "wrist"}}}
  nlohmann::json report_config() const override;
  void finish_run() override { flush_plot(); }

 private:
  struct Episode;
  Action decide(const Observation& obs);  // act() less the bookkeeping of the command sent
  ExpertConfig config_;
  std::filesystem::path plot_dir_;
  std::vector<GraspAlignment> alignments_;
  std::unique_ptr<Episode> ep_;
};

}  // namespace vbc::app
