#include "vbc/sim/sim_config.hpp"
#include "vbc/sim/tag_texture.hpp"

#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

namespace vbc::sim {

namespace {

std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

[[noreturn]] void violated(const std::string& field, const std::string& value,
                           const std::string& rule) {
  throw std::invalid_argument("SimConfig::" + field + " = " + value +
                              ". Violated constraint: " + rule);
}

void require_positive(const std::string& field, double v) {
  if (!(v > 0) || !std::isfinite(v)) violated(field, num(v), field.substr(field.rfind('.') + 1) + " > 0");
}

void check_tag(const std::string& field, const TagConfig& tag) {
  require_positive(field + ".size", tag.size);
  if (tag.family.empty()) violated(field + ".family", "\"\"", "a libapriltag family name");
  if (tag.id < 0) violated(field + ".id", std::to_string(tag.id), "id >= 0");
}

void check_color(const std::string& field, const Rgb& c) {
  for (double v : c) {
    if (!(v >= 0 && v <= 1)) {
      violated(field, "(" + num(c[0]) + ", " + num(c[1]) + ", " + num(c[2]) + ")",
               "each channel in [0, 1]");
    }
  }
}

std::string xy(const vpHomogeneousMatrix& M) {
  return "(" + num(M[0][3]) + ", " + num(M[1][3]) + ")";
}

}  // namespace

std::string shape_name(ObjectShape shape) {
  switch (shape) {
    case ObjectShape::kBox: return "box";
    case ObjectShape::kCylinder: return "cylinder";
    case ObjectShape::kSphere: return "sphere";
    case ObjectShape::kPen: return "pen";
  }
  return "box";
}

ObjectShape parse_shape(const std::string& name) {
  for (ObjectShape s : {ObjectShape::kBox, ObjectShape::kCylinder, ObjectShape::kSphere,
                        ObjectShape::kPen}) {
    if (shape_name(s) == name) return s;
  }
  throw std::invalid_argument("shape = " + name +
                              ". Violated constraint: one of box, cylinder, sphere, pen");
}

double footprint_radius(const ObjectConfig& o) {
  switch (o.shape) {
    case ObjectShape::kBox: return 0.5 * std::hypot(o.size[0], o.size[1]);
    case ObjectShape::kCylinder: return 0.5 * o.size[0];
    case ObjectShape::kSphere: return 0.5 * o.size[0];
    case ObjectShape::kPen: return 0.5 * o.size[0];
  }
  return 0;
}

double half_height(const ObjectConfig& o) {
  switch (o.shape) {
    case ObjectShape::kBox: return 0.5 * o.size[2];
    case ObjectShape::kCylinder: return 0.5 * o.size[2];
    case ObjectShape::kSphere: return 0.5 * o.size[0];
    case ObjectShape::kPen: return 0.5 * o.size[1];
  }
  return 0;
}

vpHomogeneousMatrix object_M_tag(const ObjectConfig& o) {
  return vpHomogeneousMatrix(0, 0, half_height(o) + 0.0005, 0, 0, 0);
}

vpHomogeneousMatrix bin_M_tag(const BinConfig& b) {
  const double off = 0.5 * b.inner_size[0] + 2 * b.wall_thickness + kBinTagGap +
                     0.5 * b.tag.size * tag_image_scale(b.tag.family);
  return vpHomogeneousMatrix(off, 0, 0.0006, 0, 0, 0);
}

std::array<double, 3> half_extents(const ObjectConfig& o) {
  switch (o.shape) {
    case ObjectShape::kBox: return {0.5 * o.size[0], 0.5 * o.size[1], 0.5 * o.size[2]};
    case ObjectShape::kCylinder: return {0.5 * o.size[0], 0.5 * o.size[0], 0.5 * o.size[2]};
    case ObjectShape::kSphere: return {0.5 * o.size[0], 0.5 * o.size[0], 0.5 * o.size[0]};
    case ObjectShape::kPen: return {0.5 * o.size[0], 0.5 * o.size[1], 0.5 * o.size[1]};
  }
  return {0, 0, 0};
}

double grasp_yaw(const ObjectConfig& o) {
  switch (o.shape) {
    case ObjectShape::kBox: return o.size[1] < o.size[0] ? M_PI / 2 : 0.0;
    case ObjectShape::kPen: return M_PI / 2;  // lies along its x
    default: return 0.0;
  }
}

vpHomogeneousMatrix rest_pose(const ObjectConfig& o, double x, double y, double yaw) {
  return vpHomogeneousMatrix(vpTranslationVector(x, y, half_height(o)),
                             vpRotationMatrix(vpRxyzVector(0, 0, yaw)));
}

void SimConfig::validate() const {
  if (arm.urdf_path.empty()) violated("arm.urdf_path", "\"\"", "a URDF file");
  if (arm.kp.size() != arm.kd.size()) {
    violated("arm.kd", "size " + std::to_string(arm.kd.size()), "same size as arm.kp (" +
             std::to_string(arm.kp.size()) + ")");
  }
  for (std::size_t i = 0; i < arm.kp.size(); ++i) {
    require_positive("arm.kp[" + std::to_string(i) + "]", arm.kp[i]);
    if (!(arm.kd[i] >= 0)) violated("arm.kd[" + std::to_string(i) + "]", num(arm.kd[i]), "kd >= 0");
  }
  require_positive("arm.gripper_kp", arm.gripper_kp);
  if (!(arm.initial_gripper_opening >= 0)) {
    violated("arm.initial_gripper_opening", num(arm.initial_gripper_opening),
             "initial_gripper_opening >= 0");
  }
  require_positive("table.size[0]", table.size[0]);
  require_positive("table.size[1]", table.size[1]);
  require_positive("table.thickness", table.thickness);
  check_color("table.color", table.color);
  check_tag("table.reference_tag", table.reference_tag);
  if (!table.texture.empty() && table.texture.type() != CV_8UC3) {
    violated("table.texture", "type " + std::to_string(table.texture.type()), "CV_8UC3 (RGB)");
  }
  std::set<std::string> names;
  auto on_table = [&](const std::string& field, const vpHomogeneousMatrix& M, double r) {
    const double hx = 0.5 * table.size[0] - r, hy = 0.5 * table.size[1] - r;
    if (std::abs(M[0][3] - table.center[0]) > hx || std::abs(M[1][3] - table.center[1]) > hy) {
      violated(field, xy(M), "inside the table top (centre (" + num(table.center[0]) + ", " +
                                 num(table.center[1]) + "), size " + num(table.size[0]) + " x " +
                                 num(table.size[1]) + ")");
    }
  };
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const ObjectConfig& o = objects[i];
    const std::string f = "objects[" + std::to_string(i) + "]";
    if (o.name.empty()) violated(f + ".name", "\"\"", "a non-empty name");
    if (!names.insert(o.name).second) violated(f + ".name", o.name, "unique among objects and bins");
    if (!o.distractor && o.class_name.empty()) violated(f + ".class", "\"\"", "a non-empty class");
    const int used = o.shape == ObjectShape::kSphere ? 1 : o.shape == ObjectShape::kBox ? 3 : 2;
    for (int k = 0; k < used; ++k) {
      if (o.shape == ObjectShape::kCylinder && k == 1) continue;
      require_positive(f + ".size[" + std::to_string(k) + "]", o.size[k]);
    }
    if (o.shape == ObjectShape::kCylinder) require_positive(f + ".size[2]", o.size[2]);
    require_positive(f + ".mass", o.mass);
    if (!(o.friction >= 0)) violated(f + ".friction", num(o.friction), "friction >= 0");
    check_color(f + ".color", o.color);
    if (!o.distractor) check_tag(f + ".tag", o.tag);
    on_table(f + ".pose", o.w_M_o, footprint_radius(o));
    if (o.w_M_o[2][3] < half_height(o) - 0.005) {
      violated(f + ".pose.z", num(o.w_M_o[2][3]),
               "z >= " + num(half_height(o)) + " - 0.005 (not sunk into the table)");
    }
  }
  for (std::size_t i = 0; i < objects.size(); ++i) {
    for (std::size_t j = i + 1; j < objects.size(); ++j) {
      const double d = std::hypot(objects[i].w_M_o[0][3] - objects[j].w_M_o[0][3],
                                  objects[i].w_M_o[1][3] - objects[j].w_M_o[1][3]);
      const double need =
          footprint_radius(objects[i]) + footprint_radius(objects[j]) + min_object_clearance;
      if (d < need) {
        violated("objects[" + std::to_string(j) + "].pose", xy(objects[j].w_M_o),
                 "no overlap with objects[" + std::to_string(i) + "] '" + objects[i].name +
                     "' at " + xy(objects[i].w_M_o) + ": centre distance " + num(d) +
                     " >= " + num(need));
      }
    }
  }
  for (std::size_t i = 0; i < bins.size(); ++i) {
    const BinConfig& b = bins[i];
    const std::string f = "bins[" + std::to_string(i) + "]";
    if (!names.insert(b.name).second) violated(f + ".name", b.name, "unique among objects and bins");
    if (b.classes.empty()) violated(f + ".classes", "[]", "at least one class");
    require_positive(f + ".inner_size[0]", b.inner_size[0]);
    require_positive(f + ".inner_size[1]", b.inner_size[1]);
    require_positive(f + ".wall_height", b.wall_height);
    require_positive(f + ".wall_thickness", b.wall_thickness);
    check_color(f + ".color", b.color);
    check_tag(f + ".tag", b.tag);
    on_table(f + ".pose", b.w_M_k,
             0.5 * std::max(b.inner_size[0], b.inner_size[1]) + b.wall_thickness);
    for (std::size_t j = 0; j < objects.size(); ++j) {
      const double dx = objects[j].w_M_o[0][3] - b.w_M_k[0][3];
      const double dy = objects[j].w_M_o[1][3] - b.w_M_k[1][3];
      const double r = 0.5 * std::hypot(b.inner_size[0], b.inner_size[1]) + b.wall_thickness +
                       footprint_radius(objects[j]);
      if (std::hypot(dx, dy) < r) {
        violated("objects[" + std::to_string(j) + "].pose", xy(objects[j].w_M_o),
                 "no overlap with bins[" + std::to_string(i) + "] '" + b.name + "' at " +
                     xy(b.w_M_k));
      }
    }
  }
  for (std::size_t j = 0; j < objects.size(); ++j) {
    if (objects[j].distractor) continue;
    bool has_bin = false;
    for (const BinConfig& b : bins) {
      for (const std::string& c : b.classes) has_bin |= c == objects[j].class_name;
    }
    if (!bins.empty() && !has_bin) {
      violated("objects[" + std::to_string(j) + "].class", objects[j].class_name,
               "accepted by one of the bins");
    }
  }
  require_positive("gravity", gravity);
  if (!(integrator_accuracy > 0 && integrator_accuracy <= 0.1)) {
    violated("integrator_accuracy", num(integrator_accuracy), "0 < integrator_accuracy <= 0.1");
  }
  require_positive("contact_stiffness", contact_stiffness);
  if (!(contact_dissipation >= 0)) violated("contact_dissipation", num(contact_dissipation), "contact_dissipation >= 0");
  require_positive("transition_velocity", transition_velocity);
  if (!(min_object_clearance >= 0)) violated("min_object_clearance", num(min_object_clearance), "min_object_clearance >= 0");
  require_positive("event_period", event_period);
  if (max_steps_per_call < 1) violated("max_steps_per_call", std::to_string(max_steps_per_call), "max_steps_per_call >= 1");
  if (!(sleep_wake_distance >= 0)) violated("sleep_wake_distance", num(sleep_wake_distance), "sleep_wake_distance >= 0");
  require_positive("sleep_speed", sleep_speed);
  if (!(sleep_delay >= 0)) violated("sleep_delay", num(sleep_delay), "sleep_delay >= 0");
  require_positive("grasp.max_center_offset", grasp.max_center_offset);
  require_positive("grasp.max_depth_offset", grasp.max_depth_offset);
  if (!(grasp.close_tolerance >= 0)) violated("grasp.close_tolerance", num(grasp.close_tolerance), "close_tolerance >= 0");
  if (!(grasp.release_margin >= 0)) violated("grasp.release_margin", num(grasp.release_margin), "release_margin >= 0");
  if (!(grasp.end_margin >= 0)) violated("grasp.end_margin", num(grasp.end_margin), "end_margin >= 0");
  require_positive("grasp.pad_radius", grasp.pad_radius);
}

}  // namespace vbc::sim
