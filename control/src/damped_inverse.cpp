#include "vbc/control/damped_inverse.hpp"

#include <algorithm>

#include <Eigen/Dense>

namespace vbc::control {

DampedInverse damped_pseudo_inverse(const vpMatrix& J, double threshold, double max_damping) {
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Map<const RowMajor> j(J.data, J.getRows(), J.getCols());
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(j, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();

  DampedInverse out;
  out.min_singular_value = s.size() > 0 ? s.minCoeff() : 0.0;
  double d2 = 0.0;
  if (out.min_singular_value < threshold && threshold > 0) {
    const double r = out.min_singular_value / threshold;
    d2 = (1.0 - r * r) * max_damping * max_damping;
  }
  out.damping = std::sqrt(d2);

  const double cutoff = (s.size() > 0 ? s.maxCoeff() : 0.0) * 1e-12;
  Eigen::VectorXd gain(s.size());
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    if (d2 > 0) {
      gain[i] = s[i] / (s[i] * s[i] + d2);
    } else {
      gain[i] = s[i] > cutoff ? 1.0 / s[i] : 0.0;
    }
  }
  const Eigen::MatrixXd inv = svd.matrixV() * gain.asDiagonal() * svd.matrixU().transpose();
  out.inverse.resize(static_cast<unsigned int>(inv.rows()), static_cast<unsigned int>(inv.cols()));
  for (Eigen::Index r = 0; r < inv.rows(); ++r) {
    for (Eigen::Index c = 0; c < inv.cols(); ++c) {
      out.inverse[static_cast<unsigned int>(r)][static_cast<unsigned int>(c)] = inv(r, c);
    }
  }
  return out;
}

}  // namespace vbc::control
