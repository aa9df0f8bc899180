#pragma once
/// @file
/// The configuration of the simulated cell: arm, table, objects, bins and physics. One
/// aggregate with documented defaults (SI units); validate() checks every field. YAML is
/// parsed in app (scenario_file), never here.

#include <array>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <visp3/core/vpHomogeneousMatrix.h>

namespace vbc::sim {

/// Linear RGB colour, each channel in [0, 1].
using Rgb = std::array<double, 3>;

/// An AprilTag printed on a face: family name of libapriltag ("tag36h11", ...), id, and the
/// edge of its black square [m] (ViSP's tag size). The white border is drawn around it.
struct TagConfig {
  std::string family = "tag36h11";
  int id = 0;
  double size = 0.03;
};

/// The arm: a URDF and the names of its frames and gripper, the base pose, and joint control.
struct ArmConfig {
  std::string urdf_path;                  ///< required: path of the URDF file
  vpHomogeneousMatrix w_M_b;              ///< base pose in the world (table top, z up)
  std::string flange_link = "flange";     ///< link of frame e
  std::string tcp_link = "tcp";           ///< link between the finger pads
  std::string camera_link = "camera_link";  ///< link of the wrist camera frame c
  std::string gripper_joint = "left_finger_joint";  ///< prismatic joint driving the gripper
  /// Initial joint positions [rad] (size = arm joints; empty = all zero).
  /// The default: flange pointing down, TCP about 0.32 m above the table at x = 0.36 m.
  std::vector<double> q_initial = {0.0, 0.0, 1.3, 0.27, -1.5708, 0.0};
  /// PD gains per arm joint [N m/rad], [N m s/rad]. Kp as notes/simbody.md §3; Kd of the
  /// wrist set for damping ratio ~1 on the light wrist inertias (Kd = Kp/10 there makes a
  /// 6000/s mode that caps the explicit integrator's step at ~0.5 ms).
  std::vector<double> kp = {400, 400, 300, 60, 60, 30};
  std::vector<double> kd = {40, 40, 30, 2, 2, 0.3};
  double gripper_kp = 500;  ///< finger position gain [N/m]
  double gripper_kd = 5;    ///< finger damping [N s/m]
  double initial_gripper_opening = 0.08;  ///< [m] between the pads
};

/// Shapes of the free objects. Sizes (ObjectConfig::size) per shape:
/// box (x, y, z extents); cylinder (diameter, -, height), axis z; sphere (diameter, -, -);
/// pen (length, diameter, -): a cylinder lying along x.
enum class ObjectShape { kBox, kCylinder, kSphere, kPen };

/// One free object resting on the table, with a tag on its top face, or a distractor.
struct ObjectConfig {
  std::string name = "object";
  std::string class_name = "box";  ///< the class it belongs to (its bin accepts this class)
  ObjectShape shape = ObjectShape::kBox;
  std::array<double, 3> size = {0.04, 0.04, 0.04};  ///< [m], see ObjectShape
  double mass = 0.1;                                 ///< [kg]
  double friction = 0.6;                             ///< Coulomb coefficient on the table
  Rgb color = {0.8, 0.2, 0.2};
  TagConfig tag;
  /// Scenery, not a task object: no tag is drawn on it, it has no class (class_name is
  /// ignored) and no bin; the episode succeeds wherever it ends up.
  bool distractor = false;
  /// Pose in the world. Use rest_pose() for a pose resting on the table.
  vpHomogeneousMatrix w_M_o;
};

/// A bin: a tray standing on the table, open at the top, with its tag lying on the table beside
/// its +x wall (outside the walls, so contents never hide it; +x faces away from the arm in
/// the bundled scenarios, towards the scene camera).
struct BinConfig {
  std::string name = "bin";
  std::vector<std::string> classes;  ///< object classes that belong in this bin
  vpHomogeneousMatrix w_M_k;         ///< pose of the bin centre on the table, z up
  std::array<double, 2> inner_size = {0.14, 0.14};  ///< inside dimensions x, y [m]
  double wall_height = 0.04;                        ///< [m]
  double wall_thickness = 0.008;                    ///< [m]
  Rgb color = {0.25, 0.45, 0.3};
  TagConfig tag;
};

/// The table top (world z = 0 is its surface) and the world reference tag lying on it.
struct TableConfig {
  std::array<double, 2> size = {1.2, 0.9};  ///< x, y [m]
  std::array<double, 2> center = {0.3, 0.0};  ///< centre of the top in the world, x, y [m]
  double thickness = 0.04;                    ///< [m]
  Rgb color = {0.72, 0.66, 0.55};
  cv::Mat texture;  ///< optional RGB texture (CV_8UC3) drawn over the top; empty = plain
  TagConfig reference_tag = {"tag36h11", 100, 0.06};
  vpHomogeneousMatrix w_M_r;  ///< pose of the reference tag in the world (on the top)
};

/// Grasp weld: enabled when the fingers close on an object between the pads.
struct GraspConfig {
  double max_center_offset = 0.015;  ///< |offset| of the object centre from the TCP along the
                                     ///< finger axis and the pad normal plane [m]
  double max_depth_offset = 0.03;    ///< |offset| along the approach (tcp z) [m]
  double close_tolerance = 0.003;    ///< pads closer than object width + this = closed on it
  double release_margin = 0.004;     ///< commanded opening > width + this releases [m]
  double end_margin = 0.015;         ///< a pen may be held off-centre, the pads this far
                                     ///< from its end at least [m]
  /// The grip holds what the pads' friction holds: two pads squeezing at the finger joint's
  /// effort (URDF) with the object's friction carry a force of 2 mu effort on the object, and
  /// a torque about the TCP of that force times pad_radius. A held object loaded beyond
  /// either (pressed into the table, a pen levered on its end) slips out of the grasp, as a
  /// real one would, instead of welding the arm to the table until the integrator stalls.
  bool limit_load = true;
  double pad_radius = 0.01;  ///< lever of the pads' friction against a torque [m]
};

/// The simulated cell. Defaults are the measured choices of notes/simbody.md.
struct SimConfig {
  ArmConfig arm;
  TableConfig table;
  std::vector<ObjectConfig> objects;
  std::vector<BinConfig> bins;
  GraspConfig grasp;
  double gravity = 9.81;                ///< [m/s^2], along -z
  double integrator_accuracy = 1e-4;    ///< RKMerson relative accuracy
  double contact_stiffness = 1e6;       ///< compliant contact stiffness [Pa]
  double contact_dissipation = 1.0;     ///< Hunt-Crossley dissipation [s/m]
  double transition_velocity = 1e-3;    ///< stiction transition velocity [m/s]
  double min_object_clearance = 0.01;   ///< min gap between object footprints [m]
  /// Resting objects are locked in place ("asleep", as game engines deactivate bodies):
  /// their stiff contact then no longer limits the integrator's step. Exact here: nothing but
  /// the grasp weld acts on a resting object (fingers and objects do not collide; of two
  /// objects only two spheres could, and spheres are never grasped), and the grasp wakes it.
  bool sleep_resting_objects = true;
  /// World::step() checks grasp, release and sleep at least this often [s].
  double event_period = 0.034;
  /// World::step() throws SimulationStalled after this many integrator steps in one call: a
  /// stiff contact can shrink the step without end (a normal 1/30 s step takes about 5; a
  /// whole sort3 episode 4,000 to 9,000). A can pressed into a bin floor by a wrong grasp
  /// height crawled 4 s of simulated time in 8 min of wall time (sort3_variant, learned policy).
  long max_steps_per_call = 5000;
  /// An object also wakes when the TCP comes this close to its centre [m]; 0 = never (the
  /// default: with no finger contact, only the grasp can move it). An awake object resting
  /// under the gripper cost 49 ms of CPU per 1/30 s tick (BENCHMARKS.md "closed loop").
  double sleep_wake_distance = 0.0;
  double sleep_speed = 2e-3;          ///< below this speed [m/s] (and 10x it in rad/s) ...
  double sleep_delay = 0.1;           ///< ... for this long [s], an object falls asleep

  /// @throws std::invalid_argument "SimConfig::objects[1].mass = -1. Violated constraint:
  /// mass > 0" for the first field that breaks its rule, including overlapping objects.
  void validate() const;
};

/// Radius of the footprint circle of an object on the table [m].
double footprint_radius(const ObjectConfig& object);
/// Height of the object's top face above its centre when resting upright [m].
double half_height(const ObjectConfig& object);
/// Half sizes of the object's bounding box along its own x, y, z [m].
std::array<double, 3> half_extents(const ObjectConfig& object);
/// Yaw about the object's z of the axis along which a top-down gripper should close on it
/// [rad], relative to the object's x (its tag's x): across the narrow side of a box or a pen,
/// 0 for shapes that are round about z. Defined modulo pi.
double grasp_yaw(const ObjectConfig& object);
/// Where the world puts an object's tag: on its top face, in the object's frame.
vpHomogeneousMatrix object_M_tag(const ObjectConfig& object);
/// Where the world puts a bin's tag: on the table beyond the bin's +x wall, kBinTagGap from
/// it (so the wall does not hide the tag's white border from a camera above the bin), in the
/// bin's frame.
vpHomogeneousMatrix bin_M_tag(const BinConfig& bin);
inline constexpr double kBinTagGap = 0.025;  ///< [m] from the wall's outer face to the tag's
                                              ///< white border
/// The reference tag is drawn this far above the table top (over the table's texture) [m].
inline constexpr double kReferenceTagLift = 0.0006;
/// The pose resting on the table at (x, y) with yaw about z [rad].
vpHomogeneousMatrix rest_pose(const ObjectConfig& object, double x, double y, double yaw);

/// Shape names as used in scenario files: "box", "cylinder", "sphere", "pen".
std::string shape_name(ObjectShape shape);
/// @throws std::invalid_argument for an unknown name.
ObjectShape parse_shape(const std::string& name);

}  // namespace vbc::sim
