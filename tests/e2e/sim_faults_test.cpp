// End-to-end test of `vbc sim --faults`: the faults are drawn from the episode seed (a rerun
// and a parallel run give the same report), the report names them, the expert's worst
// command stays within the arm's speed limit and the skill's acceleration limit while every
// fault is on, and a bad spec is refused with the rule it breaks.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <tuple>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../support/run_command.hpp"
#include "../support/short_scenario.hpp"

namespace vbc {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using nlohmann::json;
using test::run_command;
using test::vbc;

constexpr const char* kAllFaults =
    "drop=0.2,blur=3,noise=4,occlusion=0.5,latency=1,encoder=0.002,slip=1,drift=0.02";

class SimFaultsCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vbc_sim_faults_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    test::write_short_sort3(dir_ / "short.yaml", 4.0);
  }
  void TearDown() override { fs::remove_all(dir_); }

  json sim(const std::string& name, const std::string& extra) const {
    const fs::path out = dir_ / (name + ".json");
    const auto r = run_command(vbc() + " sim --scenario " + (dir_ / "short.yaml").string() +
                               " --policy expert " + extra + " --json " + out.string());
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.output;
    return json::parse(std::ifstream(out));
  }

  // One sort3 episode of `policy` ("expert", or the bundled model's path) at `seed` under
  // `faults`, with the debug log the tests read; its report goes to `out`.
  static test::CommandResult episode(const std::string& policy, int seed, const std::string& faults,
                                     const fs::path& out) {
    return run_command(std::string(VBC_BINARY) + " --log-level debug sim --policy " + policy + " --seed " +
                       std::to_string(seed) + " --episodes 1 --faults " + faults + " --json " + out.string());
  }
  // The bundled model's object-window network alone, without its action model (model.json
  // "action_model"): these episodes were chosen for the recovery paths they take with it, and
  // a retrained action model would move them.
  std::string learned() const {
    const fs::path bundled = fs::path(VBC_ASSETS_DIR) / "models" / "default", dir = dir_ / "tag_model";
    if (!fs::exists(dir / "model.json")) {
      fs::create_directories(dir);
      json info = json::parse(std::ifstream(bundled / "model.json"));
      info.erase("action_model");
      std::ofstream(dir / "model.json") << info.dump(2);
      fs::copy_file(bundled / "model.onnx", dir / "model.onnx");
    }
    return dir.string();
  }

  fs::path dir_;
};

TEST_F(SimFaultsCli, FaultsComeFromTheSeedAndCommandsStayWithinTheLimits) {
  json one = sim("one", std::string("--seed 11 --episodes 2 --jobs 1 --faults ") + kAllFaults);
  json two = sim("two", std::string("--seed 11 --episodes 2 --jobs 2 --faults ") + kAllFaults);
  json clean = sim("clean", "--seed 11 --episodes 2 --jobs 1");
  ASSERT_TRUE(one.contains("faults"));
  EXPECT_DOUBLE_EQ(one["faults"]["drop"].get<double>(), 0.2);
  EXPECT_EQ(one["faults"]["latency"].get<int>(), 1);
  EXPECT_FALSE(clean.contains("faults"));
  one.erase("timing");
  two.erase("timing");
  clean.erase("timing");
  EXPECT_EQ(one, two) << "the same seeds must give the same faults and the same report";
  EXPECT_NE(one["episodes_detail"], clean["episodes_detail"]) << "the faults changed nothing";
  // The bundled arm's speed limits and the skill's 4 rad/s^2 (control::ServoConfig).
  EXPECT_LE(one["worst_command"]["max_speed_fraction"].get<double>(), 1.0);
  EXPECT_LE(one["worst_command"]["max_acceleration_rad_s2"].get<double>(), 4.0 + 1e-9);
  EXPECT_GT(one["worst_command"]["max_acceleration_rad_s2"].get<double>(), 0.0);
}

// A video or a recording renders the scene camera every tick, and the wrist camera too: what
// the policy sees, and so the episode, must not change. They used to: the extra frames moved
// the renderer's noise sequence and the faults' draws (an expert episode under slip placed
// everything with --video and not without).
TEST_F(SimFaultsCli, AVideoOrARecordingChangesNothingThePolicySees) {
  const std::string args = std::string("--seed 11 --episodes 1 --jobs 1 --faults ") + kAllFaults;
  json plain = sim("plain", args);
  json video = sim("video", args + " --video " + (dir_ / "v.mp4").string());
  json record = sim("record", args + " --record " + (dir_ / "rec").string());
  ASSERT_TRUE(fs::exists(dir_ / "v.mp4"));
  for (json* r : {&plain, &video, &record}) r->erase("timing");
  EXPECT_EQ(video["episodes_detail"], plain["episodes_detail"]);
  EXPECT_EQ(record["episodes_detail"], plain["episodes_detail"]);
  EXPECT_EQ(video["worst_command"], plain["worst_command"]);
  EXPECT_EQ(record["worst_command"], plain["worst_command"]);
}

// Under blur and noise the scene camera of seed 7300 cannot decode the red box's tag at the
// start. The expert used to try it at once, without a pose, fail three times in a few ticks and
// give it up; it now handles the objects it has found and waits for the scene camera to find
// the rest (the learned policy did so already).
TEST_F(SimFaultsCli, TheExpertWaitsForAnObjectTheSceneCameraHasNotFoundYet) {
  const fs::path out = dir_ / "blur.json";
  const auto r = run_command(vbc() + " sim --policy expert --seed 7300 --episodes 1 --faults blur=3,noise=4 --json " +
                             out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json report = json::parse(std::ifstream(out));
  for (const json& p : report["episodes_detail"][0]["placed"]) EXPECT_TRUE(p["correct"].get<bool>()) << p.dump();
}

// Under slip, seed 7529's blue can falls in lift and lies on its side with its tag facing away
// from the scene camera, which never finds it again. The expert used to wait at home for it
// until the time limit; its wrist camera now looks for it around where it fell
// (app/loop/fallen_object_search.hpp), finds it lying, and grasps it blind.
TEST_F(SimFaultsCli, TheWristCameraFindsAFallenObjectTheSceneCameraCannotSee) {
  const fs::path out = dir_ / "slip.json";
  const auto r = episode("expert", 7529, "slip=0.05", out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("the wrist camera found blue_can"));
  const json report = json::parse(std::ifstream(out));
  EXPECT_GE(report["episodes_detail"][0]["grasps_slipped"].get<int>(), 1);
  for (const json& p : report["episodes_detail"][0]["placed"]) EXPECT_TRUE(p["correct"].get<bool>()) << p.dump();
}

// Seed 7820: the can slips in transport, lands on its side with its tag away from the scene
// camera and rolls 0.25 m from where it fell, out of a tour around that point (the previous
// binary toured there, found nothing and timed out). The scene camera's view, compared with the
// first frame, shows where it went: the tour goes there and finds it.
TEST_F(SimFaultsCli, TheTourGoesWhereTheSceneChangedNotWhereTheCanFell) {
  const fs::path out = dir_ / "rolled.json";
  const auto r = episode("expert", 7820, "slip=0.05", out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("looking for blue_can with the wrist camera where the scene changed"));
  EXPECT_THAT(r.output, HasSubstr("the wrist camera found blue_can"));
  const json report = json::parse(std::ifstream(out));
  EXPECT_TRUE(report["episodes_detail"][0]["success"].get<bool>());
}

// The learned policy under slip. Seed 13019: the can falls from the gripper, twice, and the
// scene camera does not read its tag again; the wrist camera's tour finds it lying on its side.
// Seed 13468: the box falls into its bin in transport and a tour from home finds it there. The
// first versions of this recovery commanded zero speed on the tick the tour ended, and on the
// tick the episode did, jumps from the tour's speeds at 30 and 26 rad/s^2; the tour took the
// command before the stop of the tick it started in as its start, and its first command
// exceeded the limit by the homing move's last one (4.0002 rad/s^2 at 13111, the seed of this
// case until the target's window stayed where the gripper let go, which moved its pen's slip).
TEST_F(SimFaultsCli, TheLearnedPolicyLooksForAFallenObjectWithinTheLimits) {
  for (const auto& [seed, says] : {std::pair<int, const char*>{13019, "the wrist camera found tag 2, lying on its side"},
                                   std::pair<int, const char*>{13468, "tag 1 fell into its bin"}}) {
    const fs::path out = dir_ / ("learned_slip_" + std::to_string(seed) + ".json");
    const auto r = episode(learned(), seed, "slip=0.05", out);
    ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.output;
    EXPECT_THAT(r.output, HasSubstr(says)) << "seed " << seed;
    const json report = json::parse(std::ifstream(out));
    EXPECT_LE(report["worst_command"]["max_acceleration_rad_s2"].get<double>(), 4.0 + 1e-9) << "seed " << seed;
    EXPECT_LE(report["worst_command"]["max_speed_fraction"].get<double>(), 1.0) << "seed " << seed;
  }
}

// Seed 7551: the approach to the box loses its tag. The policy used to retry from the same
// estimate at once, and an object whose estimate was wrong had its three attempts spent within
// a second. Now the wrist camera looks for it around its last sighting first, finds it, and
// the skill places it.
TEST_F(SimFaultsCli, TheLearnedPolicyLooksAgainForATagItsApproachLost) {
  const fs::path out = dir_ / "learned_lost.json";
  const auto r = episode(learned(), 7551, "slip=0.05", out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("tag 1 lost in approach, looking for it with the wrist camera"));
  EXPECT_THAT(r.output, HasSubstr("the wrist camera found tag 1"));
  const json report = json::parse(std::ifstream(out));
  EXPECT_TRUE(report["episodes_detail"][0]["success"].get<bool>());
  EXPECT_GE(report["learned"]["tags_lost_looked_for"].get<int>(), 1);
  EXPECT_EQ(report["learned"]["objects_given_up"].get<int>(), 0);
  EXPECT_LE(report["worst_command"]["max_acceleration_rad_s2"].get<double>(), 4.0 + 1e-9);
  EXPECT_LE(report["worst_command"]["max_speed_fraction"].get<double>(), 1.0);
}

// Seed 13203: the box's grasp breaks as it is let go above its bin's wall, and the box comes
// to rest beside the bin; the policy had counted it placed (seed 7712 at slip=0.3 with the
// expert's approach pace did the same). The scene camera sees it there a second later, and the
// policy takes it again and places it.
TEST_F(SimFaultsCli, TheLearnedPolicyTakesAgainAnObjectThatCameToRestOutsideItsBin) {
  const fs::path out = dir_ / "learned_placed_again.json";
  const auto r = episode(learned(), 13203, "slip=0.05", out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("tag 1 came to rest outside every bin"));
  const json report = json::parse(std::ifstream(out));
  EXPECT_TRUE(report["episodes_detail"][0]["success"].get<bool>());
  EXPECT_EQ(report["learned"]["placed_taken_again"].get<int>(), 1);
  EXPECT_LE(report["worst_command"]["max_acceleration_rad_s2"].get<double>(), 4.0 + 1e-9);
}

// Fallen objects no camera reads again. Seed 13003: the box falls beside its bin with its tag
// on the table; the scene changed there, the tour finds nothing, and the policy used to approach
// the box's last sighting, lose it and tour again, three times. Now it grasps it blind where the
// scene changed and places everything. Seed 13215: the can falls from above its bin into it, its
// tag hidden; 30 s went on looking for it. Now it counts as placed, and the episode succeeds.
TEST_F(SimFaultsCli, TheLearnedPolicyGraspsBlindOrCountsInItsBinAnObjectNoCameraReads) {
  for (const auto& [seed, says, count] :
       {std::tuple<int, const char*, const char*>{13003, "tag 1 taken again, not seen again: blind where the scene changed",
                                                  "blind_where_scene_changed"},
        std::tuple<int, const char*, const char*>{13215, "tag 2 fell into its bin: dropped above it, not seen outside",
                                                  "unseen_fell_into_bin"}}) {
    const fs::path out = dir_ / ("learned_unseen_" + std::to_string(seed) + ".json");
    const auto r = episode(learned(), seed, "slip=0.05", out);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_THAT(r.output, HasSubstr(says)) << "seed " << seed;
    const json report = json::parse(std::ifstream(out));
    EXPECT_TRUE(report["episodes_detail"][0]["success"].get<bool>()) << "seed " << seed;
    EXPECT_EQ(report["learned"][count].get<int>(), 1) << "seed " << seed;
    EXPECT_LE(report["worst_command"]["max_acceleration_rad_s2"].get<double>(), 4.0 + 1e-9) << "seed " << seed;
  }
}

// Seed 13230: the CNN takes the can for a pen, 2.66 votes to 2.34 of 5, and the pen's grasp
// closes on nothing; the policy gave the can up after three such grasps. Now the first miss
// makes it a cylinder, which it places.
TEST_F(SimFaultsCli, TheLearnedPolicyTakesAgainAsTheRunnerUpClassAnObjectItsGraspMissed) {
  const fs::path out = dir_ / "learned_runner_up.json";
  const auto r = episode(learned(), 13230, "slip=0.05", out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("tag 2: the grasp as 'pen' missed; taken again as 'cylinder'"));
  const json report = json::parse(std::ifstream(out));
  EXPECT_TRUE(report["episodes_detail"][0]["success"].get<bool>());
  EXPECT_EQ(report["learned"]["taken_as_runner_up_class"].get<int>(), 1);
  EXPECT_EQ(report["learned"]["objects_given_up"].get<int>(), 0);
}

TEST_F(SimFaultsCli, ABadSpecIsRefusedWithItsRule) {
  const auto r = run_command(vbc() + " sim --scenario " + (dir_ / "short.yaml").string() +
                             " --policy expert --faults drop=1.5");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("--faults drop = 1.5. Violated constraint: a probability, 0 to 1"));
}

}  // namespace
}  // namespace vbc
