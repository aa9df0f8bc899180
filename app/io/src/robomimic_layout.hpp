#pragma once
// The names of robomimic's layout that vbc's writer and reader share (docs/formats.md
// "robomimic HDF5"), and the exact action scaling.

#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vbc/policy/dataset.hpp"

namespace vbc::app::robomimic {

// robomimic's own keys.
inline constexpr const char* kData = "data";
inline constexpr const char* kMask = "mask";
inline constexpr const char* kObs = "obs";
inline constexpr const char* kNextObs = "next_obs";
inline constexpr const char* kActions = "actions";
inline constexpr const char* kRewards = "rewards";
inline constexpr const char* kDones = "dones";
inline constexpr const char* kStates = "states";
inline constexpr const char* kImageSuffix = "_image";  // obs/<camera>_image

// Low-dimensional observations, named as robosuite names them for robot 0.
inline constexpr const char* kJointPos = "robot0_joint_pos";
inline constexpr const char* kJointVel = "robot0_joint_vel";
inline constexpr const char* kGripper = "robot0_gripper";

// vbc's per-frame labels (obs/vbc_*: robomimic loads only the obs keys a config names, so
// these ride along unseen by it).
inline constexpr const char* kVbcPrefix = "vbc_";
inline constexpr const char* kVbcAction = "vbc_action";                // int32 action class, -1 none
inline constexpr const char* kVbcTargetClass = "vbc_target_class";     // int32 object class, -1 none
inline constexpr const char* kVbcTargetObject = "vbc_target_object";   // int32 into demo attr vbc_target_objects
inline constexpr const char* kVbcRoi = "vbc_roi";                      // int32 (x, y, w, h)
inline constexpr const char* kVbcTime = "vbc_t";                       // float64 seconds

// The env_args key that marks a file vbc wrote (and holds what import needs to undo).
inline constexpr const char* kVbcEnvKey = "vbc";
inline constexpr const char* kVbcFormat = "vbc-robomimic";
inline constexpr int kVbcVersion = 1;

/// The columns of `actions`: frames.csv's commanded camera twist, then the gripper.
inline const std::vector<std::string>& action_columns() {
  static const std::vector<std::string> names = {"vx", "vy", "vz", "wx", "wy", "wz", "gripper"};
  return names;
}

/// The smallest power of two >= max |value| (1 for all zeros): dividing by it puts the
/// values in [-1, 1] and multiplying undoes it exactly (only the exponent changes).
double power_of_two_scale(double max_abs);

/// A camera as dataset.json writes it ({"name", "width_px", "height_px", "px", "py", "u0",
/// "v0"}), and back (missing numbers are 0).
nlohmann::json camera_json(const policy::CameraSpec& camera);
policy::CameraSpec camera_from_json(const nlohmann::json& j);

}  // namespace vbc::app::robomimic
