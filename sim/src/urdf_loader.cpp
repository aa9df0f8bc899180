#include "urdf_loader.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <urdf_parser/urdf_parser.h>

namespace vbc::sim::internal {

using namespace SimTK;

namespace {

std::string fmt(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

Transform pose_to_transform(const urdf::Pose& p) {
  return to_transform(p.position.x, p.position.y, p.position.z, p.rotation.x, p.rotation.y,
                      p.rotation.z, p.rotation.w);
}

// Accumulates a link's mass properties (about the body origin, in B) into a lumped body.
struct Lump {
  double mass = 0;
  Vec3 mass_moment{0};  // sum m_i p_i
  Inertia inertia_about_origin{0};
};

class Builder {
 public:
  Builder(std::string path, const urdf::ModelInterface& model, SimbodyMatterSubsystem& matter)
      : path_(std::move(path)), model_(model), matter_(matter) {}

  UrdfModel build(const Transform& G_X_root) {
    UrdfModel out;
    out.robot_name = model_.getName();
    const urdf::LinkConstSharedPtr root = model_.getRoot();
    if (!root) fail("the robot has no root link");
    // The root is welded to Ground: its inertia does not matter, its frame is G_X_root.
    add_link(*root, MobilizedBodyIndex(0), G_X_root, out);
    // Followers find their driver once every joint exists.
    for (MimicFollower& f : out.followers) {
      const std::string& driver = mimic_driver_.at(f.joint);
      const auto it = std::find_if(out.joints.begin(), out.joints.end(),
                                   [&](const JointInfo& d) { return d.name == driver; });
      if (it == out.joints.end()) {
        fail("joint '" + f.joint + "' mimics '" + driver + "', which is not a movable joint");
      }
      f.driver = it->body;
    }
    out.total_mass = total_mass_;
    return out;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::invalid_argument("URDF '" + path_ + "': " + what);
  }

  // Mass properties of a link about its own frame L, expressed in L.
  MassProperties link_mass_properties(const urdf::Link& link) const {
    if (!link.inertial) return MassProperties(0, Vec3(0), Inertia(0));
    const urdf::Inertial& in = *link.inertial;
    if (!(in.mass >= 0) || !std::isfinite(in.mass)) {
      fail("link '" + link.name + "' mass = " + fmt(in.mass) + ". Violated constraint: mass >= 0");
    }
    const Mat33 Ic(in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz);
    // A physical inertia has non-negative moments obeying the triangle inequality and
    // products bounded by the moments; Simbody asserts this, we report it with the values.
    const bool ok = Inertia::isValidInertiaMatrix(
        SymMat33(Ic(0, 0), Ic(1, 0), Ic(1, 1), Ic(2, 0), Ic(2, 1), Ic(2, 2)));
    if (!ok) {
      fail("link '" + link.name + "' inertia (ixx, iyy, izz, ixy, ixz, iyz) = (" + fmt(in.ixx) +
           ", " + fmt(in.iyy) + ", " + fmt(in.izz) + ", " + fmt(in.ixy) + ", " + fmt(in.ixz) +
           ", " + fmt(in.iyz) +
           "). Violated constraint: moments >= 0, ixx + iyy >= izz (and permutations), "
           "|2 ixy| <= izz (and permutations)");
    }
    const Transform L_X_I = pose_to_transform(in.origin);
    // Central inertia given in frame I; re-express in L and shift to L's origin.
    const Inertia I_c = Inertia(Ic(0, 0), Ic(1, 1), Ic(2, 2), Ic(0, 1), Ic(0, 2), Ic(1, 2));
    const Inertia I_o = I_c.reexpress(~L_X_I.R()).shiftFromMassCenter(-L_X_I.p(), in.mass);
    return MassProperties(in.mass, L_X_I.p(), I_o);
  }

  // Adds a link's visuals to `body` at B_X_L.
  void add_visuals(const urdf::Link& link, MobilizedBodyIndex body, const Transform& B_X_L) {
    std::vector<urdf::VisualSharedPtr> visuals = link.visual_array;
    if (visuals.empty() && link.visual) visuals.push_back(link.visual);
    for (const auto& v : visuals) {
      if (!v || !v->geometry) continue;
      const Transform B_X_V = B_X_L * pose_to_transform(v->origin);
      Vec3 rgb(0.6, 0.6, 0.6);
      double alpha = 1;
      if (v->material) {
        rgb = Vec3(v->material->color.r, v->material->color.g, v->material->color.b);
        alpha = v->material->color.a;
      }
      MobilizedBody& mb = matter_.updMobilizedBody(body);
      check_visual_size(*v->geometry, link.name);  // Simbody asserts on a shape of no size
      switch (v->geometry->type) {
        case urdf::Geometry::BOX: {
          const auto& g = static_cast<const urdf::Box&>(*v->geometry);
          mb.addBodyDecoration(B_X_V, DecorativeBrick(Vec3(g.dim.x, g.dim.y, g.dim.z) / 2)
                                          .setColor(rgb)
                                          .setOpacity(alpha));
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& g = static_cast<const urdf::Cylinder&>(*v->geometry);
          // DecorativeCylinder runs along y, a URDF cylinder along z.
          mb.addBodyDecoration(B_X_V * Transform(Rotation(Pi / 2, XAxis)),
                               DecorativeCylinder(g.radius, g.length / 2)
                                   .setColor(rgb)
                                   .setOpacity(alpha));
          break;
        }
        case urdf::Geometry::SPHERE: {
          const auto& g = static_cast<const urdf::Sphere&>(*v->geometry);
          mb.addBodyDecoration(B_X_V,
                               DecorativeSphere(g.radius).setColor(rgb).setOpacity(alpha));
          break;
        }
        case urdf::Geometry::MESH: {
          const auto& g = static_cast<const urdf::Mesh&>(*v->geometry);
          const std::string file = resolve_mesh(g.filename, link.name);
          mb.addBodyDecoration(B_X_V, DecorativeMeshFile(file)
                                          .setScaleFactors(Vec3(g.scale.x, g.scale.y, g.scale.z))
                                          .setColor(rgb)
                                          .setOpacity(alpha));
          break;
        }
      }
    }
  }

  // A visual's box sides, cylinder radius and length, sphere radius and mesh scales must be
  // positive and finite.
  void check_visual_size(const urdf::Geometry& geometry, const std::string& link) const {
    auto positive = [&](double v, const char* what) {
      if (!(v > 0 && std::isfinite(v))) {
        fail("link '" + link + "': visual " + what + " = " + std::to_string(v) + ", must be > 0");
      }
    };
    switch (geometry.type) {
      case urdf::Geometry::BOX: {
        const auto& g = static_cast<const urdf::Box&>(geometry);
        positive(g.dim.x, "box size x");
        positive(g.dim.y, "box size y");
        positive(g.dim.z, "box size z");
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& g = static_cast<const urdf::Cylinder&>(geometry);
        positive(g.radius, "cylinder radius");
        positive(g.length, "cylinder length");
        break;
      }
      case urdf::Geometry::SPHERE:
        positive(static_cast<const urdf::Sphere&>(geometry).radius, "sphere radius");
        break;
      case urdf::Geometry::MESH: {
        const auto& g = static_cast<const urdf::Mesh&>(geometry);
        positive(g.scale.x, "mesh scale x");
        positive(g.scale.y, "mesh scale y");
        positive(g.scale.z, "mesh scale z");
        break;
      }
    }
  }

  // package://pkg/rest and relative paths resolve against the URDF's folder (we ship no ROS
  // package index: "package://pkg/" is taken as the URDF folder's parent named pkg, else the
  // URDF folder itself).
  std::string resolve_mesh(const std::string& name, const std::string& link) const {
    namespace fs = std::filesystem;
    const fs::path base = fs::path(path_).parent_path();
    fs::path p;
    const std::string pkg = "package://", file = "file://";
    if (name.rfind(pkg, 0) == 0) {
      const std::string rest = name.substr(pkg.size());
      const auto slash = rest.find('/');
      const std::string tail = slash == std::string::npos ? rest : rest.substr(slash + 1);
      p = base / tail;
      if (!fs::exists(p)) p = base.parent_path() / tail;
    } else if (name.rfind(file, 0) == 0) {
      p = name.substr(file.size());
    } else {
      p = fs::path(name).is_absolute() ? fs::path(name) : base / name;
    }
    if (!fs::exists(p)) {
      fail("link '" + link + "' mesh = " + name + ". Violated constraint: the file exists");
    }
    return p.string();
  }

  // Adds `link` as (part of) body `body` with frame B_X_L (mass properties were lumped into
  // the body when it was created, see collect_lump).
  void add_link(const urdf::Link& link, MobilizedBodyIndex body, const Transform& B_X_L,
                UrdfModel& out) {
    out.links[link.name] = LinkFrame{body, B_X_L};
    add_visuals(link, body, B_X_L);
    total_mass_ += link_mass_properties(link).getMass();
    for (const auto& j : link.child_joints) add_joint(*j, body, B_X_L, out);
  }

  void add_joint(const urdf::Joint& j, MobilizedBodyIndex parent, const Transform& P_X_L,
                 UrdfModel& out) {
    const urdf::LinkConstSharedPtr child = model_.getLink(j.child_link_name);
    if (!child) fail("joint '" + j.name + "' child link = " + j.child_link_name +
                     ". Violated constraint: the link exists");
    const Transform P_X_J = P_X_L * pose_to_transform(j.parent_to_joint_origin_transform);
    if (j.type == urdf::Joint::FIXED) {
      add_link(*child, parent, P_X_J, out);
      return;
    }
    if (j.type != urdf::Joint::REVOLUTE && j.type != urdf::Joint::CONTINUOUS &&
        j.type != urdf::Joint::PRISMATIC) {
      fail("joint '" + j.name +
           "' type is floating or planar. Violated constraint: revolute, continuous, prismatic "
           "or fixed");
    }
    const Vec3 axis(j.axis.x, j.axis.y, j.axis.z);
    if (!(axis.norm() > 1e-9)) {
      fail("joint '" + j.name + "' axis = (0, 0, 0). Violated constraint: non-zero axis");
    }
    JointInfo info;
    info.name = j.name;
    info.prismatic = j.type == urdf::Joint::PRISMATIC;
    info.continuous = j.type == urdf::Joint::CONTINUOUS;
    if (j.limits) {
      info.lower = j.limits->lower;
      info.upper = j.limits->upper;
      info.velocity = j.limits->velocity;
      info.effort = j.limits->effort;
    }
    if (info.continuous) {
      info.lower = -Infinity;
      info.upper = Infinity;
    }
    if (!info.continuous && !(info.lower <= info.upper)) {
      fail("joint '" + j.name + "' limit lower = " + fmt(info.lower) +
           ". Violated constraint: lower <= upper = " + fmt(info.upper));
    }
    // Pin rotates about z of F and M, Slider translates along x: align that axis with the
    // URDF axis on both sides, so P_X_B(q) = P_X_J * motion(axis, q) (notes/simbody.md §2).
    const Rotation J_R_M(UnitVec3(axis),
                         info.prismatic ? CoordinateAxis(XAxis) : CoordinateAxis(ZAxis));
    const Transform P_X_F(P_X_J.R() * J_R_M, P_X_J.p());
    const Transform B_X_M(J_R_M, Vec3(0));

    // First collect the whole lumped body (the child and its fixed descendants) so the body
    // gets its final mass properties at construction.
    Lump lump;
    collect_lump(*child, Transform(), lump);
    MassProperties mp(0, Vec3(0), Inertia(0));
    if (lump.mass > 0) {
      const Vec3 com = lump.mass_moment / lump.mass;
      mp = MassProperties(lump.mass, com, lump.inertia_about_origin);
    }
    // A massless terminal body on a Pin/Slider gives NaN accelerations (notes §2).
    if (lump.mass < 1e-6) mp = MassProperties(1e-3, Vec3(0), Inertia(1e-6));
    const Body::Rigid body(mp);
    MobilizedBodyIndex ix;
    if (j.mimic) {
      ix = MobilizedBody::Weld(matter_.updMobilizedBody(parent), P_X_F, body, B_X_M).getMobilizedBodyIndex();
      MimicFollower f;
      f.joint = j.name;
      f.body = ix;
      f.prismatic = info.prismatic;
      f.axis = UnitVec3(axis);
      f.multiplier = j.mimic->multiplier;
      f.offset = j.mimic->offset;
      mimic_driver_[j.name] = j.mimic->joint_name;
      out.followers.push_back(f);
      add_link(*child, ix, Transform(), out);
      return;
    }
    if (info.prismatic) {
      ix = MobilizedBody::Slider(matter_.updMobilizedBody(parent), P_X_F, body, B_X_M)
               .getMobilizedBodyIndex();
    } else {
      ix = MobilizedBody::Pin(matter_.updMobilizedBody(parent), P_X_F, body, B_X_M)
               .getMobilizedBodyIndex();
    }
    info.body = ix;
    out.joints.push_back(info);
    add_link(*child, ix, Transform(), out);
  }

  // Mass properties of `link` and its fixed-joint descendants, in the frame of `link`'s body.
  void collect_lump(const urdf::Link& link, const Transform& B_X_L, Lump& lump) const {
    const MassProperties in_B = link_mass_properties(link).calcTransformedMassProps(~B_X_L);
    lump.mass += in_B.getMass();
    lump.mass_moment += in_B.getMass() * in_B.getMassCenter();
    lump.inertia_about_origin += in_B.calcInertia();
    for (const auto& j : link.child_joints) {
      if (j->type != urdf::Joint::FIXED) continue;
      const urdf::LinkConstSharedPtr child = model_.getLink(j->child_link_name);
      if (!child) continue;
      collect_lump(*child, B_X_L * pose_to_transform(j->parent_to_joint_origin_transform), lump);
    }
  }

  std::string path_;
  const urdf::ModelInterface& model_;
  SimbodyMatterSubsystem& matter_;
  double total_mass_ = 0;
  std::map<std::string, std::string> mimic_driver_;  // mimic joint -> the joint it mimics
};

}  // namespace

Transform to_transform(double x, double y, double z, double qx, double qy, double qz, double qw) {
  return Transform(Rotation(Quaternion(qw, qx, qy, qz)), Vec3(x, y, z));
}

Transform MimicFollower::motion(double q_driver) const {
  const double q = multiplier * q_driver + offset;
  return prismatic ? Transform(Vec3(axis) * q) : Transform(Rotation(q, axis));
}

const LinkFrame& UrdfModel::link(const std::string& name) const {
  const auto it = links.find(name);
  if (it == links.end()) {
    throw std::invalid_argument("URDF robot '" + robot_name + "' has no link '" + name + "'");
  }
  return it->second;
}

const JointInfo& UrdfModel::joint(const std::string& name) const {
  for (const JointInfo& j : joints) {
    if (j.name == name) return j;
  }
  throw std::invalid_argument("URDF robot '" + robot_name + "' has no movable joint '" + name +
                              "'");
}

UrdfModel load_urdf(const std::string& urdf_path, SimbodyMatterSubsystem& matter,
                    const Transform& G_X_root) {
  std::ifstream in(urdf_path);
  if (!in) throw std::invalid_argument("URDF '" + urdf_path + "': cannot open the file");
  std::stringstream buf;
  buf << in.rdbuf();
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(buf.str());
  } catch (const std::exception& e) {
    throw std::invalid_argument("URDF '" + urdf_path + "': " + e.what());
  }
  if (!model) {
    throw std::invalid_argument("URDF '" + urdf_path +
                                "': urdfdom could not parse it (malformed XML, a joint naming a "
                                "missing link, or a missing required attribute)");
  }
  Builder builder(urdf_path, *model, matter);
  try {
    return builder.build(G_X_root);
  } catch (const std::invalid_argument&) {
    throw;
  } catch (const std::exception& e) {
    throw std::invalid_argument("URDF '" + urdf_path + "': " + e.what());
  }
}

}  // namespace vbc::sim::internal
