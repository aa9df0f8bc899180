// MJCF text of vbc's cell (MujocoCell's model): the URDF through MuJoCo's own parser, plus
// the table, objects and welds from sim::SimConfig.
#include "mujoco_cell.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <unistd.h>
#include <urdf_parser/urdf_parser.h>
#include <visp3/core/vpQuaternionVector.h>

namespace vbc::bench {

namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A file in the temporary directory, removed when it goes out of scope (mj_loadXML reads
// files only).
struct TempFile {
  explicit TempFile(const std::string& name, const std::string& text)
      : path(fs::temp_directory_path() / ("vbc_mj_" + std::to_string(::getpid()) + "_" + name)) {
    std::ofstream(path) << text;
  }
  ~TempFile() {
    std::error_code ec;
    fs::remove(path, ec);
  }
  fs::path path;
};

mjModel* load_model(const fs::path& path) {
  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  if (!m) throw std::runtime_error("MuJoCo cannot load " + path.string() + ": " + err);
  return m;
}

std::string join(const double* v, int n) {
  std::ostringstream os;
  os.precision(17);
  for (int i = 0; i < n; ++i) os << (i ? " " : "") << v[i];
  return os.str();
}

// pos="x y z" quat="w x y z" of a ViSP pose.
std::string pose_attrs(const vpHomogeneousMatrix& M) {
  const vpQuaternionVector q(M.getRotationMatrix());
  const double p[3] = {M[0][3], M[1][3], M[2][3]};
  const double wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
  return "pos=\"" + join(p, 3) + "\" quat=\"" + join(wxyz, 4) + "\"";
}

// Principal inertia about the centre, as vbc's World gives its bodies (Simbody UnitInertia).
std::array<double, 3> inertia(const sim::ObjectConfig& o) {
  const double m = o.mass;
  const std::array<double, 3> h = sim::half_extents(o);
  switch (o.shape) {
    case sim::ObjectShape::kBox:
      return {m * (h[1] * h[1] + h[2] * h[2]) / 3, m * (h[0] * h[0] + h[2] * h[2]) / 3,
              m * (h[0] * h[0] + h[1] * h[1]) / 3};
    case sim::ObjectShape::kCylinder: {  // axis z, radius h[0], half height h[2]
      const double r2 = h[0] * h[0], side = m * (r2 / 4 + h[2] * h[2] / 3);
      return {side, side, m * r2 / 2};
    }
    case sim::ObjectShape::kSphere: {
      const double i = 0.4 * m * h[0] * h[0];
      return {i, i, i};
    }
    case sim::ObjectShape::kPen: {  // axis x, half length h[0], radius h[1]
      const double r2 = h[1] * h[1], side = m * (r2 / 4 + h[0] * h[0] / 3);
      return {m * r2 / 2, side, side};
    }
  }
  return {0, 0, 0};
}

std::string solver_attrs(const std::array<double, 2>& solref, const std::array<double, 5>& solimp) {
  return "solref=\"" + join(solref.data(), 2) + "\" solimp=\"" + join(solimp.data(), 5) + "\"";
}

// Where `what` starts in `text` (from `from`), or throws.
std::size_t find_or_throw(const std::string& text, const std::string& what, std::size_t from = 0) {
  const std::size_t at = text.find(what, from);
  if (at == std::string::npos) throw std::runtime_error("converted URDF has no " + what);
  return at;
}

}  // namespace

std::string convert_urdf(const std::string& urdf_path) {
  // MuJoCo's URDF extension (notes/scale-out.md section 3): keep the fixed links (flange, tcp)
  // as bodies, so the TCP is a body a weld can name.
  std::string urdf = read_text(urdf_path);
  const std::size_t robot = urdf.find('>', find_or_throw(urdf, "<robot"));
  const std::string dir = fs::absolute(urdf_path).parent_path().string();
  urdf.insert(robot + 1, "<mujoco><compiler meshdir=\"" + dir +
                             "\" balanceinertia=\"true\" discardvisual=\"true\" "
                             "fusestatic=\"false\"/></mujoco>");
  const TempFile in("arm.urdf", urdf);
  mjModel* m = load_model(in.path);
  const TempFile out("arm.xml", "");
  char err[1000] = "";
  const int ok = mj_saveLastXML(out.path.c_str(), m, err, sizeof err);
  mj_deleteModel(m);
  if (!ok) throw std::runtime_error(std::string("mj_saveLastXML: ") + err);
  return read_text(out.path);
}

mjModel* load_mjcf(const std::string& mjcf) {
  const TempFile file("cell.xml", mjcf);
  return load_model(file.path);
}

std::string make_mjcf(const sim::SimConfig& cell, const std::string& urdf_mjcf,
                      const MujocoOptions& options) {
  const std::string solver = solver_attrs(options.solref, options.solimp);
  const std::string weld_solver = solver_attrs(options.weld_solref, options.weld_solimp);
  std::ostringstream os;
  os.precision(17);
  const std::size_t wb = find_or_throw(urdf_mjcf, "<worldbody>");
  const std::size_t wb_end = find_or_throw(urdf_mjcf, "</worldbody>", wb);
  const std::size_t header_end = urdf_mjcf.find('>', find_or_throw(urdf_mjcf, "<mujoco")) + 1;

  os << urdf_mjcf.substr(0, header_end) << "\n"
     << "  <option timestep=\"" << options.timestep << "\" integrator=\"" << options.integrator
     << "\" gravity=\"0 0 " << -cell.gravity << "\"/>\n"
     << urdf_mjcf.substr(header_end, wb - header_end) << "<worldbody>\n"
     // the arm as MuJoCo converted it, at the base pose
     << "  <body name=\"vbc_arm_mount\" " << pose_attrs(cell.arm.w_M_b) << ">\n"
     << urdf_mjcf.substr(wb + 11, wb_end - wb - 11) << "  </body>\n"
     // vbc's table is a half space below z = 0 with friction 0.6 (world.cpp); MuJoCo takes the
     // larger friction of a pair, vbc combines both materials (the same for sort3: all 0.6)
     << "  <geom name=\"table\" type=\"plane\" size=\"0 0 1\" friction=\"0.6 0.005 0.0001\" "
     << solver << "/>\n";
  for (std::size_t i = 0; i < cell.objects.size(); ++i) {
    const sim::ObjectConfig& o = cell.objects[i];
    const std::array<double, 3> h = sim::half_extents(o);
    const std::array<double, 3> inert = inertia(o);
    const bool sphere = o.shape == sim::ObjectShape::kSphere;
    os << "  <body name=\"object_" << i << "\" " << pose_attrs(o.w_M_o) << ">\n"
       << "    <freejoint/>\n"
       << "    <inertial pos=\"0 0 0\" mass=\"" << o.mass << "\" diaginertia=\""
       << join(inert.data(), 3) << "\"/>\n"
       // vbc's contact shape: bounding bricks for cylinders and pens (Simbody 3.7 has no
       // cylinder tracker), so the same shape here
       << "    <geom type=\"" << (sphere ? "sphere" : "box") << "\" size=\""
       << join(h.data(), sphere ? 1 : 3) << "\" friction=\"" << o.friction
       << " 0.005 0.0001\" condim=\"3\" " << solver << "/>\n"
       << "  </body>\n";
  }
  os << urdf_mjcf.substr(wb_end);  // "</worldbody>" and the rest
  std::string text = os.str();

  std::ostringstream eq;
  eq.precision(17);
  eq << "  <equality>\n";
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDFFile(cell.arm.urdf_path);
  if (!urdf) throw std::runtime_error("urdfdom cannot parse " + cell.arm.urdf_path);
  for (const auto& [name, joint] : urdf->joints_) {
    if (!joint->mimic) continue;
    // joint1 = offset + multiplier * joint2 (vbc: a Simbody CoordinateCoupler)
    eq << "    <joint joint1=\"" << name << "\" joint2=\"" << joint->mimic->joint_name
       << "\" polycoef=\"" << joint->mimic->offset << " " << joint->mimic->multiplier
       << " 0 0 0\" " << solver << "/>\n";
  }
  for (std::size_t i = 0; i < cell.objects.size(); ++i) {
    // vbc's grasp weld; relpose is set when it is enabled (MujocoCell::update_grasp)
    eq << "    <weld name=\"grasp_" << i << "\" body1=\"" << cell.arm.tcp_link
       << "\" body2=\"object_" << i << "\" relpose=\"0 0 0 1 0 0 0\" active=\"false\" "
       << weld_solver << "/>\n";
  }
  eq << "  </equality>\n";
  const std::size_t close = text.rfind("</mujoco>");
  if (close == std::string::npos) throw std::runtime_error("converted URDF has no </mujoco>");
  text.insert(close, eq.str());
  return text;
}

}  // namespace vbc::bench
