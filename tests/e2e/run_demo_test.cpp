// The README's main job, slow: `vbc run` with no arguments imitates the bundled demonstration
// closed-loop in simulation. The extracted task must equal the episode's labels, and each
// step's reported success must agree with where its object ended.

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "../support/demo_labels.hpp"
#include "../support/run_command.hpp"

namespace vbc {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

const fs::path kDemo = fs::path(VBC_ASSETS_DIR) / "demo";

// Objects in the order the demonstrator released them (frames.csv).
std::vector<std::string> released_order() {
  std::vector<std::string> order;
  for (const test::DemoLabel& r : test::demo_labels(kDemo / "frames.csv")) {
    if (r.action == "release" && std::find(order.begin(), order.end(), r.target) == order.end()) order.push_back(r.target);
  }
  return order;
}

TEST(RunDemo, ImitatesTheBundledDemonstration) {
  const fs::path out = fs::temp_directory_path() / ("vbc_run_demo_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const auto r = test::run_command(test::vbc() + " run --out " + out.string());
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.output;
  const json rep = json::parse(std::ifstream(out / "report.json"));
  std::vector<std::string> order;
  bool all = true;
  for (const auto& s : rep["task"]) {
    order.push_back(s["object"]);
    const bool ended_in_its_bin = s["ended_in"].is_string() && s["ended_in"] == s["bin"];
    EXPECT_EQ(s["success"].get<bool>(), ended_in_its_bin) << s.dump();
    all = all && ended_in_its_bin;
  }
  EXPECT_EQ(order, released_order());
  EXPECT_EQ(r.exit_code, all ? 0 : 3) << r.output;
  cv::VideoCapture rollout((out / "rollout.mp4").string());
  // --rollout-every 2 (the default): 15 fps of the 30 Hz control loop.
  EXPECT_NEAR(rollout.get(cv::CAP_PROP_FRAME_COUNT), rep["execution"]["duration_s"].get<double>() * 15, 2);
  EXPECT_TRUE(fs::is_regular_file(out / "servo.png"));
  EXPECT_TRUE(fs::is_regular_file(out / "annotated.mp4"));
  fs::remove_all(out);
}

}  // namespace
}  // namespace vbc
