#include "vbc/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <sstream>
#include <stdexcept>

#include "Simbody.h"
#include "simbody_conversions.hpp"
#include "urdf_loader.hpp"
#include "vbc/sim/tag_texture.hpp"

namespace vbc::sim {

using namespace SimTK;
using internal::to_simtk;
using internal::to_visp;

namespace {

// FNV-1a over an image's size, type and bytes: a key that names the content.
std::string content_key(const cv::Mat& image) {
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&h](const unsigned char* p, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ULL;
  };
  const int header[3] = {image.rows, image.cols, image.type()};
  mix(reinterpret_cast<const unsigned char*>(header), sizeof header);
  for (int y = 0; y < image.rows; ++y) mix(image.ptr(y), image.cols * image.elemSize());
  return std::to_string(h);
}

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// The joint set-point and gains, shared by the controller force (reads) and the world (writes
// on each command). Kept outside the Simbody State: a command changes it between steps and
// the world then invalidates the Dynamics cache.
struct ControlState {
  std::vector<MobilizedBodyIndex> arm;
  std::vector<double> lower, upper, effort, kp, kd;
  std::vector<double> q_ref, qdot_des;
  double t_ref = 0;
  MobilizedBodyIndex finger;
  double finger_lower = 0, finger_upper = 0, finger_effort = 0, finger_speed = 0;
  double finger_kp = 0, finger_kd = 0;
  double finger_from = 0;    // finger set-point at t_ref [m]
  double finger_target = 0;  // where it moves at finger_speed [m]
  MobilizedBodyIndex carrier;  // body of the TCP
  MobilizedBodyIndex payload;  // grasped object, invalid when none
  Vec3 gravity{0, 0, -9.81};

  double q_des(std::size_t i, double t) const {
    return std::clamp(q_ref[i] + qdot_des[i] * (t - t_ref), lower[i], upper[i]);
  }
  double finger_des(double t) const {
    const double step = finger_speed * std::max(0.0, t - t_ref);
    return finger_from + std::clamp(finger_target - finger_from, -step, step);
  }
};

// PD + gravity compensation (arm and grasped payload), torque-limited; see World's comment.
class JointController : public Force::Custom::Implementation {
 public:
  JointController(const SimbodyMatterSubsystem& matter, const Force::Gravity& gravity,
                  std::shared_ptr<const ControlState> ctrl)
      : matter_(matter), gravity_(gravity), ctrl_(std::move(ctrl)) {}

  void calcForce(const State& s, Vector_<SpatialVec>&, Vector_<Vec3>&,
                 Vector& mobility_forces) const override {
    const ControlState& c = *ctrl_;
    const double t = s.getTime();
    Vector_<SpatialVec> F = gravity_.getBodyForces(s);
    if (c.payload.isValid()) {
      const MobilizedBody& obj = matter_.getMobilizedBody(c.payload);
      const MassProperties& mp = obj.getBodyMassProperties(s);
      const Vec3 com_G = obj.findStationLocationInGround(s, mp.getMassCenter());
      const MobilizedBody& carrier = matter_.getMobilizedBody(c.carrier);
      carrier.applyForceToBodyPoint(s, carrier.findStationAtGroundPoint(s, com_G),
                                    mp.getMass() * c.gravity, F);
    }
    Vector g;  // generalised gravity force (what gravity does to each mobility)
    matter_.multiplyBySystemJacobianTranspose(s, F, g);
    for (std::size_t i = 0; i < c.arm.size(); ++i) {
      const MobilizedBody& mb = matter_.getMobilizedBody(c.arm[i]);
      const double q = mb.getOneQ(s, 0), u = mb.getOneU(s, 0);
      const double qd = c.q_des(i, t);
      const bool at_limit = qd <= c.lower[i] || qd >= c.upper[i];
      const double ud = at_limit ? 0.0 : c.qdot_des[i];
      const int ui = mb.getFirstUIndex(s);
      double tau = c.kp[i] * (qd - q) + c.kd[i] * (ud - u) - g[ui];
      tau = std::clamp(tau, -c.effort[i], c.effort[i]);
      mb.applyOneMobilityForce(s, 0, tau, mobility_forces);
    }
    if (c.finger.isValid()) {
      const MobilizedBody& mb = matter_.getMobilizedBody(c.finger);
      const double q = mb.getOneQ(s, 0), u = mb.getOneU(s, 0);
      const double qd = std::clamp(c.finger_des(t), c.finger_lower, c.finger_upper);
      double f = c.finger_kp * (qd - q) - c.finger_kd * u - g[mb.getFirstUIndex(s)];
      f = std::clamp(f, -c.finger_effort, c.finger_effort);
      mb.applyOneMobilityForce(s, 0, f, mobility_forces);
    }
  }
  Real calcPotentialEnergy(const State&) const override { return 0; }

 private:
  const SimbodyMatterSubsystem& matter_;
  const Force::Gravity& gravity_;
  std::shared_ptr<const ControlState> ctrl_;
};

struct ObjectBody {
  MobilizedBodyIndex body;
  Constraint::Weld weld;  // pre-built, disabled by default
};

struct TagOnBody {
  MobilizedBodyIndex body;
  Transform B_X_T;
  TagConfig tag;
  cv::Mat texture;
  std::string key;
  double half_extent;
};

struct BodyDecoration {
  MobilizedBodyIndex body;
  DecorativeGeometry geometry;
};

// Turns Simbody decorations into renderer Visuals (notes/simbody.md §7).
class VisualCollector : public DecorativeGeometryImplementation {
 public:
  VisualCollector(const Transform& G_X_B, std::vector<Visual>& out) : G_X_B_(G_X_B), out_(out) {}

  void implementBrickGeometry(const DecorativeBrick& g) override {
    const Vec3 h = g.getHalfLengths();
    add(g, Visual::Kind::kBox, Transform(), h[0], h[1], h[2]);
  }
  void implementCylinderGeometry(const DecorativeCylinder& g) override {
    // Simbody's cylinder runs along y; the Visual cylinder along z.
    add(g, Visual::Kind::kCylinder, Transform(Rotation(-Pi / 2, XAxis)), g.getRadius(),
        g.getHalfHeight(), 0);
  }
  void implementSphereGeometry(const DecorativeSphere& g) override {
    add(g, Visual::Kind::kSphere, Transform(), g.getRadius(), 0, 0);
  }
  void implementMeshGeometry(const DecorativeMesh& g) override { add_mesh(g, g.getMesh(), ""); }
  void implementMeshFileGeometry(const DecorativeMeshFile& g) override {
    add_mesh(g, g.getMesh(), g.getMeshFile());
  }
  // Not used by the scene (lines, text, frames...): ignored.
  void implementPointGeometry(const DecorativePoint&) override {}
  void implementLineGeometry(const DecorativeLine&) override {}
  void implementCircleGeometry(const DecorativeCircle&) override {}
  void implementEllipsoidGeometry(const DecorativeEllipsoid&) override {}
  void implementFrameGeometry(const DecorativeFrame&) override {}
  void implementTextGeometry(const DecorativeText&) override {}
  void implementTorusGeometry(const DecorativeTorus&) override {}
  void implementArrowGeometry(const DecorativeArrow&) override {}
  void implementConeGeometry(const DecorativeCone&) override {}

 private:
  void add(const DecorativeGeometry& g, Visual::Kind kind, const Transform& D_X_V, double a,
           double b, double c) {
    Visual v;
    v.kind = kind;
    Vec3 s = g.getScaleFactors();
    for (int i = 0; i < 3; ++i) {
      if (s[i] <= 0) s[i] = 1;
    }
    v.w_M_v = to_visp(G_X_B_ * g.getTransform() * D_X_V);
    v.a = a * s[0];
    v.b = b * s[1];
    v.c = c * s[2];
    const Vec3 col = g.getColor();
    if (col[0] >= 0) v.color = {col[0], col[1], col[2]};
    v.opacity = g.getOpacity() < 0 ? 1.0 : g.getOpacity();
    out_.push_back(std::move(v));
  }
  void add_mesh(const DecorativeGeometry& g, const PolygonalMesh& mesh, const std::string& key) {
    auto tm = std::make_shared<TriangleMesh>();
    for (int i = 0; i < mesh.getNumVertices(); ++i) {
      const Vec3& p = mesh.getVertexPosition(i);
      tm->vertices.insert(tm->vertices.end(), {float(p[0]), float(p[1]), float(p[2])});
    }
    for (int f = 0; f < mesh.getNumFaces(); ++f) {
      const int n = mesh.getNumVerticesForFace(f);
      for (int k = 1; k + 1 < n; ++k) {  // fan triangulation
        tm->triangles.insert(tm->triangles.end(),
                             {unsigned(mesh.getFaceVertex(f, 0)), unsigned(mesh.getFaceVertex(f, k)),
                              unsigned(mesh.getFaceVertex(f, k + 1))});
      }
    }
    add(g, Visual::Kind::kMesh, Transform(), 1, 1, 1);  // add() applies the scale factors
    out_.back().mesh = std::move(tm);
    out_.back().mesh_key = key;
  }

  Transform G_X_B_;
  std::vector<Visual>& out_;
};

// Whether the object (pose T_X_O in the TCP frame) lies between the pads: its centre within
// max_center_offset of the TCP across the pads and max_depth_offset along the approach axis;
// along a pen's length it may be off by up to its half length less end_margin.
bool within_grasp(const ObjectConfig& o, const Transform& T_X_O, const GraspConfig& g) {
  const Vec3& p = T_X_O.p();
  if (std::abs(p[2]) > g.max_depth_offset) return false;
  Vec3 axis(0, 0, 0);
  double along_max = g.max_center_offset;
  if (o.shape == ObjectShape::kPen) {
    axis = Vec3(T_X_O.R().x());
    along_max = std::max(along_max, 0.5 * o.size[0] - g.end_margin);
  }
  const double along = dot(p, axis);
  const Vec3 across = p - along * axis;
  return std::abs(along) <= along_max && std::abs(across[0]) <= g.max_center_offset &&
         std::abs(across[1]) <= g.max_center_offset;
}

double width_across(const ObjectConfig& o, const Rotation& R_TO) {
  // Extent of the object along the pad normal (tcp x) at orientation R_TO.
  const Vec3 x_in_O = ~R_TO * Vec3(1, 0, 0);
  const auto along = [&](int axis) { return std::abs(x_in_O[axis]); };
  switch (o.shape) {
    case ObjectShape::kBox:
      return o.size[0] * along(0) + o.size[1] * along(1) + o.size[2] * along(2);
    case ObjectShape::kCylinder: {
      const double c = along(2);
      return o.size[2] * c + o.size[0] * std::sqrt(std::max(0.0, 1 - c * c));
    }
    case ObjectShape::kSphere:
      return o.size[0];
    case ObjectShape::kPen: {
      const double c = along(0);
      return o.size[0] * c + o.size[1] * std::sqrt(std::max(0.0, 1 - c * c));
    }
  }
  return 0;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

class SimArm;

struct World::Impl {
  explicit Impl(SimConfig cfg);

  SimConfig config;
  MultibodySystem system;
  SimbodyMatterSubsystem matter{system};
  GeneralForceSubsystem forces{system};
  ContactTrackerSubsystem tracker{system};
  CompliantContactSubsystem contact{system, tracker};
  Force::Gravity gravity;
  internal::UrdfModel model;
  internal::LinkFrame flange, tcp, camera;
  std::shared_ptr<ControlState> ctrl = std::make_shared<ControlState>();
  std::vector<ObjectBody> objects;
  std::vector<TagOnBody> tags;
  std::vector<BodyDecoration> decorations;
  std::vector<Visual> static_extras;  // table texture quad
  std::unique_ptr<RungeKuttaMersonIntegrator> integ;
  std::unique_ptr<SimArm> arm;
  JointLimits limits;
  double max_opening = 0.08;
  double gripper_cmd = 0.08;
  int grasped = -1;
  int slipped = -1;  // the object a slip let go: not grasped again before the gripper opens
  int overloads = 0;  // grasps the load broke (GraspConfig::limit_load)
  std::vector<char> asleep;
  std::vector<double> rest_since;
  double reach = 0;
  Vec3 shoulder_G{0};
  long long steps = 0;

  const State& state() const { return integ->getState(); }
  Transform G_X(const internal::LinkFrame& l) const {
    const State& s = state();
    system.realize(s, Stage::Position);
    return matter.getMobilizedBody(l.body).getBodyTransform(s) * l.B_X_L;
  }
  void set_command(const vpColVector& qdot, double opening);
  void update_grasp();
  void update_sleep();
  void enable_grasp(int i);
  bool grasp_overloaded() const;
  void release_grasp();
  void slip();
  void reset_setpoint_to_state(const State& s);
  void build_scene();
  void check_reach() const;
};

class SimArm : public ArmInterface {
 public:
  explicit SimArm(World::Impl& w) : w_(w) {}
  std::size_t dof() const override { return w_.ctrl->arm.size(); }
  vpColVector q() const override {
    vpColVector v(static_cast<unsigned>(dof()));
    for (std::size_t i = 0; i < dof(); ++i) {
      v[i] = w_.matter.getMobilizedBody(w_.ctrl->arm[i]).getOneQ(w_.state(), 0);
    }
    return v;
  }
  vpColVector qdot() const override {
    vpColVector v(static_cast<unsigned>(dof()));
    for (std::size_t i = 0; i < dof(); ++i) {
      v[i] = w_.matter.getMobilizedBody(w_.ctrl->arm[i]).getOneU(w_.state(), 0);
    }
    return v;
  }
  const JointLimits& limits() const override { return w_.limits; }
  vpHomogeneousMatrix b_M_e() const override {
    return to_visp(~to_simtk(w_.config.arm.w_M_b) * w_.G_X(w_.flange));
  }
  vpMatrix e_J_e() const override {
    const State& s = w_.state();
    w_.system.realize(s, Stage::Position);
    Matrix_<Vec3> JS;
    Matrix J;
    w_.matter.calcFrameJacobian(s, w_.flange.body, w_.flange.B_X_L.p(), J);
    const Rotation R_GE = w_.G_X(w_.flange).R();
    vpMatrix eJe(6, static_cast<unsigned>(dof()));
    for (std::size_t j = 0; j < dof(); ++j) {
      const int u = w_.matter.getMobilizedBody(w_.ctrl->arm[j]).getFirstUIndex(s);
      const Vec3 w(J(0, u), J(1, u), J(2, u)), v(J(3, u), J(4, u), J(5, u));
      const Vec3 v_e = ~R_GE * v, w_e = ~R_GE * w;
      for (int r = 0; r < 3; ++r) {
        eJe[r][j] = v_e[r];
        eJe[r + 3][j] = w_e[r];
      }
    }
    return eJe;
  }
  vpHomogeneousMatrix e_M_c() const override {
    return to_visp(~w_.G_X(w_.flange) * w_.G_X(w_.camera));
  }
  double gripper_opening() const override {
    return 2 * w_.matter.getMobilizedBody(w_.ctrl->finger).getOneQ(w_.state(), 0);
  }
  double gripper_max_opening() const override { return w_.max_opening; }
  bool holding() const override { return w_.grasped >= 0; }
  CommandStatus command(const vpColVector& qdot, double gripper) override {
    if (qdot.size() != dof() || !std::isfinite(gripper)) return CommandStatus::kRejected;
    for (unsigned i = 0; i < qdot.size(); ++i) {
      if (!std::isfinite(qdot[i])) return CommandStatus::kRejected;
    }
    bool clamped = false;
    vpColVector v = qdot;
    for (unsigned i = 0; i < v.size(); ++i) {
      const double m = w_.limits.qdot_max[i];
      if (std::abs(v[i]) > m) {
        v[i] = std::clamp(v[i], -m, m);
        clamped = true;
      }
    }
    double g = gripper;
    if (g < 0 || g > w_.max_opening) {
      g = std::clamp(g, 0.0, w_.max_opening);
      clamped = true;
    }
    w_.set_command(v, g);
    return clamped ? CommandStatus::kClamped : CommandStatus::kOk;
  }

 private:
  World::Impl& w_;
};

World::Impl::Impl(SimConfig cfg)
    : config(std::move(cfg)),
      gravity(forces, matter, -ZAxis, config.gravity) {
  config.validate();
  ctrl->gravity = Vec3(0, 0, -config.gravity);
  model = internal::load_urdf(config.arm.urdf_path, matter, to_simtk(config.arm.w_M_b));
  const auto link = [&](const std::string& field, const std::string& name) {
    const auto it = model.links.find(name);
    if (it == model.links.end()) {
      throw std::invalid_argument("SimConfig::arm." + field + " = " + name +
                                  ". Violated constraint: a link of the URDF '" +
                                  config.arm.urdf_path + "'");
    }
    return it->second;
  };
  flange = link("flange_link", config.arm.flange_link);
  tcp = link("tcp_link", config.arm.tcp_link);
  camera = link("camera_link", config.arm.camera_link);

  // Arm joints: the movable joints on the path from the root to the flange.
  std::vector<MobilizedBodyIndex> chain;
  for (MobilizedBodyIndex b = flange.body; b != GroundIndex;
       b = matter.getMobilizedBody(b).getParentMobilizedBody().getMobilizedBodyIndex()) {
    chain.push_back(b);
  }
  const internal::JointInfo* finger = nullptr;
  for (const internal::JointInfo& j : model.joints) {
    if (j.name == config.arm.gripper_joint) finger = &j;
    if (std::find(chain.begin(), chain.end(), j.body) == chain.end()) continue;
    ctrl->arm.push_back(j.body);
    ctrl->lower.push_back(j.lower);
    ctrl->upper.push_back(j.upper);
    ctrl->effort.push_back(j.effort > 0 ? j.effort : 1e3);
  }
  if (!finger || !finger->prismatic) {
    throw std::invalid_argument("SimConfig::arm.gripper_joint = " + config.arm.gripper_joint +
                                ". Violated constraint: a prismatic joint of the URDF '" +
                                config.arm.urdf_path + "'");
  }
  const std::size_t n = ctrl->arm.size();
  if (config.arm.kp.size() != n) {
    throw std::invalid_argument("SimConfig::arm.kp has " + std::to_string(config.arm.kp.size()) +
                                " gains. Violated constraint: one per arm joint (" +
                                std::to_string(n) + " in '" + config.arm.urdf_path + "')");
  }
  if (!config.arm.q_initial.empty() && config.arm.q_initial.size() != n) {
    throw std::invalid_argument("SimConfig::arm.q_initial has " +
                                std::to_string(config.arm.q_initial.size()) +
                                " values. Violated constraint: one per arm joint (" +
                                std::to_string(n) + ")");
  }
  ctrl->kp = config.arm.kp;
  ctrl->kd = config.arm.kd;
  limits.q_min.resize(unsigned(n));
  limits.q_max.resize(unsigned(n));
  limits.qdot_max.resize(unsigned(n));
  limits.torque_max.resize(unsigned(n));
  for (const internal::JointInfo& j : model.joints) {
    const auto it = std::find(ctrl->arm.begin(), ctrl->arm.end(), j.body);
    if (it == ctrl->arm.end()) continue;
    const unsigned i = unsigned(it - ctrl->arm.begin());
    limits.q_min[i] = j.lower;
    limits.q_max[i] = j.upper;
    limits.qdot_max[i] = j.velocity > 0 ? j.velocity : 1.0;
    limits.torque_max[i] = ctrl->effort[i];
    if (std::isfinite(j.lower) && std::isfinite(j.upper)) {
      Force::MobilityLinearStop(forces, matter.updMobilizedBody(j.body), MobilizerQIndex(0), 1e4,
                                0.5, j.lower, j.upper);
    }
  }
  ctrl->finger = finger->body;
  ctrl->finger_lower = finger->lower;
  ctrl->finger_upper = finger->upper;
  ctrl->finger_effort = finger->effort > 0 ? finger->effort : 20;
  ctrl->finger_speed = finger->velocity > 0 ? finger->velocity : 0.1;
  ctrl->finger_kp = config.arm.gripper_kp;
  ctrl->finger_kd = config.arm.gripper_kd;
  ctrl->carrier = tcp.body;
  max_opening = 2 * finger->upper;
  Force::MobilityLinearStop(forces, matter.updMobilizedBody(finger->body), MobilizerQIndex(0), 1e4, 1.0,
                            finger->lower, finger->upper);
  Force::Custom(forces, new JointController(matter, gravity, ctrl));

  build_scene();

  // Initial state: arm at q_initial at rest, gripper open as configured, objects at their poses.
  State s = system.realizeTopology();
  for (std::size_t i = 0; i < n; ++i) {
    const double q0 = config.arm.q_initial.empty() ? 0.0 : config.arm.q_initial[i];
    matter.getMobilizedBody(ctrl->arm[i]).setOneQ(s, 0, q0);
  }
  const double f0 = std::clamp(config.arm.initial_gripper_opening / 2, finger->lower, finger->upper);
  matter.getMobilizedBody(finger->body).setOneQ(s, 0, f0);
  for (std::size_t i = 0; i < objects.size(); ++i) {
    matter.getMobilizedBody(objects[i].body).setQToFitTransform(s, to_simtk(config.objects[i].w_M_o));
  }
  system.realize(s, Stage::Position);
  system.project(s, 1e-7);
  reset_setpoint_to_state(s);
  integ = std::make_unique<RungeKuttaMersonIntegrator>(system);
  integ->setAccuracy(config.integrator_accuracy);
  integ->setAllowInterpolation(false);
  // stepTo returns now and then, so that step() sees a stall
  integ->setInternalStepLimit(static_cast<int>(std::min<long>(500, config.max_steps_per_call)));
  integ->initialize(s);

  // Shoulder = origin of the second arm joint's frame at the initial state; reach = the
  // distance from it to the flange with the arm stretched (the joints after the shoulder at 0).
  {
    State t = integ->getState();
    for (std::size_t i = 1; i < n; ++i) matter.getMobilizedBody(ctrl->arm[i]).setOneQ(t, 0, 0);
    system.realize(t, Stage::Position);
    const MobilizedBody& sh = matter.getMobilizedBody(ctrl->arm[std::min<std::size_t>(1, n - 1)]);
    shoulder_G = sh.getBodyOriginLocation(t);
    const Vec3 fl = (matter.getMobilizedBody(flange.body).getBodyTransform(t) * flange.B_X_L).p();
    reach = (fl - shoulder_G).norm();
  }
  check_reach();
  asleep.assign(objects.size(), 0);
  rest_since.assign(objects.size(), 0.0);
  arm = std::make_unique<SimArm>(*this);
}

void World::Impl::check_reach() const {
  // A top-down grasp puts the flange above the object by the TCP offset: that point must be
  // within the arm's reach from the shoulder (with a 2 cm margin).
  const double tcp_len = (~flange.B_X_L * tcp.B_X_L).p().norm();
  const auto check = [&](const std::string& field, const vpHomogeneousMatrix& M, double top) {
    const Vec3 p(M[0][3], M[1][3], top + tcp_len);
    const double d = (p - shoulder_G).norm();
    if (d > reach - 0.02) {
      throw std::invalid_argument(
          "SimConfig::" + field + " = (" + num(M[0][3]) + ", " + num(M[1][3]) +
          "). Violated constraint: within the arm's reach: the flange above it would be " +
          num(d) + " m from the shoulder, reach " + num(reach) + " m - 0.02");
    }
  };
  for (std::size_t i = 0; i < config.objects.size(); ++i) {
    check("objects[" + std::to_string(i) + "].pose", config.objects[i].w_M_o,
          config.objects[i].w_M_o[2][3] + half_height(config.objects[i]));
  }
  for (std::size_t i = 0; i < config.bins.size(); ++i) {
    check("bins[" + std::to_string(i) + "].pose", config.bins[i].w_M_k,
          config.bins[i].wall_height + 0.03);
  }
}

void World::Impl::build_scene() {
  Body& ground = matter.Ground().updBody();
  const TableConfig& tc = config.table;
  // Table: a compliant half space below z = 0 (the top), drawn as a slab.
  const ContactMaterial table_material(config.contact_stiffness, config.contact_dissipation, 0.6,
                                       0.6, 0.0);
  ground.addContactSurface(Transform(Rotation(Pi / 2, YAxis), Vec3(0)),
                           ContactSurface(ContactGeometry::HalfSpace(), table_material));
  contact.setTransitionVelocity(config.transition_velocity);
  ground.addDecoration(
      Transform(Vec3(tc.center[0], tc.center[1], -tc.thickness / 2)),
      DecorativeBrick(Vec3(tc.size[0] / 2, tc.size[1] / 2, tc.thickness / 2))
          .setColor(Vec3(tc.color[0], tc.color[1], tc.color[2])));
  if (!tc.texture.empty()) {
    Visual q;
    q.kind = Visual::Kind::kQuad;
    q.w_M_v = vpHomogeneousMatrix(tc.center[0], tc.center[1], 0.0002, 0, 0, 0);
    q.a = tc.size[0] / 2;
    q.b = tc.size[1] / 2;
    q.texture = tc.texture;
    // Keyed by content: a pointer key named a freed texture's successor at the same address,
    // and the renderer's cache then drew the previous episode's table (episodes depended on
    // what ran before them in the process).
    q.texture_key = "table-texture-" + content_key(tc.texture);
    static_extras.push_back(q);
  }
  const auto add_tag = [&](MobilizedBodyIndex body, const Transform& B_X_T, const TagConfig& tag) {
    TagOnBody t;
    t.body = body;
    t.B_X_T = B_X_T;
    t.tag = tag;
    t.texture = tag_image(tag);
    t.key = tag.family + ":" + std::to_string(tag.id);
    t.half_extent = 0.5 * tag.size * tag_image_scale(tag.family);
    tags.push_back(std::move(t));
  };
  add_tag(GroundIndex, to_simtk(tc.w_M_r) * Transform(Vec3(0, 0, kReferenceTagLift)), tc.reference_tag);

  for (const ObjectConfig& o : config.objects) {
    const double hh = half_height(o);
    MassProperties mp;
    ContactGeometry geom = ContactGeometry::Sphere(0.5 * o.size[0]);
    DecorativeGeometry deco;
    const Vec3 col(o.color[0], o.color[1], o.color[2]);
    switch (o.shape) {
      case ObjectShape::kBox: {
        const Vec3 h(o.size[0] / 2, o.size[1] / 2, o.size[2] / 2);
        mp = MassProperties(o.mass, Vec3(0), UnitInertia::brick(h));
        geom = ContactGeometry::Brick(h);
        deco = DecorativeBrick(h);
        break;
      }
      case ObjectShape::kCylinder: {
        const double r = o.size[0] / 2;
        mp = MassProperties(o.mass, Vec3(0), UnitInertia::cylinderAlongZ(r, hh));
        // Contact: the bounding brick (Simbody 3.7 has no cylinder-half-space tracker); it
        // only touches the table with its flat bottom.
        geom = ContactGeometry::Brick(Vec3(r, r, hh));
        deco = DecorativeCylinder(r, hh);
        deco.setTransform(Rotation(Pi / 2, XAxis));
        break;
      }
      case ObjectShape::kSphere: {
        const double r = o.size[0] / 2;
        mp = MassProperties(o.mass, Vec3(0), UnitInertia::sphere(r));
        geom = ContactGeometry::Sphere(r);
        deco = DecorativeSphere(r);
        break;
      }
      case ObjectShape::kPen: {
        const double hl = o.size[0] / 2, r = o.size[1] / 2;
        mp = MassProperties(o.mass, Vec3(0), UnitInertia::cylinderAlongX(r, hl));
        geom = ContactGeometry::Brick(Vec3(hl, r, r));
        deco = DecorativeCylinder(r, hl);
        deco.setTransform(Rotation(-Pi / 2, ZAxis));
        break;
      }
    }
    Body::Rigid body(mp);
    const ContactMaterial mat(config.contact_stiffness, config.contact_dissipation, o.friction,
                              o.friction, 0.0);
    body.addContactSurface(Transform(), ContactSurface(geom, mat));
    body.addDecoration(Transform(), deco.setColor(col));  // deco carries its own transform
    MobilizedBody::Free free(matter.Ground(), Transform(), body, Transform());
    Constraint::Weld weld(matter.updMobilizedBody(tcp.body), tcp.B_X_L, free, Transform());
    weld.setDisabledByDefault(true);
    objects.push_back({free.getMobilizedBodyIndex(), weld});
    if (!o.distractor) add_tag(free.getMobilizedBodyIndex(), to_simtk(object_M_tag(o)), o.tag);
  }

  for (const BinConfig& b : config.bins) {
    const Transform G_X_K = to_simtk(b.w_M_k);
    const Vec3 col(b.color[0], b.color[1], b.color[2]);
    const double hx = b.inner_size[0] / 2, hy = b.inner_size[1] / 2, t = b.wall_thickness / 2,
                 hz = b.wall_height / 2;
    // Walls (drawn; objects rest on the table inside them), and a floor plate.
    ground.addDecoration(G_X_K * Transform(Vec3(hx + t, 0, hz)),
                         DecorativeBrick(Vec3(t, hy + 2 * t, hz)).setColor(col));
    ground.addDecoration(G_X_K * Transform(Vec3(-hx - t, 0, hz)),
                         DecorativeBrick(Vec3(t, hy + 2 * t, hz)).setColor(col));
    ground.addDecoration(G_X_K * Transform(Vec3(0, hy + t, hz)),
                         DecorativeBrick(Vec3(hx, t, hz)).setColor(col));
    ground.addDecoration(G_X_K * Transform(Vec3(0, -hy - t, hz)),
                         DecorativeBrick(Vec3(hx, t, hz)).setColor(col));
    ground.addDecoration(G_X_K * Transform(Vec3(0, 0, 0.0002)),
                         DecorativeBrick(Vec3(hx, hy, 0.0002)).setColor(col * 0.8));
    add_tag(GroundIndex, G_X_K * to_simtk(bin_M_tag(b)), b.tag);
  }

  for (MobilizedBodyIndex i(0); i < matter.getNumBodies(); ++i) {
    const Body& body = matter.getMobilizedBody(i).getBody();
    for (int k = 0; k < body.getNumDecorations(); ++k) {
      decorations.push_back({i, body.getDecoration(k)});
    }
  }
}

void World::Impl::reset_setpoint_to_state(const State& s) {
  ctrl->t_ref = s.getTime();
  ctrl->q_ref.assign(ctrl->arm.size(), 0);
  ctrl->qdot_des.assign(ctrl->arm.size(), 0);
  for (std::size_t i = 0; i < ctrl->arm.size(); ++i) {
    ctrl->q_ref[i] = matter.getMobilizedBody(ctrl->arm[i]).getOneQ(s, 0);
  }
  ctrl->finger_from = ctrl->finger_target = matter.getMobilizedBody(ctrl->finger).getOneQ(s, 0);
  gripper_cmd = 2 * ctrl->finger_target;
  if (integ) integ->updAdvancedState().invalidateAllCacheAtOrAbove(Stage::Dynamics);
}

void World::Impl::set_command(const vpColVector& qdot, double opening) {
  const double t = integ->getTime();
  for (std::size_t i = 0; i < ctrl->arm.size(); ++i) {
    ctrl->q_ref[i] = ctrl->q_des(i, t);
    ctrl->qdot_des[i] = qdot[unsigned(i)];
  }
  ctrl->finger_from = ctrl->finger_des(t);
  ctrl->t_ref = t;
  gripper_cmd = opening;
  double target = opening / 2;
  if (grasped >= 0) {
    // Pads rest on the held object instead of closing through it.
    const Rotation R_TO = (~G_X(tcp) * matter.getMobilizedBody(objects[grasped].body)
                                           .getBodyTransform(state())).R();
    target = std::max(target, 0.5 * width_across(config.objects[grasped], R_TO));
  }
  ctrl->finger_target = target;
  integ->updAdvancedState().invalidateAllCacheAtOrAbove(Stage::Dynamics);
}

void World::Impl::update_sleep() {
  if (!config.sleep_resting_objects) return;
  const State& s = state();
  system.realize(s, Stage::Velocity);
  const Vec3 p_tcp = G_X(tcp).p();
  const double t = s.getTime();
  // Decide on the realized state first: locking lowers its stage.
  std::vector<int> change(objects.size(), 0);  // +1 lock, -1 unlock
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const MobilizedBody& mb = matter.getMobilizedBody(objects[i].body);
    const bool near = (config.sleep_wake_distance > 0 &&
                       (mb.getBodyOriginLocation(s) - p_tcp).norm() < config.sleep_wake_distance) ||
                      int(i) == grasped;
    if (asleep[i]) {
      if (near) change[i] = -1;
      continue;
    }
    const bool resting = mb.getBodyOriginVelocity(s).norm() < config.sleep_speed &&
                         mb.getBodyAngularVelocity(s).norm() < 10 * config.sleep_speed;
    if (!resting || near) {
      rest_since[i] = t;
    } else if (t - rest_since[i] >= config.sleep_delay) {
      change[i] = 1;
    }
  }
  bool changed = false;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (!change[i]) continue;
    const MobilizedBody& mb = matter.getMobilizedBody(objects[i].body);
    if (change[i] > 0) {
      mb.lock(integ->updAdvancedState(), Motion::Position);
      asleep[i] = 1;
    } else {
      mb.unlock(integ->updAdvancedState());
      asleep[i] = 0;
      rest_since[i] = t;
    }
    changed = true;
  }
  if (changed) integ->reinitialize(Stage::Instance, false);
}

void World::Impl::update_grasp() {
  const State& s = state();
  system.realize(s, Stage::Position);
  const Transform G_X_T = G_X(tcp);
  const double opening = 2 * matter.getMobilizedBody(ctrl->finger).getOneQ(s, 0);
  if (grasped >= 0) {
    const Rotation R_TO =
        (~G_X_T * matter.getMobilizedBody(objects[grasped].body).getBodyTransform(s)).R();
    const double w = width_across(config.objects[grasped], R_TO);
    if (gripper_cmd > w + config.grasp.release_margin) release_grasp();
    return;
  }
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const Transform T_X_O = ~G_X_T * matter.getMobilizedBody(objects[i].body).getBodyTransform(s);
    const double w = width_across(config.objects[i], T_X_O.R());
    if (int(i) == slipped) {
      if (gripper_cmd <= w + config.grasp.release_margin) continue;
      slipped = -1;  // opened: it may be grasped again
    }
    if (gripper_cmd < w && within_grasp(config.objects[i], T_X_O, config.grasp) &&
        opening <= w + config.grasp.close_tolerance) {
      enable_grasp(int(i));
      return;
    }
  }
}

void World::Impl::enable_grasp(int i) {
  // Re-anchor the pre-built weld at the relative pose of this instant (topology-only frames),
  // rebuild, carry the state over, enable: no snap (notes/simbody.md §5, strategy C).
  const State old = integ->getState();
  system.realize(old, Stage::Position);
  const Transform B_X_O = ~matter.getMobilizedBody(tcp.body).getBodyTransform(old) *
                          matter.getMobilizedBody(objects[i].body).getBodyTransform(old);
  Constraint::Weld& weld = objects[i].weld;
  weld.setDefaultFrameOnBody1(B_X_O);
  weld.setDefaultFrameOnBody2(Transform());
  State s = system.realizeTopology();
  s.setTime(old.getTime());
  s.updQ() = old.getQ();
  s.updU() = old.getU();
  asleep[i] = 0;
  for (std::size_t k = 0; k < objects.size(); ++k) {
    if (asleep[k]) matter.getMobilizedBody(objects[k].body).lock(s, Motion::Position);
  }
  objects[i].weld.enable(s);
  system.realize(s, Stage::Position);
  system.project(s, 1e-7);
  integ->initialize(s);
  grasped = i;
  ctrl->payload = objects[i].body;
  set_command(vpColVector(ctrl->qdot_des), gripper_cmd);
}

// The load on the pads: the weld's force on the object, and its torque about the TCP, against
// what friction at the pads holds (GraspConfig::limit_load).
bool World::Impl::grasp_overloaded() const {
  const State& s = state();
  system.realize(s, Stage::Acceleration);
  const MobilizedBody& obj = matter.getMobilizedBody(objects[grasped].body);
  const SpatialVec F = objects[grasped].weld.getConstrainedBodyForcesAsVector(s)[1];  // at its origin
  const Vec3 tcp_to_origin = obj.getBodyOriginLocation(s) - G_X(tcp).p();
  const Vec3 torque_at_tcp = F[0] + tcp_to_origin % F[1];
  const double max_force = 2 * config.objects[grasped].friction * ctrl->finger_effort;
  return F[1].norm() > max_force || torque_at_tcp.norm() > max_force * config.grasp.pad_radius;
}

void World::Impl::slip() {
  slipped = grasped;
  release_grasp();
}

void World::Impl::release_grasp() {
  State& s = integ->updAdvancedState();
  objects[grasped].weld.disable(s);
  integ->reinitialize(Stage::Instance, false);
  ctrl->payload = MobilizedBodyIndex();
  grasped = -1;
  set_command(vpColVector(ctrl->qdot_des), gripper_cmd);
}

// ---------------------------------------------------------------------------------------------

void World::slip_grasp() {
  if (impl_->grasped >= 0) impl_->slip();
}

int World::grasps_overloaded() const { return impl_->overloads; }

World::World(SimConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {}
World::~World() = default;

const SimConfig& World::config() const { return impl_->config; }
ArmInterface& World::arm() { return *impl_->arm; }
const ArmInterface& World::arm() const { return *impl_->arm; }
double World::time() const { return impl_->integ->getTime(); }
double World::reach() const { return impl_->reach; }
long long World::integrator_steps() const { return impl_->integ->getNumStepsTaken(); }

void World::step(double dt) {
  if (!(dt > 0) || !std::isfinite(dt)) {
    throw std::invalid_argument("World::step: dt = " + num(dt) + ". Violated constraint: dt > 0");
  }
  Impl& w = *impl_;
  const double t_end = w.integ->getTime() + dt;
  const long long steps0 = w.integ->getNumStepsTaken();
  try {
    int guard = 0;
    while (w.integ->getTime() < t_end - 1e-12) {
      const double t_next = std::min(t_end, w.integ->getTime() + w.config.event_period);
      while (w.integ->getTime() < t_next - 1e-12) {
        if (w.integ->getNumStepsTaken() - steps0 >= w.config.max_steps_per_call) {
          throw SimulationStalled("World::step: " + std::to_string(w.config.max_steps_per_call) +
                                  " integrator steps from t = " + num(t_end - dt) + " s reached only t = " +
                                  num(w.integ->getTime()) + " s of " + num(t_end) +
                                  " s (SimConfig::max_steps_per_call): the simulation stalled");
        }
        const Integrator::SuccessfulStepStatus st = w.integ->stepTo(t_next);
        if (st == Integrator::EndOfSimulation) {
          throw std::runtime_error("integrator ended the simulation: " +
                                   Integrator::getTerminationReasonString(
                                       w.integ->getTerminationReason()));
        }
        if (++guard > 10000000) throw std::runtime_error("integrator made no progress");
        // Checked each time stepTo returns (a tick, or its internal step limit): a held
        // object pressed into the table is let go before its stiffness stalls the step.
        if (w.grasped >= 0 && w.config.grasp.limit_load && w.grasp_overloaded()) {
          w.slip();
          ++w.overloads;
        }
      }
      w.update_grasp();
      w.update_sleep();
    }
  } catch (const SimulationStalled&) {
    throw;
  } catch (const std::exception& e) {
    throw std::runtime_error("World::step at t = " + num(w.integ->getTime()) + ": " + e.what());
  }
}

void World::set_arm_configuration(const vpColVector& q) {
  Impl& w = *impl_;
  if (q.size() != w.ctrl->arm.size()) {
    throw std::invalid_argument("World::set_arm_configuration: q has " + std::to_string(q.size()) +
                                " values. Violated constraint: one per arm joint (" +
                                std::to_string(w.ctrl->arm.size()) + ")");
  }
  State s = w.integ->getState();
  for (std::size_t i = 0; i < w.ctrl->arm.size(); ++i) {
    const MobilizedBody& mb = w.matter.getMobilizedBody(w.ctrl->arm[i]);
    mb.setOneQ(s, 0, q[unsigned(i)]);
    mb.setOneU(s, 0, 0);
  }
  w.system.realize(s, Stage::Position);
  w.system.project(s, 1e-7);
  const double opening = w.gripper_cmd;
  w.reset_setpoint_to_state(s);
  w.integ->initialize(s);
  w.ctrl->finger_target = opening / 2;
  w.gripper_cmd = opening;
}

vpHomogeneousMatrix World::w_M_b() const { return impl_->config.arm.w_M_b; }
vpHomogeneousMatrix World::w_M_e() const { return to_visp(impl_->G_X(impl_->flange)); }
vpHomogeneousMatrix World::w_M_c() const { return to_visp(impl_->G_X(impl_->camera)); }
vpHomogeneousMatrix World::w_M_tcp() const { return to_visp(impl_->G_X(impl_->tcp)); }

std::size_t World::object_count() const { return impl_->objects.size(); }

vpHomogeneousMatrix World::w_M_o(std::size_t i) const {
  const State& s = impl_->state();
  impl_->system.realize(s, Stage::Position);
  return to_visp(impl_->matter.getMobilizedBody(impl_->objects.at(i).body).getBodyTransform(s));
}

double World::object_speed(std::size_t i) const {
  const State& s = impl_->state();
  impl_->system.realize(s, Stage::Velocity);
  return impl_->matter.getMobilizedBody(impl_->objects.at(i).body).getBodyOriginVelocity(s).norm();
}

double World::object_angular_speed(std::size_t i) const {
  const State& s = impl_->state();
  impl_->system.realize(s, Stage::Velocity);
  return impl_->matter.getMobilizedBody(impl_->objects.at(i).body).getBodyAngularVelocity(s).norm();
}

int World::grasped_object() const { return impl_->grasped; }

bool World::object_asleep(std::size_t i) const { return impl_->asleep.at(i) != 0; }

double World::object_width_across_pads(std::size_t i) const {
  const Rotation R_TO = (~impl_->G_X(impl_->tcp) *
                         to_simtk(w_M_o(i))).R();
  return width_across(impl_->config.objects.at(i), R_TO);
}

std::vector<TagPlacement> World::tags() const {
  const State& s = impl_->state();
  impl_->system.realize(s, Stage::Position);
  std::vector<TagPlacement> out;
  for (const TagOnBody& t : impl_->tags) {
    out.push_back({t.tag, to_visp(impl_->matter.getMobilizedBody(t.body).getBodyTransform(s) *
                                  t.B_X_T)});
  }
  return out;
}

std::vector<Visual> World::visuals() const {
  const Impl& w = *impl_;
  const State& s = w.state();
  w.system.realize(s, Stage::Position);
  std::vector<Visual> out;
  out.reserve(w.decorations.size() + w.tags.size() + w.static_extras.size());
  for (const BodyDecoration& d : w.decorations) {
    Transform G_X_B = w.matter.getMobilizedBody(d.body).getBodyTransform(s);
    for (const internal::MimicFollower& f : w.model.followers) {  // drawn where its driver puts it
      if (f.body == d.body) G_X_B = G_X_B * f.motion(w.matter.getMobilizedBody(f.driver).getOneQ(s, 0));
    }
    VisualCollector collector(G_X_B, out);
    d.geometry.implementGeometry(collector);
  }
  out.insert(out.end(), w.static_extras.begin(), w.static_extras.end());
  for (const TagOnBody& t : w.tags) {
    Visual v;
    v.kind = Visual::Kind::kQuad;
    v.w_M_v = to_visp(w.matter.getMobilizedBody(t.body).getBodyTransform(s) * t.B_X_T);
    v.a = v.b = t.half_extent;
    v.color = {1, 1, 1};
    v.texture = t.texture;
    v.texture_key = t.key;
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace vbc::sim
