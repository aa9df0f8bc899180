#pragma once
/// @file
/// The wrist-camera half of a pick-and-place, shared by the visual-servo expert and the learned
/// policy: for one object at a time, finds the object's and the bin's tags among the wrist
/// camera's detections, estimates their poses (each from its previous one, for the planar
/// ambiguity), fills control's SkillObservation from them and the arm, and ticks
/// PickPlaceSkill on the phase chosen by the caller (the expert's ground-truth phase machine,
/// or the learned policy's CNN phase).
///
/// Inputs per tick: the wrist detections, the arm, optional base-frame estimates of the two
/// tags (from a scene camera). Output: the skill's command. Frames as DESIGN.md: b base,
/// e flange, c wrist camera, t tag, k bin.

#include <memory>
#include <optional>
#include <vector>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpHomogeneousMatrix.h>

#include "vbc/control/pick_place_skill.hpp"
#include "vbc/perception/tag_detector.hpp"
#include "vbc/perception/tag_family.hpp"
#include "vbc/sim/arm_interface.hpp"
#include "vbc/sim/sim_config.hpp"

namespace vbc::app {

/// Whether a detection is the tag `tag` (same family and id).
bool same_tag(const perception::TagDetection& detection, const sim::TagConfig& tag);
/// The tag families of the cell's objects and bins, each once, objects' first.
/// @throws std::invalid_argument for an unknown family name.
std::vector<perception::TagFamily> scenario_tag_families(const sim::SimConfig& cell);

/// Place points k_M_slot of `count` objects sharing `bin`: side by side along its y axis.
std::vector<vpHomogeneousMatrix> bin_slots(const sim::BinConfig& bin, std::size_t count);

/// Where along its length a long object is held: a pen a quarter of its length off-centre,
/// toward the wrist camera (held at its middle it covers the camera's view of the bin tag);
/// 0 for the other shapes [m].
double grasp_offset(const sim::ObjectConfig& object);

/// SkillTask::tag_M_place of the slot k_M_slot of `bin`: in the bin tag's frame, at the tag's
/// level.
vpHomogeneousMatrix bin_tag_M_place(const sim::BinConfig& bin, const vpHomogeneousMatrix& k_M_slot);

/// The geometry of picking `object` (class data: its shape and size) and placing it at
/// k_M_slot in `bin`: pads around the object's middle (a pen off-centre, grasp_offset), across
/// its narrow side; set down 1 cm above the bin floor; the place point from the bin tag.
control::SkillTask pick_place_task(const sim::ObjectConfig& object, const sim::BinConfig& bin,
                                   const vpHomogeneousMatrix& k_M_slot);

class ServoDriver {
 public:
  /// @param config skill settings (its servo.period, tag_size and bin_tag_size are set per target)
  /// @param wrist_cam wrist camera intrinsics; e_M_c its pose on the flange; e_M_tcp the TCP's
  ServoDriver(control::SkillConfig config, const vpCameraParameters& wrist_cam,
              const vpHomogeneousMatrix& e_M_c, const vpHomogeneousMatrix& e_M_tcp);
  ~ServoDriver();
  ServoDriver(const ServoDriver&) = delete;
  ServoDriver& operator=(const ServoDriver&) = delete;

  /// A new pick-and-place of the object with `object_tag` into the bin with `bin_tag`, at
  /// control period `period_s`: a fresh skill with `task` (e.g. pick_place_task()).
  /// @throws std::invalid_argument for an invalid config or task.
  void start(const sim::TagConfig& object_tag, const sim::TagConfig& bin_tag,
             const control::SkillTask& task, double period_s);
  /// Whether start() was called.
  bool active() const { return skill_ != nullptr; }
  /// The skill forgets its phase (a retry enters it anew).
  void restart_phase();
  /// The command in force when another controller sent the last one (PickPlaceSkill::continue_from).
  void continue_from(const vpColVector& qdot);

  /// One tick pursuing `phase`. `wrist_tags`: this frame's wrist detections, or nullptr when
  /// the wrist image was not rendered (then neither tag is visible). Never throws.
  control::SkillCommand tick(const std::vector<perception::TagDetection>* wrist_tags,
                             const sim::ArmInterface& arm,
                             const std::optional<vpHomogeneousMatrix>& b_M_target,
                             const std::optional<vpHomogeneousMatrix>& b_M_bin,
                             control::Phase phase);

  /// The observation the last tick gave the skill (flange pose b_M_e etc.).
  const control::SkillObservation& last_observation() const { return last_obs_; }

 private:
  control::SkillConfig config_;
  vpCameraParameters cam_;
  vpHomogeneousMatrix e_M_c_, e_M_tcp_;
  sim::TagConfig object_tag_, bin_tag_;
  bool blind_ = false;  // SkillTask::blind: the target's wrist sightings are not passed on
  std::unique_ptr<control::PickPlaceSkill> skill_;
  std::optional<vpHomogeneousMatrix> previous_target_, previous_bin_;
  control::SkillObservation last_obs_;
};

}  // namespace vbc::app
