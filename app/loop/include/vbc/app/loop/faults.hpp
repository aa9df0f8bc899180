#pragma once
/// @file
/// Faults injected into the closed loop (`vbc sim --faults SPEC`), drawn from the episode's
/// seed: dropped camera frames, motion blur, image noise, bursts of tag occlusion, camera
/// latency, joint encoder noise, gripper slip and a drift of the scene camera's pose. The
/// policies are not told; they must notice and recover.

#include <cstdint>
#include <deque>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpHomogeneousMatrix.h>

namespace vbc::app {

/// Fault levels; 0 everywhere = no fault.
struct FaultSpec {
  double drop = 0;       ///< probability that a camera frame is lost (0 to 1)
  double blur_px = 0;    ///< length of a linear motion blur, random direction per frame [px]
  double noise = 0;      ///< extra Gaussian pixel noise, sigma in grey levels
  double occlusion = 0;  ///< bursts per second in which one tag is covered in every image
  double occlusion_s = 1.0;  ///< length of each burst [s]
  int latency = 0;       ///< the policy sees each camera's image of this many ticks ago
  double encoder = 0;    ///< joint encoder noise, sigma [rad], fresh each tick
  double slip = 0;       ///< probability per second of holding that the grasp breaks
  double drift = 0;      ///< scene camera drift by the time limit: this many m and rad

  /// "name=value,...": drop, blur, noise, occlusion, occlusion_s, latency, encoder, slip,
  /// drift; "none" or "" = no fault.
  /// @throws std::invalid_argument naming the field, the value and the rule.
  static FaultSpec parse(const std::string& text);
  bool any() const;
  /// Whether a fault edits pixels (then images are rendered whole).
  bool touches_pixels() const { return blur_px > 0 || noise > 0 || occlusion > 0 || latency > 0; }
  nlohmann::json to_json() const;
};

/// One episode's faults, drawn from its seed (the same seed gives the same faults).
class FaultInjector {
 public:
  FaultInjector(const FaultSpec& spec, std::uint64_t seed, std::size_t cameras, double time_limit_s);

  const FaultSpec& spec() const { return spec_; }
  /// Whether camera `camera`'s frame of this tick is lost.
  bool drop_frame();
  /// Blur and noise, and the covered tag while a burst lasts (`tag_boxes`: each tag's box in
  /// this image, by tag; the burst covers one of them, the same one for its whole length).
  void degrade(cv::Mat& image, const std::vector<cv::Rect>& tag_boxes, double t);
  /// The image the policy gets now from camera `camera`: the one of `latency` ticks ago
  /// (empty until there is one).
  cv::Mat delayed(std::size_t camera, const cv::Mat& image);
  /// Encoder noise for `dof` joints, fresh each call.
  vpColVector encoder_noise(std::size_t dof);
  /// Whether a held grasp breaks during this tick of `dt` seconds.
  bool slip(double dt);
  /// The drifted scene camera's pose relative to its nominal one at time `t`.
  vpHomogeneousMatrix drift(double t) const;

 private:
  FaultSpec spec_;
  std::mt19937_64 rng_;
  std::vector<std::deque<cv::Mat>> queue_;  ///< per camera, for the latency
  double burst_end_ = -1, next_burst_ = 0;
  std::size_t burst_tag_ = 0;
  vpColVector drift_axis_, drift_dir_;
  double time_limit_;
};

}  // namespace vbc::app
