// The episode runner with the scripted policy on sort3, and with a policy that does nothing
// (the judge must fail it): success is decided from where the objects really are.

#include <gtest/gtest.h>

#include "vbc/app/io/scene_sampling.hpp"
#include "vbc/app/loop/episode_runner.hpp"
#include "vbc/app/loop/scripted_policy.hpp"

namespace vbc::app {
namespace {

Scenario sort3() { return load_scenario(std::string(VBC_ASSETS_DIR) + "/scenarios/sort3.yaml"); }

class Idle : public Policy {
 public:
  std::string name() const override { return "idle"; }
  bool uses_ground_truth() const override { return false; }
  bool uses_images() const override { return false; }
  void reset(const Scenario&, std::uint64_t) override { ticks_ = 0; }
  Action act(const Observation& obs) override {
    ++ticks_;
    EXPECT_EQ(obs.truth, nullptr);  // not given to a policy that does not ask for it
    Action a;
    a.qdot = vpColVector(unsigned(obs.arm->dof()), 0.0);
    return a;
  }
  int ticks_ = 0;
};

TEST(EpisodeRunner, IdlePolicyFailsAtTheTimeLimit) {
  Scenario s = sort3();
  s.time_limit = 1.0;
  EpisodeRunner runner(s);
  Idle idle;
  const EpisodeResult r = runner.run(idle, 3);
  EXPECT_FALSE(r.success);
  EXPECT_TRUE(r.timed_out);
  EXPECT_EQ(idle.ticks_, 30);  // 30 Hz for 1 s
  ASSERT_EQ(r.placed.size(), 3u);
  for (const Placement& p : r.placed) {
    EXPECT_TRUE(p.bin.empty()) << p.object;
    EXPECT_FALSE(p.correct);
    EXPECT_GT(p.error_m, 0.2);  // still on the table, far from its bin
  }
}

// A stalled simulation ends the episode as a failure (not a time-out), without throwing, so
// a long evaluation goes on with the next seed.
TEST(EpisodeRunner, StalledPhysicsEndsTheEpisodeAsAFailure) {
  Scenario s = sort3();
  s.time_limit = 1.0;
  s.sim.max_steps_per_call = 2;
  EpisodeRunner runner(s);
  Idle idle;
  const EpisodeResult r = runner.run(idle, 3);
  EXPECT_TRUE(r.stalled);
  EXPECT_NE(r.stall.find("stalled"), std::string::npos) << r.stall;
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(idle.ticks_, 1);  // the first step stalled
}

// A policy that reports the class it decided for each tag id has it judged against the scene
// (which it does not see): two of sort3's objects named, one rightly, one wrongly, and a tag
// no object carries: 2 judged, 1 correct.
class Classifying : public Idle {
 public:
  nlohmann::json episode_stats() const override { return {{"mine", {{"classified", classified}}}}; }
  nlohmann::json classified;
};

TEST(EpisodeRunner, TheClassesAPolicyDecidedAreJudgedAgainstTheScene) {
  Scenario s = sort3();
  s.time_limit = 0.1;
  const sim::SimConfig cell = sample_episode(s, 3);
  ASSERT_GE(cell.objects.size(), 2u);
  const std::string wrong = cell.objects[1].class_name == "box" ? "pen" : "box";
  Classifying policy;
  policy.classified = {{std::to_string(cell.objects[0].tag.id), cell.objects[0].class_name},
                       {std::to_string(cell.objects[1].tag.id), wrong},
                       {"999", "box"}};
  EpisodeRunner runner(s);
  const EpisodeResult r = runner.run(policy, 3);
  ASSERT_TRUE(r.policy_stats.contains("mine")) << r.policy_stats.dump();
  EXPECT_FALSE(r.policy_stats["mine"].contains("classified"));
  EXPECT_EQ(r.policy_stats["mine"]["objects_classified"], 2);
  EXPECT_EQ(r.policy_stats["mine"]["objects_classified_correctly"], 1);
}

TEST(EpisodeRunner, SeedsDrawDifferentButRepeatableEpisodes) {
  const Scenario s = sort3();
  const sim::SimConfig a = sample_episode(s, 5), b = sample_episode(s, 5), c = sample_episode(s, 6);
  EXPECT_EQ(a.objects[0].w_M_o[0][3], b.objects[0].w_M_o[0][3]);
  EXPECT_NE(a.objects[0].w_M_o[0][3], c.objects[0].w_M_o[0][3]);
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_GE(a.objects[i].w_M_o[0][3], s.regions[i].x_min);
    EXPECT_LE(a.objects[i].w_M_o[0][3], s.regions[i].x_max);
  }
}

TEST(EpisodeRunner, ScriptedPolicySortsOneEpisode) {
  EpisodeRunner runner(sort3());
  ScriptedPolicy policy;
  const EpisodeResult r = runner.run(policy, 0);
  EXPECT_TRUE(r.success);
  EXPECT_FALSE(r.timed_out);
  EXPECT_TRUE(r.arm_clear);
  for (const Placement& p : r.placed) {
    EXPECT_TRUE(p.correct) << p.object << " ended in '" << p.bin << "'";
    EXPECT_LT(p.error_m, 0.08) << p.object;
  }
}

}  // namespace
}  // namespace vbc::app
