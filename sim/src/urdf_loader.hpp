#pragma once
// Builds the Simbody bodies of a URDF robot (parsed with urdfdom) into an existing matter
// subsystem. Private to sim: Simbody types appear only here and in src/.

#include <map>
#include <string>
#include <vector>

#include "Simbody.h"

namespace vbc::sim::internal {

/// Where a URDF link ended up: fixed-joint children are lumped into their parent body, so a
/// link is a Simbody body plus the link frame in that body.
struct LinkFrame {
  SimTK::MobilizedBodyIndex body;
  SimTK::Transform B_X_L;  // link frame L in body frame B
};

/// One movable URDF joint (revolute, continuous or prismatic) = one Pin or Slider mobilizer.
struct JointInfo {
  std::string name;
  bool prismatic = false;
  bool continuous = false;
  SimTK::MobilizedBodyIndex body;  // the mobilized body whose inboard mobilizer it is
  double lower = 0, upper = 0, velocity = 0, effort = 0;
};

/// A joint that mimics another: its child link is welded where q = 0 puts it and follows the
/// driver only in the pictures (World::visuals). A mimic constraint would make every
/// integrator step solve for its multiplier, which cost half of an arm-only step (perf, sort3);
/// a gripper's mirrored finger carries no load, so its 30 g ride with the hand instead.
struct MimicFollower {
  std::string joint;               // the mimic joint
  SimTK::MobilizedBodyIndex body;  // the welded body of its child link
  SimTK::MobilizedBodyIndex driver;  // the mobilized body of the joint it mimics
  bool prismatic = false;
  SimTK::UnitVec3 axis;  // in the body frame (the joint frame at q = 0)
  double multiplier = 1, offset = 0;

  /// The link's motion in its body frame for the driver's coordinate q.
  SimTK::Transform motion(double q_driver) const;
};

/// What load_urdf() built.
struct UrdfModel {
  std::string robot_name;
  std::map<std::string, LinkFrame> links;
  std::vector<JointInfo> joints;  // movable joints, in depth-first tree order from the root
  std::vector<MimicFollower> followers;  // mimic joints
  double total_mass = 0;

  const LinkFrame& link(const std::string& name) const;  // throws naming the link
  const JointInfo& joint(const std::string& name) const;  // throws naming the joint
};

/// Parses `urdf_path` and adds its bodies to `matter`, the root link welded to Ground at
/// G_X_root. Fixed joints are merged; mimic joints become MimicFollowers; visuals (box,
/// cylinder, sphere, mesh) become body decorations with the URDF material colour.
/// @throws std::invalid_argument naming the file, the link or joint, and the bad value.
UrdfModel load_urdf(const std::string& urdf_path, SimTK::SimbodyMatterSubsystem& matter,
                    const SimTK::Transform& G_X_root);

/// URDF origin (xyz, rpy space-fixed X-Y-Z) as a Simbody transform.
SimTK::Transform to_transform(double x, double y, double z, double qx, double qy, double qz,
                              double qw);

}  // namespace vbc::sim::internal
