#include "vbc/perception/tag_bundle_calibration.hpp"

#include <cmath>
#include <set>
#include <stdexcept>

#include <Eigen/Dense>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>
#include <visp3/core/vpMeterPixelConversion.h>
#include <visp3/core/vpPoseVector.h>

#include "vbc/perception/pose_statistics.hpp"
#include "vbc/perception/tag_pose.hpp"

namespace vbc::perception {
namespace {

struct Observation {
  std::size_t image;  // index into the used images
  int tag;
  std::array<vpImagePoint, 4> corners;
};

vpHomogeneousMatrix pose_from(const double* p) {
  return vpHomogeneousMatrix(p[0], p[1], p[2], p[3], p[4], p[5]);
}
void pose_to(const vpHomogeneousMatrix& m, double* p) {
  const vpPoseVector v(m);
  for (unsigned i = 0; i < 6; ++i) p[i] = v[i];
}

// Residuals of all corners for parameters [c_M_m of each image | m_M_t of each non-master tag],
// in the functor form of Eigen's (minpack) LevenbergMarquardt and NumericalDiff.
struct BundleFunctor {
  using Scalar = double;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;

  BundleFunctor(const std::vector<Observation>& obs, const std::map<int, int>& tag_slot,
                std::size_t images, const vpCameraParameters& cam, double tag_size)
      : inputs_(static_cast<int>(6 * (images + tag_slot.size()))),
        values_(static_cast<int>(8 * obs.size())),
        obs_(obs), tag_slot_(tag_slot), images_(images), cam_(cam),
        corners_(tag_corner_points(tag_size)) {}

  int inputs() const { return inputs_; }
  int values() const { return values_; }

  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& f) const {
    for (std::size_t k = 0; k < obs_.size(); ++k) {
      const auto& o = obs_[k];
      vpHomogeneousMatrix c_M_t = pose_from(x.data() + 6 * o.image);
      const auto slot = tag_slot_.find(o.tag);
      if (slot != tag_slot_.end()) {
        c_M_t = c_M_t * pose_from(x.data() + 6 * (images_ + static_cast<std::size_t>(slot->second)));
      }
      for (std::size_t j = 0; j < 4; ++j) {
        vpPoint p = corners_[j];
        p.track(c_M_t);
        double u = 0, v = 0;
        vpMeterPixelConversion::convertPoint(cam_, p.get_x(), p.get_y(), u, v);
        f[static_cast<Eigen::Index>(8 * k + 2 * j)] = u - o.corners[j].get_u();
        f[static_cast<Eigen::Index>(8 * k + 2 * j + 1)] = v - o.corners[j].get_v();
      }
    }
    return 0;
  }

  int inputs_, values_;
  const std::vector<Observation>& obs_;
  const std::map<int, int>& tag_slot_;
  std::size_t images_;
  vpCameraParameters cam_;
  std::array<vpPoint, 4> corners_;
};

}  // namespace

TagBundleResult calibrate_tag_bundle(const std::vector<std::vector<TagDetection>>& detections,
                                     const vpCameraParameters& cam, double tag_size_m,
                                     int master_id) {
  // Per image, each tag's pose in the camera.
  std::vector<std::map<int, std::pair<vpHomogeneousMatrix, std::array<vpImagePoint, 4>>>> seen;
  std::set<int> ids;
  for (const auto& image : detections) {
    seen.emplace_back();
    for (const auto& d : image) {
      try {
        seen.back()[d.id] = {estimate_tag_pose(d.corners, cam, tag_size_m).c_M_t, d.corners};
        ids.insert(d.id);
      } catch (const std::runtime_error&) {
        // A degenerate detection carries no pose; leave it out.
      }
    }
  }
  if (!ids.count(master_id)) {
    throw std::runtime_error("master tag " + std::to_string(master_id) + " is seen in no image");
  }
  if (ids.size() < 2) throw std::runtime_error("a bundle needs at least 2 tags; only the master is seen");

  // Chain tags to the master, breadth first: a tag joins when an image sees it with a tag
  // already placed; its pose is the robust mean over all such images.
  TagBundleResult r;
  r.master_id = master_id;
  r.m_M_t[master_id] = vpHomogeneousMatrix();
  bool grew = true;
  while (grew && r.m_M_t.size() < ids.size()) {
    grew = false;
    for (int id : ids) {
      if (r.m_M_t.count(id)) continue;
      std::vector<vpHomogeneousMatrix> estimates;
      for (const auto& image : seen) {
        const auto t = image.find(id);
        if (t == image.end()) continue;
        for (const auto& [ref, ref_pose] : image) {
          const auto placed = r.m_M_t.find(ref);
          if (placed == r.m_M_t.end()) continue;
          estimates.push_back(placed->second * ref_pose.first.inverse() * t->second.first);
        }
      }
      if (estimates.empty()) continue;
      r.m_M_t[id] = robust_mean_pose(estimates).mean;
      grew = true;
    }
  }
  for (int id : ids) {
    if (!r.m_M_t.count(id)) {
      throw std::runtime_error("tag " + std::to_string(id) + " is never seen together with the master tag " +
                               std::to_string(master_id) + " or a tag linked to it");
    }
  }

  // Observations and initial camera poses of the images that see the bundle.
  std::vector<Observation> obs;
  std::vector<vpHomogeneousMatrix> c_M_m0;
  for (const auto& image : seen) {
    if (image.empty()) continue;
    std::vector<vpHomogeneousMatrix> estimates;
    for (const auto& [id, pose] : image) estimates.push_back(pose.first * r.m_M_t[id].inverse());
    const std::size_t index = c_M_m0.size();
    c_M_m0.push_back(robust_mean_pose(estimates).mean);
    for (const auto& [id, pose] : image) {
      obs.push_back({index, id, pose.second});
      ++r.views_per_tag[id];
    }
  }
  std::map<int, int> tag_slot;
  for (const auto& [id, pose] : r.m_M_t) {
    if (id != master_id) tag_slot.emplace(id, static_cast<int>(tag_slot.size()));
  }

  Eigen::VectorXd x(static_cast<Eigen::Index>(6 * (c_M_m0.size() + tag_slot.size())));
  for (std::size_t i = 0; i < c_M_m0.size(); ++i) pose_to(c_M_m0[i], x.data() + 6 * i);
  for (const auto& [id, slot] : tag_slot) pose_to(r.m_M_t[id], x.data() + 6 * (c_M_m0.size() + static_cast<std::size_t>(slot)));

  BundleFunctor functor(obs, tag_slot, c_M_m0.size(), cam, tag_size_m);
  Eigen::VectorXd f(functor.values());
  functor(x, f);
  const auto n_corners = static_cast<double>(4 * obs.size());
  r.initial_rms_px = std::sqrt(f.squaredNorm() / n_corners);

  Eigen::NumericalDiff<BundleFunctor> numeric(functor);
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<BundleFunctor>> lm(numeric);
  lm.parameters.maxfev = 200 * (static_cast<int>(x.size()) + 1);
  lm.minimize(x);
  functor(x, f);
  r.rms_px = std::sqrt(f.squaredNorm() / n_corners);

  for (std::size_t i = 0; i < c_M_m0.size(); ++i) r.c_M_m.push_back(pose_from(x.data() + 6 * i));
  for (const auto& [id, slot] : tag_slot) {
    r.m_M_t[id] = pose_from(x.data() + 6 * (c_M_m0.size() + static_cast<std::size_t>(slot)));
  }
  return r;
}

}  // namespace vbc::perception
