#include "vbc/policy/phase_filter.hpp"

#include <random>

#include <gtest/gtest.h>

namespace vbc::policy {
namespace {

constexpr std::size_t kPhases = 9;

std::vector<float> one_hot(std::size_t i) {
  std::vector<float> p(kPhases, 0.0f);
  p[i] = 1.0f;
  return p;
}

// A demonstration's true phases: `frames` frames of each phase, `cycles` objects in a row.
std::vector<std::size_t> true_phases(int frames, int cycles) {
  std::vector<std::size_t> out;
  for (int c = 0; c < cycles; ++c) {
    for (std::size_t p = 0; p < kPhases; ++p) out.insert(out.end(), static_cast<std::size_t>(frames), p);
  }
  return out;
}

TEST(PhaseFilter, FollowsCleanPredictionsWithABoundedDelayAndWraps) {
  PhaseFilter filter(kPhases);
  const auto truth = true_phases(20, 2);
  std::size_t worst_delay = 0, delay = 0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const auto out = filter.update(one_hot(truth[k]));
    delay = out == truth[k] ? 0 : delay + 1;
    worst_delay = std::max(worst_delay, delay);
  }
  // A majority of a 7-frame window: the switch comes on the 4th frame of the new phase.
  EXPECT_EQ(worst_delay, 3u);
  EXPECT_EQ(filter.phase(), kPhases - 1);
}

TEST(PhaseFilter, NoisyPredictionsNeverSkipOrGoBackAPhase) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> u(0, 1);
  std::uniform_int_distribution<std::size_t> any(0, kPhases - 1);
  PhaseFilter filter(kPhases);
  const auto truth = true_phases(25, 3);
  std::size_t previous = 0, mismatches = 0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    // 30 % of frames are misclassified as a random phase.
    const auto out = filter.update(one_hot(u(rng) < 0.3f ? any(rng) : truth[k]));
    EXPECT_TRUE(out == previous || out == (previous + 1) % kPhases) << "frame " << k;
    previous = out;
    mismatches += out != truth[k];
  }
  // Only the switching delays differ from the truth: a few frames per phase.
  EXPECT_LT(mismatches, truth.size() / 5);
  EXPECT_EQ(filter.phase(), kPhases - 1);
}

// A phase the classifier never shows (the grasp, 0.4 s, on recorded video): the strict order
// waits in the one before it for ever; max_skip 1 moves on to the phase after it, as soon as
// that one has its majority, and never further than one beyond the next.
TEST(PhaseFilter, MaxSkipPassesAPhaseTheClassifierNeverShows) {
  std::vector<std::size_t> truth;
  for (std::size_t p = 0; p < kPhases; ++p) {
    if (p != 3) truth.insert(truth.end(), 20, p);
  }
  PhaseFilter strict(kPhases);
  PhaseFilterConfig skip_one;
  skip_one.max_skip = 1;
  PhaseFilter skipping(kPhases, skip_one);
  std::size_t previous = 0, worst_delay = 0, delay = 0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    strict.update(one_hot(truth[k]));
    const auto out = skipping.update(one_hot(truth[k]));
    EXPECT_TRUE(out == previous || out == previous + 1 || (previous == 2 && out == 4)) << "frame " << k;
    previous = out;
    delay = out == truth[k] ? 0 : delay + 1;
    worst_delay = std::max(worst_delay, delay);
  }
  EXPECT_EQ(strict.phase(), 2u);
  EXPECT_EQ(skipping.phase(), kPhases - 1);
  EXPECT_EQ(worst_delay, 3u);  // the same majority as a step to the next phase

  // Two phases missing is beyond max_skip 1: it waits, as the strict order does.
  PhaseFilter two_missing(kPhases, skip_one);
  for (std::size_t p : {0, 1, 2, 5, 6}) {
    for (int f = 0; f < 20; ++f) two_missing.update(one_hot(p));
  }
  EXPECT_EQ(two_missing.phase(), 2u);
  PhaseFilterConfig bad;
  bad.max_skip = -1;
  EXPECT_THROW(PhaseFilter(kPhases, bad), std::invalid_argument);
}

TEST(PhaseFilter, BadInputIsNoVote) {
  PhaseFilter filter(kPhases);
  for (int i = 0; i < 10; ++i) filter.update(one_hot(1));
  ASSERT_EQ(filter.phase(), 1u);
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(filter.update({NAN, 1, 0}), 1u);
    EXPECT_EQ(filter.update(std::vector<float>(kPhases, -1.0f)), 1u);
  }
  filter.reset();
  EXPECT_EQ(filter.phase(), 0u);
  EXPECT_THROW(PhaseFilter(0), std::invalid_argument);
  PhaseFilterConfig bad;
  bad.window = 0;
  EXPECT_THROW(PhaseFilter(kPhases, bad), std::invalid_argument);
}

TEST(PhaseFilter, ResetToAPhaseRestartsTheVoteThere) {
  PhaseFilter filter(kPhases);
  for (int i = 0; i < 10; ++i) filter.update(one_hot(1));
  filter.reset(4);
  EXPECT_EQ(filter.phase(), 4u);
  EXPECT_EQ(filter.frames_in_phase(), 0u);
  // The old votes are gone: phase 5 needs its own majority, and 1 is never taken back.
  for (int i = 0; i < 3; ++i) EXPECT_EQ(filter.update(one_hot(5)), 4u);
  EXPECT_EQ(filter.update(one_hot(5)), 5u);
  EXPECT_THROW(filter.reset(kPhases), std::out_of_range);
  EXPECT_EQ(filter.phase(), 5u);
}

TEST(PhaseFilter, UnorderedModeIsTheWindowedVote) {
  PhaseFilterConfig config;
  config.ordered = false;
  PhaseFilter filter(kPhases, config);
  for (int i = 0; i < 7; ++i) filter.update(one_hot(5));
  EXPECT_EQ(filter.phase(), 5u);  // jumps straight to phase 5
}

}  // namespace
}  // namespace vbc::policy
