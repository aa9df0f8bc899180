// frames.csv: one row per frame of an episode, columns found by name so the number of joints
// may vary between datasets.
#include "frames_csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace vbc::policy {

namespace fs = std::filesystem;

namespace {

const char* const kTwist[6] = {"vx", "vy", "vz", "wx", "wy", "wz"};

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream s(line);
  while (std::getline(s, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

void check_name(const std::string& name, const char* what) {
  if (name.find_first_of(",\"\n\r") != std::string::npos) {
    throw std::invalid_argument(std::string("frames.csv: ") + what + " '" + name +
                                "' contains a comma, quote or line break");
  }
}

}  // namespace

namespace detail {

std::string frames_csv_header(std::size_t joints) {
  std::ostringstream h;
  h << "frame,t,action,target_object,target_class,roi_x,roi_y,roi_w,roi_h";
  for (std::size_t i = 0; i < joints; ++i) h << ",q_" << i;
  for (std::size_t i = 0; i < joints; ++i) h << ",dq_" << i;
  for (const char* v : kTwist) h << ',' << v;
  h << ",gripper\n";
  return h.str();
}

std::string frames_csv_row(int frame, const FrameLabels& l, std::size_t joints) {
  check_name(l.action, "action");
  check_name(l.target_object, "target_object");
  check_name(l.target_class, "target_class");
  if (l.q.size() != joints || l.dq.size() != joints) {
    throw std::invalid_argument("frames.csv: frame " + std::to_string(frame) + " has " +
                                std::to_string(l.q.size()) + " joint positions and " +
                                std::to_string(l.dq.size()) + " velocities, expected " +
                                std::to_string(joints));
  }
  std::ostringstream r;
  r.precision(9);
  r << frame << ',' << l.t << ',' << l.action << ',' << l.target_object << ',' << l.target_class
    << ',' << l.roi_px.x << ',' << l.roi_px.y << ',' << l.roi_px.width << ','
    << l.roi_px.height;
  for (double v : l.q) r << ',' << v;
  for (double v : l.dq) r << ',' << v;
  for (double v : l.v_c) r << ',' << v;
  r << ',' << l.gripper << '\n';
  return r.str();
}

}  // namespace detail

std::vector<FrameLabels> read_frames_csv(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open '" + file.string() + "'");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error("'" + file.string() + "' is empty");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const auto header = split_csv(line);
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  auto need = [&](const std::string& name) {
    const auto it = col.find(name);
    if (it == col.end()) {
      throw std::runtime_error("'" + file.string() + "': missing column '" + name + "'");
    }
    return it->second;
  };
  const std::size_t c_frame = need("frame"), c_t = need("t"), c_action = need("action"),
                    c_obj = need("target_object"), c_cls = need("target_class"),
                    c_x = need("roi_x"), c_y = need("roi_y"), c_w = need("roi_w"),
                    c_h = need("roi_h"), c_grip = need("gripper");
  std::vector<std::size_t> c_q, c_dq, c_v;
  while (col.count("q_" + std::to_string(c_q.size()))) c_q.push_back(col["q_" + std::to_string(c_q.size())]);
  while (col.count("dq_" + std::to_string(c_dq.size()))) c_dq.push_back(col["dq_" + std::to_string(c_dq.size())]);
  for (const char* v : kTwist) c_v.push_back(need(v));

  std::vector<FrameLabels> rows;
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const auto cells = split_csv(line);
    const std::string where = "'" + file.string() + "' line " + std::to_string(line_no);
    if (cells.size() != header.size()) {
      throw std::runtime_error(where + ": " + std::to_string(cells.size()) + " fields, header has " +
                               std::to_string(header.size()));
    }
    auto num = [&](std::size_t c) {
      const std::string& s = cells[c];
      double v = 0.0;
      const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
      if (ec != std::errc() || p != s.data() + s.size()) {
        throw std::runtime_error(where + ": column '" + header[c] + "' = '" + s +
                                 "' is not a number");
      }
      return v;
    };
    auto integer = [&](std::size_t c) {
      const double v = num(c);
      // The range first: casting a double beyond long long's (1e100, inf, nan) is undefined
      // behaviour (tests/fuzz/regressions/frames_csv/).
      if (!(v >= -1e9 && v <= 1e9) || v != std::floor(v)) {
        throw std::runtime_error(where + ": column '" + header[c] + "' = '" + cells[c] +
                                 "' is not an integer");
      }
      return static_cast<int>(v);
    };
    const int frame = integer(c_frame);
    if (frame != static_cast<int>(rows.size())) {
      throw std::runtime_error(where + ": frame " + std::to_string(frame) + ", expected " +
                               std::to_string(rows.size()) + " (rows must be consecutive from 0)");
    }
    FrameLabels l;
    l.t = num(c_t);
    l.action = cells[c_action];
    l.target_object = cells[c_obj];
    l.target_class = cells[c_cls];
    l.roi_px = cv::Rect(integer(c_x), integer(c_y), integer(c_w), integer(c_h));
    if (l.roi_px.width < 0 || l.roi_px.height < 0) {
      throw std::runtime_error(where + ": negative ROI size");
    }
    for (auto c : c_q) l.q.push_back(num(c));
    for (auto c : c_dq) l.dq.push_back(num(c));
    for (std::size_t i = 0; i < 6; ++i) l.v_c[i] = num(c_v[i]);
    l.gripper = num(c_grip);
    rows.push_back(std::move(l));
  }
  return rows;
}

}  // namespace vbc::policy
