#pragma once
/// @file
/// Perception and classification over a recorded demonstration video (`vbc run`): each frame,
/// AprilTags of the registry's families are detected and posed, fused into object and bin
/// poses (SceneEstimator) and put in the world frame by the reference tag (the camera is taken
/// as fixed: the last sighting of the world tag holds while it is hidden); with a model, the
/// crop around each seen object (its projected bounding box, the ROI the recorder labels) is
/// classified (object class and action phase, phases filtered per object by PhaseFilter; after
/// the last frame, the phases of the whole demonstration are decoded in the order the objects
/// were handled, segment_phases). While the gripper hides the handled object's tag its window
/// follows it by appearance (HeldObjectTracker).
/// Output: every object's world track (for extract_task), the start poses of objects (resting
/// upright: the ray through the tag's centre meets the plane of the tag's resting height, as a
/// small tag's distance is its least accurate part) and bins, class votes, the handling order
/// and the first time of each decoded phase; optionally an annotated copy of the video, drawn
/// in a second pass with the decoded phases.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "vbc/app/io/camera_file.hpp"
#include "vbc/app/loop/progress.hpp"
#include "vbc/app/video/demo_scene.hpp"
#include "vbc/app/video/phase_segmentation.hpp"
#include "vbc/app/video/task_extraction.hpp"
#include "vbc/perception/scene_registry.hpp"
#include "vbc/policy/phase_filter.hpp"
#include "vbc/policy/policy_model.hpp"

namespace vbc::app {

/// Settings of the analysis.
struct DemoAnalysisConfig {
  /// Start poses: the median over this many first frames in which an item is seen with the
  /// world tag known (>= 1).
  int start_frames = 10;
  double quad_decimate = 1.0;  ///< tag detector quad decimation (>= 1)
  int threads = 1;             ///< tag detector threads
  /// While an object's tag is hidden (the gripper over it), the action head keeps looking at
  /// the window where the tag was last seen, for up to this long [s] (>= 0), or, for the object
  /// being handled, the window that follows it (HeldObjectTracker). Its class vote counts
  /// only frames that show the tag.
  double hidden_window_s = 3.0;
  /// Each object's phase filter, frame by frame: it tells the object being handled (filtered
  /// phase descend to place: HeldObjectTracker follows it once its tag is hidden). Two phases
  /// may be skipped: the grasp lasts 0.4 s and the lift 1 s, and the action head (trained to
  /// name the phase 0.3 s ahead) may never give them a majority. The reported phases and the
  /// annotated video's labels come from the decoding (`segmentation`), not from it.
  policy::PhaseFilterConfig phases = {7, 0.5, true, 2};
  /// The phases of the whole video, decoded after its last frame (phase_first_s).
  PhaseSegmentationConfig segmentation;
  /// @throws std::invalid_argument naming the field.
  void validate() const;
};

/// What the video shows of one matched object.
struct DemoObject {
  std::string name;            ///< the scenario's name
  std::string registry_name;   ///< the scene file's name
  std::string registry_class;  ///< the class the scene file (else the scenario) gives it
  ObjectTrack track;           ///< world positions over the frames
  std::size_t frames_seen = 0;
  /// Model votes: frames in which each object class (model order) had the highest score.
  std::vector<int> class_votes;
  /// Mean score of each class over the classified frames.
  std::vector<double> class_score;
  /// First time [s] of each phase (kPhaseNames order) in the decoded demonstration
  /// (segment_phases over the whole video, in the handling order), -1 never: an object is in
  /// no phase outside its stretch of the handling.
  std::vector<double> phase_first_s;
};

struct DemoAnalysis {
  std::size_t frames = 0;
  double fps = 0;
  double duration_s = 0;
  std::size_t frames_with_tags = 0;   ///< frames with at least one tag of a registry family
  std::size_t frames_with_world = 0;  ///< frames with the world tag detected
  std::vector<std::string> unknown_tags;  ///< "36h11:7": seen, but not in the scene file
  std::vector<DemoObject> objects;        ///< SceneMatch::objects order
  ObservedScene start;                    ///< start poses (SceneMatch order)
  std::vector<BinRegion> bins;            ///< footprints at the observed (else scenario) pose
  std::vector<std::string> model_object_classes;  ///< the model's, empty without a model
  /// With a model: objects (indices into `objects`) in the order they were handled (first
  /// followed in the gripper, else first seen away from their start), and the decoded phase of
  /// every frame.
  std::vector<std::size_t> handling_order;
  std::vector<SegmentedFrame> segmentation;
  double wall_time_s = 0;
};

/// Runs the analysis.
/// @param[in] model      optional; its heads must be "object" and "action" (checked by the caller)
/// @param[in] annotated  if not empty: the annotated video (.mp4) written there
/// @param[in] progress   reports the frames perceived ("perceive")
/// @throws std::invalid_argument for an unreadable video, frames of another size than the
/// camera file's; std::runtime_error for an output that cannot be written.
DemoAnalysis analyse_demo(const std::filesystem::path& video, const CameraFile& camera,
                          const perception::SceneRegistry& registry, const Scenario& scenario,
                          const SceneMatch& match, policy::PolicyModel* model,
                          const std::filesystem::path& annotated,
                          const DemoAnalysisConfig& config = {},
                          const ProgressFactory& progress = {});

}  // namespace vbc::app
