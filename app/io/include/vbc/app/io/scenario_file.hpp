#pragma once
/// @file
/// Scenario files (YAML, DESIGN.md "File formats"): the cell (arm URDF, table, objects, bins),
/// cameras, randomisation, time limit and success tolerances, parsed with yaml-cpp into sim's
/// config structs. Unknown keys are errors naming the file, the field and its value.
/// assets/scenarios/sort3.yaml documents every field.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "vbc/sim/renderer.hpp"
#include "vbc/sim/sim_config.hpp"

namespace vbc::app {

/// A camera of the scenario: fixed in the world, or on the wrist (pose from the arm's e_M_c).
struct ScenarioCamera {
  std::string name = "scene";
  bool on_wrist = false;
  sim::CameraView view;  ///< intrinsics, size; w_M_c for a fixed camera
};

/// Where an object may be placed when positions are randomised.
struct PlacementRegion {
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0;  ///< [m], world
  double yaw_min = 0, yaw_max = 0;                    ///< [rad]
};

/// A scene family's object list (randomisation.objects): the objects of an episode are drawn
/// from the scenario's `objects`, which become templates (one or more per class).
struct ObjectDraw {
  bool enabled = false;
  int count_min = 0, count_max = 0;  ///< objects per episode
  /// Where they are placed (x, y); each keeps its template's yaw range.
  PlacementRegion region;
  double size_scale_min = 1.0, size_scale_max = 1.0;  ///< one factor per object, all sizes
};

/// Object (and distractor) colours drawn per episode (randomisation.colors): uniform in HSV
/// over hue bands, or one of a palette's colours. Unset: the templates' own colours.
struct ColorDraw {
  enum class Mode { kOwn, kHsv, kPalette } mode = Mode::kOwn;
  std::vector<std::array<double, 2>> hue_bands;  ///< [degrees), kHsv; drawn by band width
  double saturation_min = 0, saturation_max = 1, value_min = 0, value_max = 1;
  std::vector<sim::Rgb> palette;  ///< kPalette
};

/// Untagged objects that are not sorted (randomisation.distractors), placed in the objects'
/// region.
struct DistractorDraw {
  int count_min = 0, count_max = 0;
  std::vector<sim::ObjectShape> shapes;  ///< drawn uniformly
  double size_min = 0.02, size_max = 0.05;  ///< per size dimension [m]
};

/// What changes from one episode seed to the next.
struct Randomisation {
  bool positions = true;       ///< objects drawn in their regions (no overlap)
  double color_jitter = 0.0;   ///< +- per channel on object colours, in [0, 0.5]
  bool lighting = false;       ///< light direction and levels drawn per episode
  bool tag_ids = false;        ///< object tag ids drawn from [tag_id_min, tag_id_max] (distinct)
  int tag_id_min = 0, tag_id_max = 0;
  bool table_texture = false;  ///< a seeded noise texture on the table
  double image_noise = 0.0;    ///< Gaussian pixel noise std. dev. [grey levels]
  ObjectDraw objects;          ///< a family: how many objects, which classes, where, how big
  ColorDraw colors;
  DistractorDraw distractors;
  double bin_shift = 0.0;      ///< each bin moved by up to this along x and y [m]
  double bin_turn = 0.0;       ///< ... and turned by up to this [rad]
  /// Each fixed camera displaced by up to this along each axis [m] and turned by up to this
  /// angle [rad] about a random axis, as a re-mounted camera would be. Policies are told the
  /// nominal pose (the calibration); the learned one corrects it with the reference tag.
  double camera_shift = 0.0, camera_turn = 0.0;
};

/// When an episode counts as a success.
struct SuccessCriteria {
  double margin = 0.0;             ///< object centre this far inside the bin walls [m]
  double max_speed = 0.02;         ///< object at rest: speed below this [m/s]
  double arm_clearance = 0.05;     ///< TCP this far above the top of every bin wall [m]
  double settle_time = 0.5;        ///< zero command after the policy ends, before judging [s]
};

/// A parsed scenario.
struct Scenario {
  std::string path;  ///< the file, for messages
  std::string name;
  /// The nominal cell (object poses before randomisation). In a scene family
  /// (randomisation.objects) its objects are the templates the episode's objects are drawn from.
  sim::SimConfig sim;
  std::vector<PlacementRegion> regions;  ///< per object; used when randomisation.positions
  std::vector<ScenarioCamera> cameras;   ///< at least one; the first fixed one is "the scene"
  sim::RenderConfig render;
  Randomisation randomisation;
  double time_limit = 60.0;     ///< simulated seconds per episode
  double control_rate = 30.0;   ///< policy ticks per second (= camera rate) [Hz]
  SuccessCriteria success;
};

/// Index of the first camera on the wrist (on_wrist) or fixed in the world (!on_wrist, "the
/// scene"), -1 when there is none.
int first_camera(const Scenario& scenario, bool on_wrist);

/// Reads and validates a scenario. Relative paths (the URDF) resolve against the file's folder.
/// @throws std::invalid_argument "scenario 'FILE': FIELD = VALUE. ..." for a missing file,
/// malformed YAML, an unknown or ill-typed field, or an invalid cell (SimConfig::validate).
Scenario load_scenario(const std::string& path);

}  // namespace vbc::app
