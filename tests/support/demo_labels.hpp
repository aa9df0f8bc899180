#pragma once
// The labels of a recorded demonstration (its frames.csv), read independently of vbc's own
// reader: the first four columns of every row.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace vbc::test {

struct DemoLabel {
  int frame;
  double t;
  std::string action, target;  // target empty in the last frames, when all is done
};

inline std::vector<DemoLabel> demo_labels(const std::filesystem::path& frames_csv) {
  std::ifstream csv(frames_csv);
  std::string line;
  std::getline(csv, line);
  std::vector<DemoLabel> rows;
  while (std::getline(csv, line)) {
    std::stringstream ss(line);
    std::string frame, t, action, target;
    std::getline(ss, frame, ',');
    std::getline(ss, t, ',');
    std::getline(ss, action, ',');
    std::getline(ss, target, ',');
    rows.push_back({std::stoi(frame), std::stod(t), action, target});
  }
  return rows;
}

}  // namespace vbc::test
