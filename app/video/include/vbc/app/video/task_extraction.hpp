#pragma once
/// @file
/// The task a pick-and-place demonstration shows: which object went into which bin, in which
/// order. Input: the world position of every object over the frames of the video (from its
/// tags), and the bins' footprints. An object counts as placed when it started on the table
/// (its first observations outside every bin) and its last observations rest inside one bin's
/// footprint, low (near its resting height); it was picked just after the last frame it was
/// seen at its start position (before that rest), placed at the first frame of that rest. Steps are ordered by the
/// time of placing. Pure function of its inputs: no video, no perception.

#include <string>
#include <vector>

#include <visp3/core/vpHomogeneousMatrix.h>

namespace vbc::app {

/// Where an object was in one frame (the centre of the object, world frame, z up from the
/// table top) [m].
struct TrackPoint {
  int frame = 0;
  double t = 0;  ///< time of the frame in the video [s]
  double x = 0, y = 0, z = 0;
};

/// One object's track over the video: its observed frames, in increasing frame order (frames
/// where it is not seen are simply absent).
struct ObjectTrack {
  std::string object;
  double rest_z = 0;  ///< height of its centre when resting on a flat surface [m]
  std::vector<TrackPoint> points;
};

/// A bin's footprint on the table: its inside, centred on w_M_k, x and y along its axes.
struct BinRegion {
  std::string bin;
  vpHomogeneousMatrix w_M_k;
  double size_x = 0, size_y = 0;  ///< inside dimensions [m]
};

/// Thresholds of the extraction.
struct TaskExtractionConfig {
  /// Observations at the start of a track that must lie outside every bin (on the table).
  int min_start_frames = 3;
  /// Observations at the end of a track that must rest inside the same bin.
  int min_rest_frames = 3;
  /// "Resting": centre at most this far above its resting height [m] (a held object over a
  /// bin is higher).
  double rest_tolerance_m = 0.03;
  /// Moved from its start: the centre left a sphere of this radius around the median of its
  /// first observations [m] (larger than the pose noise of a small tag).
  double moved_m = 0.02;

  /// @throws std::invalid_argument "TaskExtractionConfig::<field> = <v>. Violated constraint: ..."
  void validate() const;
};

/// One step of the demonstrated task.
struct DemoStep {
  std::string object, bin;
  int picked_frame = 0;  ///< the frame after its last sighting at the start position
  double picked_at_s = 0;
  int placed_frame = 0;  ///< first frame of its final rest in the bin
  double placed_at_s = 0;
  double start_x = 0, start_y = 0;  ///< where it started (median of the first observations) [m]
};

/// An object that is not part of the task, and why.
struct NotImitated {
  std::string object;
  std::string reason;  ///< e.g. "not moved", "moved but did not end in a bin"
};

/// The demonstrated task.
struct ExtractedTask {
  std::vector<DemoStep> steps;        ///< in the order of placing
  std::vector<NotImitated> others;   ///< every other object, in the tracks' order
};

/// Extracts the task. Tracks with fewer than min_start_frames observations count as "seen too
/// briefly". @throws std::invalid_argument for an invalid config or a track whose frames are
/// not increasing.
ExtractedTask extract_task(const std::vector<ObjectTrack>& tracks,
                           const std::vector<BinRegion>& bins,
                           const TaskExtractionConfig& config = {});

}  // namespace vbc::app
