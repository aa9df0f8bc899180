#include "vbc/perception/tag_tracker.hpp"

#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <visp3/klt/vpKltOpencv.h>

namespace vbc::perception {
namespace {

constexpr int kMaxFeaturesPerTag = 60;
constexpr int kMinInliers = 8;
constexpr double kRansacThresholdPx = 1.5;

template <typename T>
[[noreturn]] void violated(const char* field, const T& value, const std::string& constraint) {
  std::ostringstream os;
  os << "TagTrackerConfig::" << field << " = " << value << ". Violated constraint: " << constraint;
  throw std::invalid_argument(os.str());
}

vpImagePoint mean_point(const std::array<vpImagePoint, 4>& c) {
  double u = 0.0, v = 0.0;
  for (const auto& p : c) {
    u += p.get_u() / 4.0;
    v += p.get_v() / 4.0;
  }
  vpImagePoint out;
  out.set_uv(u, v);
  return out;
}

}  // namespace

void TagTrackerConfig::validate() const {
  if (max_lost_frames < 0) violated("max_lost_frames", max_lost_frames, "max_lost_frames >= 0");
  if (klt_window_px < 5 || klt_window_px % 2 == 0) {
    violated("klt_window_px", klt_window_px, "odd and >= 5");
  }
  if (klt_pyramid_levels < 0 || klt_pyramid_levels > 6) {
    violated("klt_pyramid_levels", klt_pyramid_levels, "0 <= klt_pyramid_levels <= 6");
  }
  if (!(max_tracked_reprojection_px > 0.0)) {
    violated("max_tracked_reprojection_px", max_tracked_reprojection_px,
             "max_tracked_reprojection_px > 0");
  }
}

TagTracker::TagTracker(TagTrackerConfig config, std::optional<vpCameraParameters> cam,
                       TagSizeFn tag_size)
    : config_(config), cam_(std::move(cam)), tag_size_(std::move(tag_size)) {
  config_.validate();
  if (cam_) check_camera_parameters(*cam_);
}

void TagTracker::reset() {
  tracks_.clear();
  previous_image_.release();
}

std::optional<TagPose> TagTracker::pose_of(const TrackedTag& tag,
                                           const vpHomogeneousMatrix* previous) const {
  if (!cam_ || !tag_size_) return std::nullopt;
  const auto size = tag_size_(tag.family, tag.id);
  if (!size) return std::nullopt;
  try {
    return estimate_tag_pose(tag.corners, *cam_, *size, previous);
  } catch (const std::runtime_error&) {
    return std::nullopt;  // degenerate corners
  }
}

std::vector<std::optional<std::array<vpImagePoint, 4>>> TagTracker::follow(
    const cv::Mat& previous, const cv::Mat& current, const std::vector<std::size_t>& pending) const {
  // KLT features inside each tag (its bit corners and outer corners), tracked from the previous
  // frame; a RANSAC fit of their motion carries the tag's corners over. Tracking the four outer
  // corners alone fails under blur (they slide inwards) and under occlusion (one lost corner
  // loses the tag); tens of interior features survive both.
  std::vector<std::vector<cv::Point>> quads(pending.size());
  cv::Mat mask = cv::Mat::zeros(previous.size(), CV_8UC1);
  for (std::size_t n = 0; n < pending.size(); ++n) {
    const auto& c = tracks_[pending[n]].corners;
    const vpImagePoint m = mean_point(c);
    for (const auto& p : c) {
      // Grown by 15% so the outer corners fall inside the mask.
      quads[n].emplace_back(static_cast<int>(std::lround(m.get_u() + 1.15 * (p.get_u() - m.get_u()))),
                            static_cast<int>(std::lround(m.get_v() + 1.15 * (p.get_v() - m.get_v()))));
    }
    cv::fillConvexPoly(mask, quads[n], cv::Scalar(255));
  }
  vpKltOpencv klt;
  klt.setWindowSize(config_.klt_window_px);
  klt.setPyramidLevels(config_.klt_pyramid_levels);
  klt.setMaxFeatures(kMaxFeaturesPerTag * static_cast<int>(pending.size()));
  klt.setQuality(0.01);
  klt.setMinDistance(3.0);
  klt.setBlockSize(5);
  klt.initTracking(previous, mask);
  std::map<long, std::pair<std::size_t, cv::Point2f>> start;  // feature id -> (tag, position)
  {
    const auto features = klt.getFeatures();
    const auto ids = klt.getFeaturesId();
    for (std::size_t f = 0; f < features.size(); ++f) {
      for (std::size_t n = 0; n < quads.size(); ++n) {
        if (cv::pointPolygonTest(quads[n], features[f], false) >= 0) {
          start.emplace(ids[f], std::make_pair(n, features[f]));
          break;
        }
      }
    }
  }
  klt.track(current);
  std::vector<std::vector<cv::Point2f>> from(pending.size()), to(pending.size());
  const auto features = klt.getFeatures();
  const auto ids = klt.getFeaturesId();
  for (std::size_t f = 0; f < features.size(); ++f) {
    const auto it = start.find(ids[f]);
    if (it == start.end()) continue;
    from[it->second.first].push_back(it->second.second);
    to[it->second.first].push_back(features[f]);
  }

  std::vector<std::optional<std::array<vpImagePoint, 4>>> out(pending.size());
  for (std::size_t n = 0; n < pending.size(); ++n) {
    if (static_cast<int>(from[n].size()) < kMinInliers) continue;
    // Rotation and translation only: under blur, KLT features slide towards the dark side of
    // each edge and the fitted scale shrinks (a homography or similarity put 26 to 56 mm of
    // depth error on a 6 cm tag at 0.5 m, blur sigma 6 to 8 px). Over the few frames a tag is
    // tracked its image scale barely changes, so the scale is kept.
    cv::Mat inliers;
    const cv::Mat A =
        cv::estimateAffinePartial2D(from[n], to[n], inliers, cv::RANSAC, kRansacThresholdPx);
    if (A.empty() || cv::countNonZero(inliers) < kMinInliers) continue;
    const double scale = std::hypot(A.at<double>(0, 0), A.at<double>(1, 0));
    if (!(scale > 0.0)) continue;
    const double c = A.at<double>(0, 0) / scale, s = A.at<double>(1, 0) / scale;
    // The rigid motion that maps the inliers' centroid like A does.
    cv::Point2d from_mean(0, 0), to_mean(0, 0);
    int count = 0;
    for (std::size_t q = 0; q < from[n].size(); ++q) {
      if (!inliers.at<uchar>(static_cast<int>(q))) continue;
      from_mean += cv::Point2d(from[n][q]);
      to_mean += cv::Point2d(to[n][q]);
      ++count;
    }
    from_mean /= count;
    to_mean /= count;
    std::vector<cv::Point2d> moved;
    for (const auto& p : tracks_[pending[n]].corners) {
      const double du = p.get_u() - from_mean.x, dv = p.get_v() - from_mean.y;
      moved.emplace_back(to_mean.x + c * du - s * dv, to_mean.y + s * du + c * dv);
    }
    std::array<vpImagePoint, 4> result;
    bool inside = true;
    for (std::size_t c = 0; c < 4; ++c) {
      inside = inside && moved[c].x >= 0 && moved[c].y >= 0 && moved[c].x <= current.cols - 1 &&
               moved[c].y <= current.rows - 1;
      result[c].set_uv(moved[c].x, moved[c].y);
    }
    if (inside) out[n] = result;
  }
  return out;
}

TrackerFrame TagTracker::update(const vpImage<unsigned char>& image,
                                const std::vector<TagDetection>& detections) {
  if (image.getWidth() == 0 || image.getHeight() == 0) {
    throw std::invalid_argument("TagTracker::update: empty image");
  }
  const cv::Mat current(static_cast<int>(image.getHeight()), static_cast<int>(image.getWidth()),
                        CV_8UC1, const_cast<unsigned char*>(image.bitmap));
  if (!previous_image_.empty() && previous_image_.size() != current.size()) {
    throw std::invalid_argument("TagTracker::update: frame size changed from " +
                                std::to_string(previous_image_.cols) + "x" +
                                std::to_string(previous_image_.rows) + " to " +
                                std::to_string(current.cols) + "x" + std::to_string(current.rows));
  }

  TrackerFrame frame;
  std::vector<TrackedTag> next;
  std::vector<bool> matched(tracks_.size(), false);
  for (const auto& d : detections) {
    TrackedTag tag;
    tag.family = d.family;
    tag.id = d.id;
    tag.corners = d.corners;
    tag.center = d.center;
    const vpHomogeneousMatrix* previous = nullptr;
    for (std::size_t k = 0; k < tracks_.size(); ++k) {
      if (!matched[k] && tracks_[k].family == d.family && tracks_[k].id == d.id) {
        matched[k] = true;
        if (tracks_[k].pose) previous = &tracks_[k].pose->c_M_t;
        break;
      }
    }
    tag.pose = pose_of(tag, previous);
    next.push_back(std::move(tag));
  }

  // Undetected tracks: follow their corners with KLT from the previous frame.
  std::vector<std::size_t> pending;
  for (std::size_t k = 0; k < tracks_.size(); ++k) {
    if (matched[k]) continue;
    if (tracks_[k].frames_since_detection + 1 > config_.max_lost_frames ||
        previous_image_.empty()) {
      frame.lost.emplace_back(tracks_[k].family, tracks_[k].id);
    } else {
      pending.push_back(k);
    }
  }
  if (!pending.empty()) {
    const auto moved = follow(previous_image_, current, pending);
    for (std::size_t n = 0; n < pending.size(); ++n) {
      const TrackedTag& old = tracks_[pending[n]];
      bool ok = moved[n].has_value();
      TrackedTag tag = old;
      if (ok) {
        tag.corners = *moved[n];
        tag.center = mean_point(tag.corners);
        tag.tracked = true;
        tag.frames_since_detection = old.frames_since_detection + 1;
        if (old.pose) {
          tag.pose = pose_of(tag, &old.pose->c_M_t);
          ok = tag.pose && tag.pose->reprojection_rms_px <= config_.max_tracked_reprojection_px;
        } else {
          tag.pose = pose_of(tag, nullptr);
        }
      }
      if (ok) {
        next.push_back(std::move(tag));
      } else {
        frame.lost.emplace_back(old.family, old.id);
      }
    }
  }

  tracks_ = next;
  current.copyTo(previous_image_);  // the caller may reuse its buffer
  frame.tags = std::move(next);
  return frame;
}

}  // namespace vbc::perception
