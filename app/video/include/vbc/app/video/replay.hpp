#pragma once
/// @file
/// `vbc run --replay`: perception and policy on a video from the robot's own (wrist) camera,
/// without simulating and without the arm's state. Per frame: the tags and objects seen, the
/// model's class and (filtered) action phase of the target, and the command the skill would
/// send in that phase, as a camera twist v_c [v; w] in the camera frame (the arm's controller
/// maps it to joints): IBVS on the target's tag (approach, pre_grasp) or the bin's tag
/// (transport) toward the skill's desired tag pose, a straight move along the gripper's
/// approach axis at the skill's move speed (descend, place: into it; lift, retreat: out of
/// it), or none (grasp, release); plus the gripper opening. The target is the object kept
/// while it is held (lift to release), otherwise the seen object nearest the image centre.
/// Without a model the phase is unknown and the command servoes to pre_grasp on the target.

#include <cstddef>
#include <filesystem>
#include <string>

#include "vbc/app/loop/progress.hpp"

namespace vbc::app {

struct ReplayOptions {
  std::filesystem::path video, camera, scene, scenario, model;
  bool model_given = false;
  std::filesystem::path out;  ///< JSON Lines, one object per frame ("-": stdout)
  ProgressFactory progress;   ///< reports the frames replayed ("replay"), optional
};

/// What a replay saw, for the caller's summary line.
struct ReplaySummary {
  std::size_t frames = 0;        ///< frames read
  std::size_t with_tags = 0;     ///< frames with at least one tag of the scene file
  std::size_t with_command = 0;  ///< frames for which the skill would send a command
  std::string model_note;        ///< which model was used, and why
};

/// Replays the video and writes the JSON Lines to `options.out`.
/// @throws std::invalid_argument for bad input (as `vbc run`), including a video in which no
/// frame shows a tag of the scene file.
ReplaySummary run_replay(const ReplayOptions& options);

}  // namespace vbc::app
