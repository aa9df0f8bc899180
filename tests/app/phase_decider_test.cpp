// PhaseDecider: the learned policy's phase from the CNN's filtered vote and the skill's status.

#include "vbc/app/loop/phase_decider.hpp"

#include <gtest/gtest.h>

namespace vbc::app {
namespace {

using control::Phase;
using control::SkillCommand;
using control::SkillStatus;

std::vector<float> vote(Phase p) {
  std::vector<float> v(control::kPhaseCount, 0.0f);
  v[static_cast<std::size_t>(p)] = 1.0f;
  return v;
}

SkillCommand command(Phase p, SkillStatus s) {
  SkillCommand c;
  c.phase = p;
  c.status = s;
  return c;
}

TEST(PhaseDecider, MovesOnWhenTheSkillIsDoneAndTheCnnAgrees) {
  PhaseDecider d;
  d.start_object();
  EXPECT_EQ(d.update(nullptr, false, 0.0).phase, Phase::kApproach);
  // The CNN votes pre_grasp already, but the skill is still running: no change.
  for (int i = 0; i < 7; ++i) d.observe(vote(Phase::kPreGrasp));
  EXPECT_EQ(d.cnn_phase(), Phase::kPreGrasp);
  const SkillCommand running = command(Phase::kApproach, SkillStatus::kRunning);
  EXPECT_EQ(d.update(&running, false, 0.1).change, PhaseChange::kNone);
  EXPECT_EQ(d.phase(), Phase::kApproach);
  // The skill reaches its goal: the CNN is past it, so the change is immediate.
  const SkillCommand done = command(Phase::kApproach, SkillStatus::kPhaseDone);
  const PhaseDecision next = d.update(&done, false, 0.2);
  EXPECT_EQ(next.change, PhaseChange::kCnn);
  EXPECT_EQ(next.phase, Phase::kPreGrasp);
  EXPECT_EQ(d.cnn_transitions(), 1);
  EXPECT_EQ(d.fallback_transitions(), 0);
  EXPECT_EQ(d.cnn_transitions(Phase::kApproach), 1);  // counted by the phase it left
  EXPECT_EQ(d.cnn_transitions(Phase::kPreGrasp), 0);
}

TEST(PhaseDecider, WithoutFallbackOnlyTheCnnMovesThePhaseOn) {
  PhaseDeciderConfig config;
  config.patience_s = 0.5;
  config.fallback = false;
  PhaseDecider d(config);
  d.start_object();
  const SkillCommand done = command(Phase::kApproach, SkillStatus::kPhaseDone);
  for (int i = 0; i < 7; ++i) d.observe(vote(Phase::kApproach));
  EXPECT_EQ(d.update(&done, false, 1.0).change, PhaseChange::kNone);
  // Far past the patience, the skill at its goal: still approach, no fallback counted.
  EXPECT_EQ(d.update(&done, false, 30.0).change, PhaseChange::kNone);
  EXPECT_EQ(d.fallback_transitions(), 0);
  for (int i = 0; i < 7; ++i) d.observe(vote(Phase::kPreGrasp));
  const PhaseDecision next = d.update(&done, false, 30.1);
  EXPECT_EQ(next.change, PhaseChange::kCnn);
  EXPECT_EQ(next.phase, Phase::kPreGrasp);
}

TEST(PhaseDecider, OneConfidentFrameAfterTheGoalMovesThePhaseOn) {
  PhaseDecider d;
  d.start_object();
  for (int i = 0; i < 7; ++i) d.observe(vote(Phase::kApproach));
  // Before the goal is reached a frame of the next phase is no evidence.
  d.observe(vote(Phase::kPreGrasp));
  const SkillCommand done = command(Phase::kApproach, SkillStatus::kPhaseDone);
  EXPECT_EQ(d.update(&done, false, 1.0).change, PhaseChange::kNone);
  EXPECT_EQ(d.cnn_phase(), Phase::kApproach) << "the window still votes approach";
  // After it: one frame with 60 % on the later phases (the window would need four).
  std::vector<float> p(control::kPhaseCount, 0.0f);
  p[static_cast<std::size_t>(Phase::kApproach)] = 0.4f;
  p[static_cast<std::size_t>(Phase::kPreGrasp)] = 0.35f;
  p[static_cast<std::size_t>(Phase::kDescend)] = 0.25f;
  d.observe(p);
  EXPECT_EQ(d.cnn_phase(), Phase::kApproach);
  const PhaseDecision next = d.update(&done, false, 1.1);
  EXPECT_EQ(next.change, PhaseChange::kCnn);
  EXPECT_EQ(next.phase, Phase::kPreGrasp);
  // A frame below the share does not: 40 % later.
  const SkillCommand pre_done = command(Phase::kPreGrasp, SkillStatus::kPhaseDone);
  EXPECT_EQ(d.update(&pre_done, false, 1.2).change, PhaseChange::kNone);
  std::vector<float> q(control::kPhaseCount, 0.0f);
  q[static_cast<std::size_t>(Phase::kPreGrasp)] = 0.6f;
  q[static_cast<std::size_t>(Phase::kDescend)] = 0.4f;
  d.observe(q);
  EXPECT_EQ(d.update(&pre_done, false, 1.3).change, PhaseChange::kNone);
}

TEST(PhaseDecider, FallsBackToTheSkillAfterThePatience) {
  PhaseDeciderConfig config;
  config.patience_s = 0.5;
  PhaseDecider d(config);
  d.start_object();
  const SkillCommand done = command(Phase::kApproach, SkillStatus::kPhaseDone);
  // The CNN keeps voting approach: the skill's completion decides after 0.5 s.
  for (int i = 0; i < 7; ++i) d.observe(vote(Phase::kApproach));
  EXPECT_EQ(d.update(&done, false, 1.0).change, PhaseChange::kNone);
  EXPECT_EQ(d.update(&done, false, 1.4).change, PhaseChange::kNone);
  const PhaseDecision next = d.update(&done, false, 1.5);
  EXPECT_EQ(next.change, PhaseChange::kFallback);
  EXPECT_EQ(next.phase, Phase::kPreGrasp);
  // The filter, left behind, was moved to pre_grasp: a majority for descend moves it on.
  EXPECT_EQ(d.cnn_phase(), Phase::kPreGrasp);
  for (int i = 0; i < 4; ++i) d.observe(vote(Phase::kDescend));
  EXPECT_EQ(d.cnn_phase(), Phase::kDescend);
  EXPECT_EQ(d.fallback_transitions(), 1);
  EXPECT_EQ(d.fallback_transitions(Phase::kApproach), 1);
  EXPECT_EQ(d.cnn_transitions(Phase::kApproach), 0);
}

TEST(PhaseDecider, ALatchedGoalStaysReachedAndAStaleCommandIsIgnored) {
  PhaseDecider d;
  d.start_object();
  // A command of another phase (the previous one) says nothing about this one.
  const SkillCommand stale = command(Phase::kRetreat, SkillStatus::kPhaseDone);
  EXPECT_EQ(d.update(&stale, false, 0.0).change, PhaseChange::kNone);
  const SkillCommand done = command(Phase::kApproach, SkillStatus::kPhaseDone);
  const SkillCommand running = command(Phase::kApproach, SkillStatus::kRunning);
  d.update(&done, false, 1.0);
  // The servo drifts out of tolerance again: the goal was reached, the patience still counts.
  EXPECT_EQ(d.update(&running, false, 1.2).change, PhaseChange::kNone);
  EXPECT_EQ(d.update(&running, false, 1.5).change, PhaseChange::kFallback);
}

TEST(PhaseDecider, ADropInTransportRetriesFromApproachAndThenGivesUp) {
  PhaseDeciderConfig config;
  config.max_attempts = 2;
  PhaseDecider d(config);
  d.start_object();
  // Walk to transport by the fallback.
  double t = 0;
  for (Phase p = Phase::kApproach; p != Phase::kTransport; p = *control::next_phase(p)) {
    const SkillCommand done = command(p, SkillStatus::kPhaseDone);
    const bool held = p == Phase::kLift;
    d.update(&done, held, t);
    t += 1.0;
    ASSERT_EQ(d.update(&done, held, t).phase, *control::next_phase(p));
  }
  const SkillCommand carrying = command(Phase::kTransport, SkillStatus::kRunning);
  const PhaseDecision dropped = d.update(&carrying, false, t);
  EXPECT_EQ(dropped.change, PhaseChange::kRetry);
  EXPECT_EQ(dropped.phase, Phase::kApproach);
  EXPECT_TRUE(dropped.restart_skill);
  EXPECT_EQ(d.cnn_phase(), Phase::kApproach);
  // The second attempt fails: with max_attempts 2 the object is given up.
  const SkillCommand failed = command(Phase::kApproach, SkillStatus::kFailed);
  const PhaseDecision over = d.update(&failed, false, t + 1);
  EXPECT_TRUE(over.object_failed);
}

TEST(PhaseDecider, ASlipDuringPlaceReleasesAndRetreatEndsTheObject) {
  PhaseDecider d;
  d.start_object();
  double t = 0;
  for (Phase p = Phase::kApproach; p != Phase::kPlace; p = *control::next_phase(p)) {
    const SkillCommand done = command(p, SkillStatus::kPhaseDone);
    const bool held = p == Phase::kLift || p == Phase::kTransport;
    d.update(&done, held, t);
    t += 1.0;
    d.update(&done, held, t);
  }
  ASSERT_EQ(d.phase(), Phase::kPlace);
  const SkillCommand placing = command(Phase::kPlace, SkillStatus::kRunning);
  EXPECT_EQ(d.update(&placing, false, t).change, PhaseChange::kRelease);
  EXPECT_EQ(d.phase(), Phase::kRelease);
  const SkillCommand released = command(Phase::kRelease, SkillStatus::kPhaseDone);
  d.update(&released, false, t);
  EXPECT_EQ(d.update(&released, false, t + 1).phase, Phase::kRetreat);
  // After retreat the CNN's vote wraps to approach: that ends the object at once.
  for (int i = 0; i < 4; ++i) d.observe(vote(Phase::kApproach));
  const SkillCommand up = command(Phase::kRetreat, SkillStatus::kPhaseDone);
  const PhaseDecision end = d.update(&up, false, t + 1.1);
  EXPECT_TRUE(end.object_done);
  EXPECT_EQ(end.change, PhaseChange::kCnn);
}

TEST(PhaseDecider, BadConfigIsRefused) {
  PhaseDeciderConfig config;
  config.patience_s = -1;
  EXPECT_THROW(PhaseDecider{config}, std::invalid_argument);
  config = {};
  config.max_attempts = 0;
  EXPECT_THROW(PhaseDecider{config}, std::invalid_argument);
}

// Walks a decider through the CNN-confirmed phases up to `target` (each goal reached with the
// CNN already voting the next phase), then holds the skill at `target`'s goal.
PhaseDecider decider_at(Phase target) {
  PhaseDecider d;
  d.start_object();
  double t = 0;
  for (Phase p = Phase::kApproach; p != target; p = *control::next_phase(p)) {
    const SkillCommand done = command(p, SkillStatus::kPhaseDone);
    d.update(&done, p >= Phase::kLift && p <= Phase::kPlace, t);
    for (int i = 0; i < 7; ++i) d.observe(vote(*control::next_phase(p)));
    EXPECT_EQ(d.update(&done, p >= Phase::kLift && p <= Phase::kPlace, t + 0.1).change, PhaseChange::kCnn);
    t += 1;
  }
  EXPECT_EQ(d.phase(), target);
  return d;
}

TEST(PhaseDecider, OnceTheObjectIsLetGoTheNextApproachCountsAsLater) {
  // At release's goal, a frame that sees the next object's approach ends release.
  PhaseDecider release = decider_at(Phase::kRelease);
  const SkillCommand released = command(Phase::kRelease, SkillStatus::kPhaseDone);
  EXPECT_EQ(release.update(&released, false, 20.0).change, PhaseChange::kNone);
  release.observe(vote(Phase::kApproach));
  const PhaseDecision next = release.update(&released, false, 20.1);
  EXPECT_EQ(next.change, PhaseChange::kCnn);
  EXPECT_EQ(next.phase, Phase::kRetreat);
  EXPECT_EQ(release.cnn_transitions(Phase::kRelease), 1);

  // While the object is still held over the bin, approach is no evidence: place waits for the
  // fallback.
  PhaseDecider place = decider_at(Phase::kPlace);
  const SkillCommand placed = command(Phase::kPlace, SkillStatus::kPhaseDone);
  EXPECT_EQ(place.update(&placed, true, 20.0).change, PhaseChange::kNone);
  for (int i = 0; i < 7; ++i) place.observe(vote(Phase::kApproach));
  EXPECT_EQ(place.update(&placed, true, 20.1).change, PhaseChange::kNone);
  EXPECT_EQ(place.update(&placed, true, 20.5).change, PhaseChange::kFallback);
}

}  // namespace
}  // namespace vbc::app
