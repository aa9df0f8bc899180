// Fault specs and the per-episode injector: parsing and its errors, determinism by seed, the
// rates each fault is drawn at, and what each does to an image, a pose or the arm's joints.

#include "vbc/app/loop/faults.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <visp3/core/vpThetaUVector.h>

#include "vbc/app/loop/noisy_encoders.hpp"

namespace vbc::app {
namespace {

using ::testing::HasSubstr;

std::string parse_error(const std::string& text) {
  try {
    FaultSpec::parse(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(FaultSpec, ParsesEachFaultAndNone) {
  const FaultSpec f = FaultSpec::parse("drop=0.1,blur=3,noise=4,occlusion=0.2,occlusion_s=0.5,latency=2,"
                                       "encoder=0.001,slip=0.05,drift=0.01");
  EXPECT_DOUBLE_EQ(f.drop, 0.1);
  EXPECT_DOUBLE_EQ(f.blur_px, 3);
  EXPECT_DOUBLE_EQ(f.noise, 4);
  EXPECT_DOUBLE_EQ(f.occlusion, 0.2);
  EXPECT_DOUBLE_EQ(f.occlusion_s, 0.5);
  EXPECT_EQ(f.latency, 2);
  EXPECT_DOUBLE_EQ(f.encoder, 0.001);
  EXPECT_DOUBLE_EQ(f.slip, 0.05);
  EXPECT_DOUBLE_EQ(f.drift, 0.01);
  EXPECT_TRUE(f.any());
  EXPECT_TRUE(f.touches_pixels());
  EXPECT_FALSE(FaultSpec::parse("").any());
  EXPECT_FALSE(FaultSpec::parse("none").any());
  EXPECT_FALSE(FaultSpec::parse("encoder=0.001").touches_pixels());
  EXPECT_EQ(FaultSpec::parse("slip=0.5").to_json().at("slip"), 0.5);
}

TEST(FaultSpec, EachBadItemNamesFieldValueAndRule) {
  EXPECT_EQ(parse_error("drop=2"), "--faults drop = 2. Violated constraint: a probability, 0 to 1");
  EXPECT_THAT(parse_error("latency=1.5"), HasSubstr("whole ticks"));
  EXPECT_THAT(parse_error("noise=-1"), HasSubstr("finite and >= 0"));
  EXPECT_THAT(parse_error("drop=abc"), HasSubstr("a number"));
  EXPECT_THAT(parse_error("drop"), HasSubstr("name=value"));
  EXPECT_THAT(parse_error("rain=1"), HasSubstr("one of drop, blur"));
  EXPECT_THAT(parse_error("occlusion_s=0"), HasSubstr("> 0"));
}

TEST(FaultInjector, TheSameSeedDrawsTheSameFaults) {
  const FaultSpec f = FaultSpec::parse("drop=0.3,encoder=0.01,slip=1");
  FaultInjector a(f, 42, 2, 60), b(f, 42, 2, 60), c(f, 43, 2, 60);
  int differ = 0;
  for (int k = 0; k < 200; ++k) {
    const bool da = a.drop_frame();
    EXPECT_EQ(da, b.drop_frame());
    differ += da != c.drop_frame();
    EXPECT_EQ((a.encoder_noise(6) - b.encoder_noise(6)).frobeniusNorm(), 0.0);
    c.encoder_noise(6);
    EXPECT_EQ(a.slip(0.1), b.slip(0.1));
    c.slip(0.1);
  }
  EXPECT_GT(differ, 0);
  EXPECT_EQ((a.drift(30).getTranslationVector() - b.drift(30).getTranslationVector()).frobeniusNorm(), 0.0);
}

TEST(FaultInjector, DropsAndSlipsAtTheirRates) {
  FaultInjector drop(FaultSpec::parse("drop=0.1"), 7, 1, 60);
  int lost = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) lost += drop.drop_frame();
  EXPECT_NEAR(lost / double(n), 0.1, 0.007);  // 3.3 binomial sigmas
  // A rate of 0.6 per second held, in ticks of 1/30 s: 1 - exp(-0.02) per tick.
  FaultInjector slip(FaultSpec::parse("slip=0.6"), 7, 1, 60);
  int slips = 0;
  for (int k = 0; k < n; ++k) slips += slip.slip(1.0 / 30);
  EXPECT_NEAR(slips / double(n), 1 - std::exp(-0.02), 0.0033);
  FaultInjector none(FaultSpec{}, 7, 1, 60);
  for (int k = 0; k < 100; ++k) {
    EXPECT_FALSE(none.drop_frame());
    EXPECT_FALSE(none.slip(1.0));
  }
  EXPECT_EQ(none.encoder_noise(6).frobeniusNorm(), 0.0);
}

TEST(FaultInjector, LatencyHandsOnTheImageOfKTicksAgo) {
  FaultInjector f(FaultSpec::parse("latency=2"), 1, 2, 60);
  for (int k = 0; k < 6; ++k) {
    const cv::Mat now(2, 2, CV_8UC3, cv::Scalar::all(k));
    const cv::Mat seen = f.delayed(1, now);
    if (k < 2) {
      EXPECT_TRUE(seen.empty()) << k;
    } else {
      ASSERT_FALSE(seen.empty()) << k;
      EXPECT_EQ(seen.at<cv::Vec3b>(0, 0)[0], k - 2);
    }
  }
  // Another camera has its own queue.
  EXPECT_TRUE(f.delayed(0, cv::Mat(2, 2, CV_8UC3)).empty());
}

TEST(FaultInjector, TheSceneCameraDriftsToItsLevelByTheTimeLimit) {
  FaultInjector f(FaultSpec::parse("drift=0.02"), 5, 1, 40);
  const vpHomogeneousMatrix start = f.drift(0), half = f.drift(20), end = f.drift(40), after = f.drift(80);
  EXPECT_LT(start.getTranslationVector().frobeniusNorm(), 1e-12);
  EXPECT_NEAR(vpThetaUVector(end.getRotationMatrix()).getTheta(), 0.02, 1e-9);
  EXPECT_NEAR(vpThetaUVector(half.getRotationMatrix()).getTheta(), 0.01, 1e-9);
  EXPECT_NEAR(end.getTranslationVector().frobeniusNorm(), 0.02, 2e-4);  // the exponential map's coupling
  EXPECT_EQ((after.getTranslationVector() - end.getTranslationVector()).frobeniusNorm(), 0.0);
}

TEST(FaultInjector, AnOcclusionBurstCoversOneTagForItsLength) {
  // 1000 bursts per second: one starts at once; it lasts occlusion_s.
  FaultInjector f(FaultSpec::parse("occlusion=1000,occlusion_s=0.5"), 3, 1, 60);
  const std::vector<cv::Rect> tags = {cv::Rect(10, 10, 20, 20), cv::Rect(60, 10, 20, 20)};
  int covered_tag = -1;
  for (double t : {0.1, 0.3, 0.55}) {
    cv::Mat image(50, 100, CV_8UC3, cv::Scalar::all(200));
    f.degrade(image, tags, t);
    int covered = 0;
    for (std::size_t k = 0; k < tags.size(); ++k) {
      if (cv::mean(image(tags[k]))[0] == 40) {
        ++covered;
        if (covered_tag < 0) covered_tag = int(k);
        EXPECT_EQ(int(k), covered_tag) << "the same tag for the whole burst, t = " << t;
      } else {
        EXPECT_EQ(cv::mean(image(tags[k]))[0], 200) << t;
      }
    }
    EXPECT_EQ(covered, 1) << t;
  }
}

TEST(FaultInjector, BlurSpreadsAnEdgeAndNoiseHasItsSigma) {
  FaultInjector blur(FaultSpec::parse("blur=7"), 9, 1, 60);
  // A dark square in a bright frame: edges in both directions, so any blur direction
  // leaves grey levels between the two, and keeps the mean.
  cv::Mat edge(60, 60, CV_8UC3, cv::Scalar::all(200));
  edge(cv::Rect(20, 20, 20, 20)).setTo(cv::Scalar::all(0));
  cv::Mat blurred = edge.clone();
  blur.degrade(blurred, {}, 0);
  std::vector<cv::Mat> ch;
  cv::split(blurred, ch);
  EXPECT_GT(cv::countNonZero((ch[0] > 20) & (ch[0] < 180)), 40);
  EXPECT_EQ(cv::countNonZero((edge.reshape(1) > 20) & (edge.reshape(1) < 180)), 0);
  EXPECT_NEAR(cv::mean(blurred)[0], cv::mean(edge)[0], 1.0);
  FaultInjector noise(FaultSpec::parse("noise=5"), 9, 1, 60);
  cv::Mat grey(200, 200, CV_8UC3, cv::Scalar::all(128)), noisy = grey.clone();
  noise.degrade(noisy, {}, 0);
  cv::Mat diff;
  noisy.convertTo(diff, CV_32F);
  diff -= cv::Scalar::all(128);
  cv::Scalar mean, sd;
  cv::meanStdDev(diff.reshape(1), mean, sd);
  EXPECT_NEAR(sd[0], 5.0, 0.1);
  EXPECT_NEAR(mean[0], 0.0, 0.1);
}

// An arm whose only joint turns the flange about its own z axis.
class TurntableArm : public sim::ArmInterface {
 public:
  std::size_t dof() const override { return 1; }
  vpColVector q() const override { return vpColVector(1, q_); }
  vpColVector qdot() const override { return vpColVector(1, 0.0); }
  const sim::JointLimits& limits() const override { return limits_; }
  vpHomogeneousMatrix b_M_e() const override { return vpHomogeneousMatrix(0.1, 0.2, 0.3, 0, 0, q_); }
  vpMatrix e_J_e() const override {
    vpMatrix J(6, 1, 0.0);
    J[5][0] = 1;
    return J;
  }
  vpHomogeneousMatrix e_M_c() const override { return vpHomogeneousMatrix(); }
  double gripper_opening() const override { return 0; }
  double gripper_max_opening() const override { return 0.08; }
  bool holding() const override { return false; }
  sim::CommandStatus command(const vpColVector& qdot, double) override {
    last_ = qdot;
    return sim::CommandStatus::kOk;
  }
  double q_ = 0.4;
  vpColVector last_;
  sim::JointLimits limits_;
};

TEST(NoisyEncoders, ThePolicySeesTheArmAtTheOffsetJoints) {
  TurntableArm arm;
  NoisyEncoders noisy(arm);
  noisy.set_offsets(vpColVector(1, 0.003));
  EXPECT_DOUBLE_EQ(noisy.q()[0], 0.403);
  // About z, the twist of the offset is exact: the pose at q + dq.
  const vpHomogeneousMatrix expected(0.1, 0.2, 0.3, 0, 0, 0.403);
  const vpHomogeneousMatrix got = noisy.b_M_e();
  for (unsigned r = 0; r < 3; ++r) {
    for (unsigned c = 0; c < 4; ++c) EXPECT_NEAR(got[r][c], expected[r][c], 1e-12) << r << c;
  }
  // Commands reach the real arm unchanged.
  noisy.command(vpColVector(1, 0.2), 0.05);
  EXPECT_DOUBLE_EQ(arm.last_[0], 0.2);
}

}  // namespace
}  // namespace vbc::app
