// The phases of a whole demonstration decoded in the handling order, against the
// demonstration that generated the action head's probabilities.

#include "vbc/app/video/phase_segmentation.hpp"

#include <cstdlib>
#include <random>

#include <gtest/gtest.h>

namespace vbc::app {
namespace {

constexpr std::size_t kPhases = 9;
constexpr int kFrames = 12;  // per phase

using Sequence = std::vector<std::optional<std::vector<float>>>;

std::vector<float> mostly(std::size_t phase, float p, std::size_t other) {
  std::vector<float> v(kPhases, (1.0f - p) / float(kPhases));
  v[phase] += p * 0.8f;
  v[other] += p * 0.2f;
  return v;
}

// Objects handled in `order`, each through every phase for kFrames frames. The handled
// object's window shows its phase (a fifth of its frames some other phase); an idle object's
// window shows an approach, or now and then a pre-grasp (a tall idle can looks like one).
// `hidden`: a phase of one object its window never shows (its frames show the phase before).
struct Demo {
  std::vector<Sequence> windows;
  std::vector<std::vector<int>> truth_first;  // [object][phase] first frame
};

Demo demonstration(const std::vector<std::size_t>& order, std::size_t objects, int hidden_object = -1,
                   std::size_t hidden_phase = 3, bool windows_missing = false) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0, 1);
  std::uniform_int_distribution<std::size_t> any(0, kPhases - 1);
  Demo d;
  d.windows.assign(objects, {});
  d.truth_first.assign(objects, std::vector<int>(kPhases, -1));
  int frame = 0;
  for (std::size_t j : order) {
    for (std::size_t p = 0; p < kPhases; ++p) {
      d.truth_first[j][p] = frame;
      for (int f = 0; f < kFrames; ++f, ++frame) {
        for (std::size_t k = 0; k < objects; ++k) {
          if (k != j) {
            d.windows[k].push_back(mostly(u(rng) < 0.3f ? 1 : 0, 0.9f, 1));
            continue;
          }
          std::size_t shown = u(rng) < 0.2f ? any(rng) : p;
          const bool hides = int(j) == hidden_object;
          if (hides && shown == hidden_phase) shown = hidden_phase - 1;
          std::vector<float> v = mostly(shown, 0.9f, hides && shown + 1 == hidden_phase ? shown : (shown + 1) % kPhases);
          if (hides) v[hidden_phase] = 0;  // no mass at all: the head never names it
          const bool missing = windows_missing && p >= 4 && p <= 6 && f % 2 == 0;  // the tracker lost it now and then
          d.windows[k].push_back(missing ? std::nullopt : std::optional(v));
        }
      }
    }
  }
  return d;
}

TEST(PhaseSegmentation, FollowsTheHandledObjectAndLeavesTheIdleOnesInNoPhase) {
  const std::vector<std::size_t> order = {2, 0, 1};
  const Demo d = demonstration(order, 3, -1, 3, true);
  const auto frames = segment_phases(d.windows, order, kPhases);
  ASSERT_EQ(frames.size(), std::size_t(3 * kPhases * kFrames));
  const auto first = first_frames(frames, 3, kPhases);
  for (std::size_t k = 0; k < 3; ++k) {
    for (std::size_t p = 0; p < kPhases; ++p) {
      EXPECT_NEAR(first[k][p], d.truth_first[k][p], 3) << "object " << k << " phase " << p;
    }
  }
  // Each frame belongs to the object handled then: the idle objects' windows (an approach, a
  // pre-grasp now and then) do not take the labelling over.
  int wrong_object = 0;
  for (std::size_t t = 0; t < frames.size(); ++t) {
    wrong_object += frames[t].object != int(order[t / (kPhases * kFrames)]);
  }
  EXPECT_LE(wrong_object, 6);  // a few frames at each hand-over
}

TEST(PhaseSegmentation, SkipsAPhaseTheHeadNeverShowsAtACost) {
  const std::vector<std::size_t> order = {0, 1};
  const Demo d = demonstration(order, 2, /*hidden_object=*/0, /*hidden_phase=*/3);
  const auto first = first_frames(segment_phases(d.windows, order, kPhases), 2, kPhases);
  EXPECT_EQ(first[0][3], -1);                        // never shown: skipped
  EXPECT_NEAR(first[0][4], d.truth_first[0][4], 3);  // and the phase after it found
  EXPECT_NEAR(first[1][3], d.truth_first[1][3], 3);  // the other object's grasp is there

  PhaseSegmentationConfig no_skip;
  no_skip.max_skip = 0;
  const auto strict = first_frames(segment_phases(d.windows, order, kPhases, no_skip), 2, kPhases);
  EXPECT_GE(strict[0][3], 0);  // without skips the chain passes through it anyway
}

TEST(PhaseSegmentation, AnObjectOutsideTheOrderIsInNoPhase) {
  const std::vector<std::size_t> order = {1};
  const Demo d = demonstration(order, 2);
  const auto frames = segment_phases(d.windows, order, kPhases);
  for (const SegmentedFrame& f : frames) EXPECT_EQ(f.object, 1);
  EXPECT_TRUE(segment_phases(d.windows, {}, kPhases).front().object == -1);
}

TEST(PhaseSegmentation, BadInputIsNamed) {
  const Demo d = demonstration({0}, 1);
  EXPECT_THROW(segment_phases(d.windows, {1}, kPhases), std::invalid_argument);
  EXPECT_THROW(segment_phases(d.windows, {0, 0}, kPhases), std::invalid_argument);
  EXPECT_THROW(segment_phases(d.windows, {0}, kPhases - 1), std::invalid_argument);
  PhaseSegmentationConfig bad;
  bad.skip_cost = 1;
  EXPECT_THROW(segment_phases(d.windows, {0}, kPhases, bad), std::invalid_argument);
  bad = {};
  bad.reference_phase = int(kPhases);
  EXPECT_THROW(segment_phases(d.windows, {0}, kPhases, bad), std::invalid_argument);
}

}  // namespace
}  // namespace vbc::app
