#include "vbc/perception/pose_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>
#include <visp3/core/vpThetaUVector.h>

namespace vbc::perception {
namespace {

double rotation_angle(const vpRotationMatrix& a, const vpRotationMatrix& b) {
  return vpThetaUVector(a.t() * b).getTheta();
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

vpHomogeneousMatrix mean_pose(const std::vector<vpHomogeneousMatrix>& poses) {
  if (poses.empty()) throw std::invalid_argument("mean_pose: no poses");
  Eigen::Matrix3d r_sum = Eigen::Matrix3d::Zero();
  Eigen::Vector3d t_sum = Eigen::Vector3d::Zero();
  for (const auto& p : poses) {
    for (unsigned i = 0; i < 3; ++i) {
      t_sum[i] += p[i][3];
      for (unsigned j = 0; j < 3; ++j) r_sum(i, j) += p[i][j];
    }
  }
  // Project the summed rotations back onto SO(3).
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(r_sum, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  const Eigen::Matrix3d r = svd.matrixU() * d * svd.matrixV().transpose();
  vpHomogeneousMatrix mean;
  for (unsigned i = 0; i < 3; ++i) {
    mean[i][3] = t_sum[i] / static_cast<double>(poses.size());
    for (unsigned j = 0; j < 3; ++j) mean[i][j] = r(i, j);
  }
  return mean;
}

RobustPoseMean robust_mean_pose(const std::vector<vpHomogeneousMatrix>& poses,
                                const OutlierGates& gates) {
  if (poses.empty()) throw std::invalid_argument("robust_mean_pose: no poses");
  RobustPoseMean out;
  auto distances = [&](const vpHomogeneousMatrix& ref) {
    out.translation_error_m.clear();
    out.rotation_error_rad.clear();
    for (const auto& p : poses) {
      out.translation_error_m.push_back((p.getTranslationVector() - ref.getTranslationVector()).frobeniusNorm());
      out.rotation_error_rad.push_back(rotation_angle(ref.getRotationMatrix(), p.getRotationMatrix()));
    }
  };
  // Seed with the pose whose summed distance to the others is smallest (a medoid), which a
  // minority of outliers cannot drag.
  std::size_t medoid = 0;
  double best = INFINITY;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    distances(poses[i]);
    double score = 0;
    for (std::size_t j = 0; j < poses.size(); ++j) {
      score += out.translation_error_m[j] / gates.min_translation_m +
               out.rotation_error_rad[j] / gates.min_rotation_rad;
    }
    if (score < best) best = score, medoid = i;
  }
  vpHomogeneousMatrix ref = poses[medoid];
  for (int pass = 0; pass < 2; ++pass) {
    distances(ref);
    const double t_gate = std::clamp(gates.k * median(out.translation_error_m),
                                     gates.min_translation_m, gates.max_translation_m);
    const double r_gate = std::clamp(gates.k * median(out.rotation_error_rad),
                                     gates.min_rotation_rad, gates.max_rotation_rad);
    std::vector<vpHomogeneousMatrix> kept;
    out.inlier.assign(poses.size(), false);
    for (std::size_t i = 0; i < poses.size(); ++i) {
      if (out.translation_error_m[i] <= t_gate && out.rotation_error_rad[i] <= r_gate) {
        out.inlier[i] = true;
        kept.push_back(poses[i]);
      }
    }
    if (kept.empty()) kept.push_back(poses[medoid]), out.inlier[medoid] = true;
    ref = mean_pose(kept);
    out.inlier_count = kept.size();
  }
  out.mean = ref;
  distances(ref);
  double st = 0, sr = 0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (!out.inlier[i]) continue;
    st += out.translation_error_m[i] * out.translation_error_m[i];
    sr += out.rotation_error_rad[i] * out.rotation_error_rad[i];
  }
  out.translation_std_m = std::sqrt(st / static_cast<double>(out.inlier_count));
  out.rotation_std_rad = std::sqrt(sr / static_cast<double>(out.inlier_count));
  return out;
}

}  // namespace vbc::perception
