#pragma once
/// @file
/// A look for an object that fell from the gripper (`--faults slip`) where the scene camera
/// cannot find it: a box or a can that tipped over shows its tag on a side, and a side that
/// faces the arm faces away from the scene camera opposite it. The wrist camera tours a few
/// viewpoints around the point the object fell from, each looking down at it obliquely, first
/// from the arm's side, then from either flank; the policy watches the wrist detections for
/// the object's tag meanwhile and ends the tour when it finds it.
///
/// The moves are straight moves of the wrist camera (control/straight_move.hpp), within every
/// command limit. Frames as DESIGN.md: b arm base (z up), e flange, c wrist camera.

#include <cstddef>
#include <optional>
#include <vector>

#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>

#include "vbc/app/loop/lying_object.hpp"
#include "vbc/control/skill_config.hpp"
#include "vbc/perception/tag_detector.hpp"
#include "vbc/sim/arm_interface.hpp"
#include "vbc/sim/sim_config.hpp"

namespace vbc::app {

/// The tour's geometry and pace.
struct FallenSearchConfig {
  double view_distance = 0.28;  ///< wrist camera to the point looked at [m]
  /// Where a viewpoint looks from: its direction around the point, from the direction toward
  /// the arm base (0: between the base and the point), and the line of sight's elevation above
  /// the table [rad].
  struct Viewpoint {
    double azimuth = 0;
    double elevation = 0;
  };
  /// In the order visited, or its reverse, whichever starts nearer the camera: a sweep at 45
  /// degrees from one flank past the scene camera's side to the other (between the base and
  /// the point, at 45 degrees, the arm cannot take the camera).
  std::vector<Viewpoint> viewpoints = {{0.8, 0.785}, {1.6, 0.785}, {2.4, 0.785},
                                       {-2.4, 0.785}, {-1.6, 0.785}, {-0.8, 0.785}};
  double arrived_m = 0.03;      ///< a viewpoint is reached this close [m] ...
  double arrived_rad = 0.15;    ///< ... and turned this close [rad]
  /// Held at each viewpoint once reached [s]. The policies search the whole wrist image every
  /// tick of a tour, so a tag in view is found as the camera passes.
  double dwell_s = 0.0;
  double viewpoint_timeout_s = 2.5;  ///< an unreachable viewpoint is left after this [s]
  /// @throws std::invalid_argument "FallenSearchConfig::<field> = <v>. Violated constraint: ..."
  void validate() const;
};

/// The wrist camera's goals b_M_c, in config.viewpoints' order: each at view_distance from
/// `b_point` (on the table, in the base frame), looking at it from its viewpoint,
/// turned about its line of sight as little as possible from `b_M_c_from` (and each from the
/// one before), so the tour does not wind the wrist up.
std::vector<vpHomogeneousMatrix> fallen_search_viewpoints(const vpTranslationVector& b_point,
                                                          const vpHomogeneousMatrix& b_M_c_from,
                                                          const FallenSearchConfig& config);

/// Where a tour looks: the point on the table (world z = 0) below the TCP `b_M_tcp`, in the
/// base frame; `w_M_b` is the base in the world.
vpTranslationVector table_point_below(const vpHomogeneousMatrix& w_M_b, const vpHomogeneousMatrix& b_M_tcp);

/// A fallen object as the wrist camera sees it.
struct FallenSighting {
  perception::TagDetection detection;  ///< its tag in the image
  vpHomogeneousMatrix w_M_t;           ///< its tag, levelled (level_tag_pose)
  std::optional<LyingGrasp> lying;     ///< lying on its side: where to grasp it blind
};

/// The sighting of the object with `tag` (its `shape`: class data) among the wrist camera's
/// `detections`, from intrinsics `cam` at `w_M_c`; std::nullopt when it is not among them or its
/// pose cannot be estimated.
std::optional<FallenSighting> sight_fallen_object(const std::vector<perception::TagDetection>& detections,
                                                  const sim::TagConfig& tag, const sim::ObjectConfig& shape,
                                                  const vpCameraParameters& cam, const vpHomogeneousMatrix& w_M_c);

/// The tour, one tick at a time.
class FallenObjectSearch {
 public:
  /// @param skill  the limits and straight-move pace (SkillConfig::servo, move_speed, move_gain)
  /// @param e_M_c  the wrist camera on the flange
  /// @throws std::invalid_argument for an invalid config
  FallenObjectSearch(control::SkillConfig skill, const vpHomogeneousMatrix& e_M_c,
                     FallenSearchConfig config = {});

  /// A tour around `b_point` (on the table, in the base frame), starting from the command in
  /// force `qdot`: config.viewpoints in order or reversed, whichever starts nearer the camera.
  void start(const vpTranslationVector& b_point, const sim::ArmInterface& arm, const vpColVector& qdot);
  /// Whether a tour is under way (viewpoints left).
  bool active() const { return next_ < goals_.size(); }
  /// The wrist camera's goals b_M_c of the tour, in the order visited.
  const std::vector<vpHomogeneousMatrix>& tour() const { return goals_; }
  /// The viewpoint pursued (its place in the tour); == viewpoints' size once over.
  std::size_t viewpoint() const { return next_; }
  /// One tick of `period` [s]: the joint speeds toward the viewpoint, held there dwell_s, then
  /// the next one; once over (or for a degenerate input), a stop within the acceleration limit.
  vpColVector tick(const sim::ArmInterface& arm, double period);
  /// Ends the tour (the object was found).
  void stop() { next_ = goals_.size(); }

 private:
  control::SkillConfig skill_;
  vpHomogeneousMatrix e_M_c_;
  FallenSearchConfig config_;
  std::vector<vpHomogeneousMatrix> goals_;
  std::size_t next_ = 0;
  double in_viewpoint_s_ = 0;  // time spent pursuing the current viewpoint
  double held_s_ = 0;          // time held at it once reached
  vpColVector sent_;           // the command in force
};

}  // namespace vbc::app
