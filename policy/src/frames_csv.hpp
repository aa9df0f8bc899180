#pragma once
// The text of frames.csv, shared by the reader (frames_csv.cpp) and EpisodeWriter.

#include <cstddef>
#include <string>

#include "vbc/policy/dataset.hpp"

namespace vbc::policy::detail {

/// "frame,t,action,target_object,target_class,roi_x,roi_y,roi_w,roi_h,q_0..,dq_0..,
/// vx,vy,vz,wx,wy,wz,gripper" for `joints` joints.
std::string frames_csv_header(std::size_t joints);
/// One row. @throws std::invalid_argument for a name with a comma, quote or line break, or
/// for q/dq of another length than `joints`.
std::string frames_csv_row(int frame, const FrameLabels& labels, std::size_t joints);
/// episode.json text (dataset_info.cpp).
std::string episode_info_json(const EpisodeInfo& info);

}  // namespace vbc::policy::detail
