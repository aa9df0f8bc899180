#include "vbc/app/io/scenario_file.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include <visp3/core/vpRxyzVector.h>
#include <yaml-cpp/yaml.h>

namespace vbc::app {

namespace fs = std::filesystem;

namespace {

// Reads one YAML mapping with a fixed set of keys; every error names the file and field path.
class Reader {
 public:
  Reader(std::string file, YAML::Node node, std::string path)
      : file_(std::move(file)), node_(std::move(node)), path_(std::move(path)) {
    if (!node_.IsMap()) fail("", "a mapping", dump(node_));
  }

  [[noreturn]] void fail(const std::string& key, const std::string& rule,
                         const std::string& value) const {
    throw std::invalid_argument("scenario '" + file_ + "': " + field(key) + " = " + value +
                                ". Violated constraint: " + rule);
  }
  std::string field(const std::string& key) const {
    if (key.empty()) return path_.empty() ? "(root)" : path_;
    return path_.empty() ? key : path_ + "." + key;
  }
  static std::string dump(const YAML::Node& n) {
    YAML::Emitter e;
    e << YAML::Flow << n;
    return e.c_str();
  }

  // Every key must be one of `known` (typos are errors, not silently ignored).
  void only(std::initializer_list<const char*> known) const {
    for (const auto& kv : node_) {
      // A list or mapping as a key ("? [a]"): as<std::string>() would throw yaml-cpp's bad
      // conversion, which names no file (tests/fuzz/regressions/scenario/).
      if (kv.first.IsSequence() || kv.first.IsMap()) {
        fail(dump(kv.first), "a field name, not a list or mapping", dump(kv.second));
      }
      const std::string k = kv.first.as<std::string>();
      if (std::find_if(known.begin(), known.end(), [&](const char* s) { return k == s; }) ==
          known.end()) {
        std::string list;
        for (const char* s : known) list += (list.empty() ? "" : ", ") + std::string(s);
        fail(k, "a known field (" + list + ")", dump(kv.second));
      }
    }
  }
  bool has(const std::string& key) const { return static_cast<bool>(node_[key]); }
  YAML::Node at(const std::string& key) const {
    const YAML::Node n = node_[key];
    if (!n) fail(key, "present (required field)", "missing");
    return n;
  }
  Reader child(const std::string& key) const { return Reader(file_, at(key), field(key)); }

  template <typename T>
  T get(const std::string& key, const T& fallback) const {
    return has(key) ? as<T>(key) : fallback;
  }
  template <typename T>
  T as(const std::string& key) const {
    const YAML::Node n = at(key);
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      fail(key, std::string("a ") + type_name<T>(), dump(n));
    }
  }
  std::vector<double> numbers(const std::string& key, std::size_t size) const {
    const YAML::Node n = at(key);
    std::vector<double> v;
    try {
      v = n.as<std::vector<double>>();
    } catch (const YAML::Exception&) {
      fail(key, "a list of " + std::to_string(size) + " numbers", dump(n));
    }
    if (size && v.size() != size) fail(key, "a list of " + std::to_string(size) + " numbers", dump(n));
    return v;
  }
  std::vector<Reader> list(const std::string& key) const {
    const YAML::Node n = at(key);
    if (!n.IsSequence()) fail(key, "a list", dump(n));
    std::vector<Reader> out;
    for (std::size_t i = 0; i < n.size(); ++i) {
      out.emplace_back(file_, n[i], field(key) + "[" + std::to_string(i) + "]");
    }
    return out;
  }
  const std::string& file() const { return file_; }

 private:
  template <typename T>
  static const char* type_name() {
    if constexpr (std::is_same_v<T, bool>) return "boolean";
    if constexpr (std::is_same_v<T, std::string>) return "string";
    if constexpr (std::is_integral_v<T>) return "integer";
    return "number";
  }
  std::string file_;
  YAML::Node node_;
  std::string path_;
};

sim::Rgb rgb(const Reader& r, const std::string& key, const sim::Rgb& fallback) {
  if (!r.has(key)) return fallback;
  const auto v = r.numbers(key, 3);
  return {v[0], v[1], v[2]};
}

sim::TagConfig tag(const Reader& r, const sim::TagConfig& fallback) {
  r.only({"family", "id", "size", "pose"});
  sim::TagConfig t = fallback;
  t.family = r.get<std::string>("family", t.family);
  t.id = r.get<int>("id", t.id);
  t.size = r.get<double>("size", t.size);
  return t;
}

// [x, y, yaw] on the table top.
vpHomogeneousMatrix planar_pose(const Reader& r, const std::string& key) {
  const auto v = r.numbers(key, 3);
  return vpHomogeneousMatrix(vpTranslationVector(v[0], v[1], 0),
                             vpRotationMatrix(vpRxyzVector(0, 0, v[2])));
}

// Camera frame from a look-at: image y points down the world z.
vpHomogeneousMatrix look_at(const Reader& r, const std::vector<double>& eye,
                            const std::vector<double>& target) {
  vpColVector z({target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]});
  if (z.frobeniusNorm() < 1e-9) r.fail("pose.target", "different from pose.eye", "the eye");
  z.normalize();
  vpColVector x = vpColVector::crossProd(z, vpColVector({0, 0, 1}));
  if (x.frobeniusNorm() < 1e-6) r.fail("pose.target", "not straight below or above the eye", "-");
  x.normalize();
  const vpColVector y = vpColVector::crossProd(z, x);
  vpHomogeneousMatrix M;
  for (unsigned i = 0; i < 3; ++i) {
    M[i][0] = x[i];
    M[i][1] = y[i];
    M[i][2] = z[i];
    M[i][3] = eye[i];
  }
  return M;
}

ScenarioCamera camera(const Reader& r) {
  r.only({"name", "mount", "width", "height", "px", "py", "u0", "v0", "pose"});
  ScenarioCamera c;
  c.name = r.as<std::string>("name");
  const std::string mount = r.get<std::string>("mount", "fixed");
  if (mount != "fixed" && mount != "wrist") r.fail("mount", "fixed or wrist", mount);
  c.on_wrist = mount == "wrist";
  c.view.width = r.get<unsigned>("width", 640);
  c.view.height = r.get<unsigned>("height", 480);
  if (c.view.width < 16 || c.view.height < 16) {
    r.fail("width", "width, height >= 16", std::to_string(c.view.width) + " x " +
                                               std::to_string(c.view.height));
  }
  const double px = r.as<double>("px"), py = r.get<double>("py", px);
  if (!(px > 0) || !(py > 0)) r.fail("px", "px > 0 and py > 0", std::to_string(px));
  c.view.cam.initPersProjWithoutDistortion(px, py, r.get<double>("u0", (c.view.width - 1) / 2.0),
                                           r.get<double>("v0", (c.view.height - 1) / 2.0));
  if (!c.on_wrist) {
    const Reader p = r.child("pose");
    p.only({"eye", "target"});
    c.view.w_M_c = look_at(r, p.numbers("eye", 3), p.numbers("target", 3));
  } else if (r.has("pose")) {
    r.fail("pose", "absent for a wrist camera (its pose is the arm's e_M_c)", "given");
  }
  return c;
}

// A [min, max] range with min <= max, each within [lo, hi].
std::array<double, 2> range(const Reader& r, const std::string& key, double lo, double hi) {
  const auto v = r.numbers(key, 2);
  if (!(v[0] <= v[1] && v[0] >= lo && v[1] <= hi)) {
    r.fail(key, "[min, max] with " + Reader::dump(YAML::Node(lo)) + " <= min <= max <= " + Reader::dump(YAML::Node(hi)),
           Reader::dump(r.at(key)));
  }
  return {v[0], v[1]};
}

ObjectDraw object_draw(const Reader& r, const sim::SimConfig& cell) {
  r.only({"count", "region", "size_scale"});
  ObjectDraw d;
  d.enabled = true;
  const auto n = range(r, "count", 1, 20);
  d.count_min = static_cast<int>(n[0]);
  d.count_max = static_cast<int>(n[1]);
  if (d.count_min != n[0] || d.count_max != n[1]) r.fail("count", "two integers", Reader::dump(r.at("count")));
  const Reader g = r.child("region");
  g.only({"x", "y"});
  const auto x = range(g, "x", -10, 10), y = range(g, "y", -10, 10);
  d.region = {x[0], x[1], y[0], y[1], -M_PI, M_PI};
  if (r.has("size_scale")) {
    const auto k = range(r, "size_scale", 0.5, 2.0);
    d.size_scale_min = k[0];
    d.size_scale_max = k[1];
  }
  if (cell.objects.empty()) r.fail("", "object templates in `objects`", "none");
  return d;
}

ColorDraw color_draw(const Reader& r) {
  r.only({"hue", "saturation", "value", "palette"});
  ColorDraw d;
  if (r.has("palette")) {
    if (r.has("hue") || r.has("saturation") || r.has("value")) r.fail("palette", "either a palette or hue/saturation/value", "both");
    d.mode = ColorDraw::Mode::kPalette;
    const YAML::Node p = r.at("palette");
    if (!p.IsSequence() || p.size() == 0) r.fail("palette", "a non-empty list of [r, g, b]", Reader::dump(p));
    for (const YAML::Node& e : p) {
      std::vector<double> v;
      try {
        v = e.as<std::vector<double>>();
      } catch (const YAML::Exception&) {
      }
      if (v.size() != 3 || std::any_of(v.begin(), v.end(), [](double x) { return !(x >= 0 && x <= 1); })) {
        r.fail("palette", "a list of [r, g, b], each in [0, 1]", Reader::dump(e));
      }
      d.palette.push_back({v[0], v[1], v[2]});
    }
    return d;
  }
  d.mode = ColorDraw::Mode::kHsv;
  const YAML::Node h = r.at("hue");
  const bool bands = h.IsSequence() && h.size() > 0 && h[0].IsSequence();
  for (std::size_t i = 0; i < (bands ? h.size() : 1); ++i) {
    std::vector<double> v;
    try {
      v = (bands ? h[i] : h).as<std::vector<double>>();
    } catch (const YAML::Exception&) {
    }
    if (v.size() != 2 || !(v[0] >= 0 && v[0] < v[1] && v[1] <= 360)) {
      r.fail("hue", "[min, max] or a list of them, 0 <= min < max <= 360 [degrees]", Reader::dump(h));
    }
    d.hue_bands.push_back({v[0], v[1]});
  }
  if (r.has("saturation")) {
    const auto v = range(r, "saturation", 0, 1);
    d.saturation_min = v[0];
    d.saturation_max = v[1];
  }
  if (r.has("value")) {
    const auto v = range(r, "value", 0, 1);
    d.value_min = v[0];
    d.value_max = v[1];
  }
  return d;
}

DistractorDraw distractor_draw(const Reader& r) {
  r.only({"count", "shapes", "size"});
  DistractorDraw d;
  const auto n = range(r, "count", 0, 20);
  d.count_min = static_cast<int>(n[0]);
  d.count_max = static_cast<int>(n[1]);
  std::vector<std::string> names = {"box", "cylinder", "sphere"};
  if (r.has("shapes")) {
    try {
      names = r.at("shapes").as<std::vector<std::string>>();
    } catch (const YAML::Exception&) {
      r.fail("shapes", "a list of shape names", Reader::dump(r.at("shapes")));
    }
  }
  for (const std::string& s : names) {
    try {
      d.shapes.push_back(sim::parse_shape(s));
    } catch (const std::invalid_argument&) {
      r.fail("shapes", "shapes among box, cylinder, sphere, pen", s);
    }
  }
  if (d.shapes.empty()) r.fail("shapes", "at least one shape", "[]");
  if (r.has("size")) {
    const auto s = range(r, "size", 0.005, 0.3);
    d.size_min = s[0];
    d.size_max = s[1];
  }
  return d;
}

// {shift [m], turn [rad]}: how far a bin or a camera may move, 0 <= shift <= 0.2 m and
// 0 <= turn <= max_turn.
void shift_and_turn(const Reader& r, double max_turn, const char* max_turn_text, double* shift, double* turn) {
  r.only({"shift", "turn"});
  *shift = r.get<double>("shift", 0.0);
  *turn = r.get<double>("turn", 0.0);
  if (!(*shift >= 0 && *shift <= 0.2)) r.fail("shift", "0 <= shift <= 0.2 [m]", std::to_string(*shift));
  if (!(*turn >= 0 && *turn <= max_turn)) {
    r.fail("turn", std::string("0 <= turn <= ") + max_turn_text + " [rad]", std::to_string(*turn));
  }
}

}  // namespace

int first_camera(const Scenario& s, bool on_wrist) {
  for (std::size_t i = 0; i < s.cameras.size(); ++i) {
    if (s.cameras[i].on_wrist == on_wrist) return static_cast<int>(i);
  }
  return -1;
}

Scenario load_scenario(const std::string& path) {
  if (!fs::is_regular_file(path)) {
    throw std::invalid_argument("scenario '" + path + "': no such file");
  }
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument("scenario '" + path + "': malformed YAML: " + e.what());
  }
  const Reader r(path, root, "");
  r.only({"name", "arm", "table", "cameras", "objects", "bins", "randomisation", "time_limit",
          "control_rate", "success", "physics", "lighting"});
  Scenario s;
  s.path = path;
  s.name = r.get<std::string>("name", fs::path(path).stem().string());
  sim::SimConfig& c = s.sim;

  {
    const Reader a = r.child("arm");
    a.only({"urdf", "base_pose", "q_initial", "kp", "kd", "flange_link", "tcp_link",
            "camera_link", "gripper_joint"});
    fs::path urdf = a.as<std::string>("urdf");
    if (urdf.is_relative()) urdf = fs::path(path).parent_path() / urdf;
    c.arm.urdf_path = urdf.lexically_normal().string();
    if (a.has("base_pose")) {
      const auto b = a.numbers("base_pose", 6);
      c.arm.w_M_b = vpHomogeneousMatrix(vpTranslationVector(b[0], b[1], b[2]),
                                        vpRotationMatrix(vpRxyzVector(b[3], b[4], b[5])));
    }
    if (a.has("q_initial")) c.arm.q_initial = a.numbers("q_initial", 0);
    if (a.has("kp")) c.arm.kp = a.numbers("kp", 0);
    if (a.has("kd")) c.arm.kd = a.numbers("kd", 0);
    c.arm.flange_link = a.get<std::string>("flange_link", c.arm.flange_link);
    c.arm.tcp_link = a.get<std::string>("tcp_link", c.arm.tcp_link);
    c.arm.camera_link = a.get<std::string>("camera_link", c.arm.camera_link);
    c.arm.gripper_joint = a.get<std::string>("gripper_joint", c.arm.gripper_joint);
  }
  if (r.has("table")) {
    const Reader t = r.child("table");
    t.only({"size", "center", "thickness", "color", "reference_tag"});
    if (t.has("size")) {
      const auto v = t.numbers("size", 2);
      c.table.size = {v[0], v[1]};
    }
    if (t.has("center")) {
      const auto v = t.numbers("center", 2);
      c.table.center = {v[0], v[1]};
    }
    c.table.thickness = t.get<double>("thickness", c.table.thickness);
    c.table.color = rgb(t, "color", c.table.color);
    if (t.has("reference_tag")) {
      const Reader rt = t.child("reference_tag");
      c.table.reference_tag = tag(rt, c.table.reference_tag);
      if (rt.has("pose")) c.table.w_M_r = planar_pose(rt, "pose");
    }
  }
  for (const Reader& cr : r.list("cameras")) s.cameras.push_back(camera(cr));
  if (s.cameras.empty()) r.fail("cameras", "at least one camera", "[]");
  for (const Reader& o : r.list("objects")) {
    o.only({"name", "class", "shape", "size", "mass", "friction", "color", "tag", "pose",
            "region"});
    sim::ObjectConfig obj;
    obj.name = o.as<std::string>("name");
    obj.class_name = o.as<std::string>("class");
    try {
      obj.shape = sim::parse_shape(o.as<std::string>("shape"));
    } catch (const std::invalid_argument&) {
      o.fail("shape", "one of box, cylinder, sphere, pen", o.as<std::string>("shape"));
    }
    const auto size = o.numbers("size", 0);
    if (size.empty() || size.size() > 3) o.fail("size", "1 to 3 numbers (see sort3.yaml)", Reader::dump(o.at("size")));
    for (std::size_t k = 0; k < 3; ++k) obj.size[k] = k < size.size() ? size[k] : 0.0;
    if (obj.shape == sim::ObjectShape::kCylinder && size.size() == 2) {
      obj.size = {size[0], 0.0, size[1]};  // [diameter, height]
    }
    obj.mass = o.get<double>("mass", obj.mass);
    obj.friction = o.get<double>("friction", obj.friction);
    obj.color = rgb(o, "color", obj.color);
    if (o.has("tag")) obj.tag = tag(o.child("tag"), obj.tag);
    PlacementRegion region;
    if (o.has("pose")) {
      const auto p = o.numbers("pose", 3);
      obj.w_M_o = sim::rest_pose(obj, p[0], p[1], p[2]);
      region = {p[0], p[0], p[1], p[1], p[2], p[2]};
    }
    if (o.has("region")) {
      const Reader g = o.child("region");
      g.only({"x", "y", "yaw"});
      const auto x = g.numbers("x", 2), y = g.numbers("y", 2);
      const auto yaw = g.has("yaw") ? g.numbers("yaw", 2) : std::vector<double>{-M_PI, M_PI};
      if (!(x[0] <= x[1]) || !(y[0] <= y[1]) || !(yaw[0] <= yaw[1])) {
        g.fail("", "each range [min, max] with min <= max", Reader::dump(o.at("region")));
      }
      region = {x[0], x[1], y[0], y[1], yaw[0], yaw[1]};
      if (!o.has("pose")) {
        obj.w_M_o = sim::rest_pose(obj, (x[0] + x[1]) / 2, (y[0] + y[1]) / 2, (yaw[0] + yaw[1]) / 2);
      }
    }
    if (!o.has("pose") && !o.has("region")) o.fail("pose", "a pose [x, y, yaw] or a region", "missing");
    c.objects.push_back(obj);
    s.regions.push_back(region);
  }
  for (const Reader& b : r.list("bins")) {
    b.only({"name", "classes", "pose", "inner_size", "wall_height", "wall_thickness", "color",
            "tag"});
    sim::BinConfig bin;
    bin.name = b.as<std::string>("name");
    try {
      bin.classes = b.at("classes").as<std::vector<std::string>>();
    } catch (const YAML::Exception&) {
      b.fail("classes", "a list of class names", Reader::dump(b.at("classes")));
    }
    bin.w_M_k = planar_pose(b, "pose");
    if (b.has("inner_size")) {
      const auto v = b.numbers("inner_size", 2);
      bin.inner_size = {v[0], v[1]};
    }
    bin.wall_height = b.get<double>("wall_height", bin.wall_height);
    bin.wall_thickness = b.get<double>("wall_thickness", bin.wall_thickness);
    bin.color = rgb(b, "color", bin.color);
    if (b.has("tag")) bin.tag = tag(b.child("tag"), bin.tag);
    c.bins.push_back(bin);
  }
  if (r.has("randomisation")) {
    const Reader g = r.child("randomisation");
    g.only({"positions", "color_jitter", "lighting", "tag_ids", "table_texture", "image_noise", "objects",
            "colors", "distractors", "bins", "camera"});
    Randomisation& z = s.randomisation;
    z.positions = g.get<bool>("positions", z.positions);
    z.color_jitter = g.get<double>("color_jitter", z.color_jitter);
    if (!(z.color_jitter >= 0 && z.color_jitter <= 0.5)) {
      g.fail("color_jitter", "0 <= color_jitter <= 0.5", std::to_string(z.color_jitter));
    }
    z.lighting = g.get<bool>("lighting", z.lighting);
    if (g.has("tag_ids")) {
      const auto v = g.numbers("tag_ids", 2);
      z.tag_ids = true;
      z.tag_id_min = int(v[0]);
      z.tag_id_max = int(v[1]);
      if (z.tag_id_min < 0 || z.tag_id_max - z.tag_id_min + 1 < int(c.objects.size())) {
        g.fail("tag_ids", "[min, max] with min >= 0 and at least one id per object",
               Reader::dump(g.at("tag_ids")));
      }
    }
    if (g.has("objects")) z.objects = object_draw(g.child("objects"), c);
    if (z.objects.enabled && (!z.tag_ids || z.tag_id_max - z.tag_id_min + 1 < z.objects.count_max)) {
      g.fail("tag_ids", "[min, max] with at least objects.count[1] ids (a family draws its objects' tags)",
             g.has("tag_ids") ? Reader::dump(g.at("tag_ids")) : "missing");
    }
    if (g.has("colors")) z.colors = color_draw(g.child("colors"));
    if (g.has("distractors")) z.distractors = distractor_draw(g.child("distractors"));
    if (g.has("bins")) shift_and_turn(g.child("bins"), M_PI, "pi", &z.bin_shift, &z.bin_turn);
    if (g.has("camera")) shift_and_turn(g.child("camera"), 0.5, "0.5", &z.camera_shift, &z.camera_turn);
    z.table_texture = g.get<bool>("table_texture", z.table_texture);
    z.image_noise = g.get<double>("image_noise", z.image_noise);
    if (!(z.image_noise >= 0)) g.fail("image_noise", "image_noise >= 0", std::to_string(z.image_noise));
  }
  if (r.has("lighting")) {
    const Reader l = r.child("lighting");
    l.only({"direction", "ambient", "diffuse", "background", "samples"});
    if (l.has("direction")) {
      const auto d = l.numbers("direction", 3);
      s.render.light_direction = {d[0], d[1], d[2]};
    }
    s.render.ambient = l.get<double>("ambient", s.render.ambient);
    s.render.diffuse = l.get<double>("diffuse", s.render.diffuse);
    s.render.background = rgb(l, "background", s.render.background);
    s.render.samples = l.get<int>("samples", s.render.samples);
  }
  s.time_limit = r.get<double>("time_limit", s.time_limit);
  if (!(s.time_limit > 0)) r.fail("time_limit", "time_limit > 0", std::to_string(s.time_limit));
  s.control_rate = r.get<double>("control_rate", s.control_rate);
  if (!(s.control_rate >= 1 && s.control_rate <= 1000)) {
    r.fail("control_rate", "1 <= control_rate <= 1000", std::to_string(s.control_rate));
  }
  if (r.has("success")) {
    const Reader g = r.child("success");
    g.only({"margin", "max_speed", "arm_clearance", "settle_time"});
    s.success.margin = g.get<double>("margin", s.success.margin);
    s.success.max_speed = g.get<double>("max_speed", s.success.max_speed);
    s.success.arm_clearance = g.get<double>("arm_clearance", s.success.arm_clearance);
    s.success.settle_time = g.get<double>("settle_time", s.success.settle_time);
  }
  if (r.has("physics")) {
    const Reader p = r.child("physics");
    p.only({"integrator_accuracy", "contact_stiffness", "contact_dissipation",
            "sleep_resting_objects", "sleep_wake_distance"});
    c.integrator_accuracy = p.get<double>("integrator_accuracy", c.integrator_accuracy);
    c.contact_stiffness = p.get<double>("contact_stiffness", c.contact_stiffness);
    c.contact_dissipation = p.get<double>("contact_dissipation", c.contact_dissipation);
    c.sleep_resting_objects = p.get<bool>("sleep_resting_objects", c.sleep_resting_objects);
    c.sleep_wake_distance = p.get<double>("sleep_wake_distance", c.sleep_wake_distance);
  }
  try {
    c.validate();
    s.render.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("scenario '" + path + "': " + e.what());
  }
  return s;
}

}  // namespace vbc::app
