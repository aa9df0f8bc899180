#include "vbc/perception/scene_estimator.hpp"

#include <algorithm>
#include <limits>
#include <utility>

#include <visp3/core/vpException.h>
#include <visp3/core/vpPixelMeterConversion.h>
#include <visp3/vision/vpPose.h>

#include "vbc/perception/tag_pose.hpp"

namespace vbc::perception {
namespace {

const TagObservation* find(const std::vector<TagObservation>& tags, const TagMount& m) {
  for (const auto& t : tags) {
    if (t.family == m.family && t.id == m.id) return &t;
  }
  return nullptr;
}

}  // namespace

SceneEstimator::SceneEstimator(SceneRegistry registry, const vpCameraParameters& cam,
                               std::optional<vpHomogeneousMatrix> c_M_w)
    : registry_(std::move(registry)), cam_(cam), calibrated_c_M_w_(std::move(c_M_w)) {
  registry_.validate();
  check_camera_parameters(cam_);
}

SceneEstimate SceneEstimator::estimate(const std::vector<TagObservation>& tags) const {
  SceneEstimate out;
  if (registry_.world_tag) {
    if (const auto* w = find(tags, *registry_.world_tag)) {
      // t_M_o of the world tag is t_M_w.
      out.c_M_w = w->c_M_t * registry_.world_tag->t_M_o;
      out.world_tag_seen = true;
    }
  }
  if (!out.c_M_w && calibrated_c_M_w_) out.c_M_w = calibrated_c_M_w_;
  const std::optional<vpHomogeneousMatrix> w_M_c =
      out.c_M_w ? std::optional<vpHomogeneousMatrix>(out.c_M_w->inverse()) : std::nullopt;

  for (const auto& item : registry_.items) {
    std::vector<std::pair<const TagMount*, const TagObservation*>> seen;
    for (const auto& mount : item.tags) {
      if (const auto* obs = find(tags, mount)) seen.emplace_back(&mount, obs);
    }
    if (seen.empty()) continue;

    ItemEstimate est;
    est.name = item.name;
    est.kind = item.kind;
    est.class_name = item.class_name;
    est.tracked = true;
    // Initial estimate from the best-fitting tag; every corner in the item frame.
    double best_rms = std::numeric_limits<double>::infinity();
    std::vector<vpPoint> points;
    std::vector<vpImagePoint> pixels;
    for (const auto& [mount, obs] : seen) {
      est.tag_ids.push_back(obs->id);
      est.tracked = est.tracked && obs->tracked;
      if (obs->reprojection_rms_px < best_rms) {
        best_rms = obs->reprojection_rms_px;
        est.c_M_o = obs->c_M_t * mount->t_M_o;
      }
      const vpHomogeneousMatrix o_M_t = mount->t_M_o.inverse();
      const auto corners_t = tag_corner_points(mount->size_m);
      for (std::size_t k = 0; k < 4; ++k) {
        vpColVector t_P(4, 1.0);
        t_P[0] = corners_t[k].get_oX();
        t_P[1] = corners_t[k].get_oY();
        t_P[2] = corners_t[k].get_oZ();
        const vpColVector o_P = o_M_t * t_P;
        vpPoint p(o_P[0], o_P[1], o_P[2]);
        double x = 0.0, y = 0.0;
        vpPixelMeterConversion::convertPoint(cam_, obs->corners[k].get_u(), obs->corners[k].get_v(),
                                             x, y);
        p.set_x(x);
        p.set_y(y);
        points.push_back(p);
        pixels.push_back(obs->corners[k]);
      }
    }
    if (seen.size() > 1) {
      vpPose pose;
      for (const auto& p : points) pose.addPoint(p);
      vpHomogeneousMatrix refined = est.c_M_o;
      try {
        pose.computePose(vpPose::VIRTUAL_VS, refined);
        // Keep the refinement only if it fits better (VVS can wander on degenerate input).
        if (reprojection_rms_px(points, pixels, refined, cam_) <
            reprojection_rms_px(points, pixels, est.c_M_o, cam_)) {
          est.c_M_o = refined;
        }
      } catch (const vpException&) {
        // Keep the single-tag estimate.
      }
    }
    est.reprojection_rms_px = reprojection_rms_px(points, pixels, est.c_M_o, cam_);
    if (w_M_c) est.w_M_o = *w_M_c * est.c_M_o;
    out.items.push_back(std::move(est));
  }
  return out;
}

}  // namespace vbc::perception
