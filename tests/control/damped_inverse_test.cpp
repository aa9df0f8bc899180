#include "vbc/control/damped_inverse.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace vbc::control {
namespace {

vpMatrix random_matrix(std::mt19937& rng, unsigned int r, unsigned int c) {
  std::normal_distribution<double> n(0, 1);
  vpMatrix m(r, c);
  for (unsigned int i = 0; i < r; ++i)
    for (unsigned int j = 0; j < c; ++j) m[i][j] = n(rng);
  return m;
}

TEST(DampedInverse, EqualsViSPPseudoInverseAboveTheThreshold) {
  std::mt19937 rng(1);
  for (auto [r, c] : {std::pair{8u, 6u}, std::pair{6u, 6u}, std::pair{6u, 7u}}) {
    const vpMatrix J = random_matrix(rng, r, c);
    const DampedInverse d = damped_pseudo_inverse(J, 1e-3, 0.05);
    ASSERT_EQ(d.damping, 0.0);
    const vpMatrix ref = J.pseudoInverse();
    ASSERT_EQ(d.inverse.getRows(), c);
    ASSERT_EQ(d.inverse.getCols(), r);
    EXPECT_LT((d.inverse - ref).frobeniusNorm(), 1e-10);
    vpColVector sv;
    vpMatrix tmp;
    J.pseudoInverse(tmp, sv);
    EXPECT_NEAR(d.min_singular_value, sv.getMinValue(), 1e-10);
  }
}

TEST(DampedInverse, BoundedAndContinuousThroughASingularity) {
  // J = U diag(1, 0.8, 0.6, 0.5, 0.3, s) V^T with s swept from 0.1 through 0 to 0.1.
  std::mt19937 rng(2);
  vpMatrix U, V;
  vpColVector w;
  vpMatrix A = random_matrix(rng, 6, 6);
  A.svd(w, V);  // A becomes U
  U = A;
  const double threshold = 0.05, max_damping = 0.05;
  vpMatrix prev;
  for (int k = -100; k <= 100; ++k) {
    const double s = 0.1 * std::fabs(k) / 100.0;
    vpMatrix S(6, 6, 0.0);
    const double sv[6] = {1, 0.8, 0.6, 0.5, 0.3, s};
    for (int i = 0; i < 6; ++i) S[i][i] = sv[i];
    const vpMatrix J = U * S * V.t();
    const DampedInverse d = damped_pseudo_inverse(J, threshold, max_damping);
    // At the threshold itself (k = +-50) the rounding of J's SVD decides, and it differs
    // between BLAS implementations (OpenBLAS gives 0.05 - 1e-17).
    if (std::fabs(s - threshold) > 1e-9) EXPECT_EQ(d.damping > 0, s < threshold) << s;
    // Spectral norm bounded by max(1 / threshold, 1 / (2 max_damping)).
    vpMatrix inv = d.inverse;
    vpColVector g;
    vpMatrix Vt;
    inv.svd(g, Vt);
    EXPECT_LE(g.getMaxValue(), std::max(1.0 / threshold, 1.0 / (2 * max_damping)) + 1e-9) << s;
    if (prev.getRows() > 0) {
      EXPECT_LT((d.inverse - prev).frobeniusNorm(), 1.5) << s;
    }
    prev = d.inverse;
  }
  // The undamped pseudo-inverse at s = 1e-9 is what the damping prevents.
  vpMatrix S(6, 6, 0.0);
  const double sv[6] = {1, 0.8, 0.6, 0.5, 0.3, 1e-9};
  for (int i = 0; i < 6; ++i) S[i][i] = sv[i];
  const vpMatrix J = U * S * V.t();
  EXPECT_GT(J.pseudoInverse(1e-12).frobeniusNorm(), 1e8);
  EXPECT_LT(damped_pseudo_inverse(J, threshold, max_damping).inverse.frobeniusNorm(), 20.0);
}

}  // namespace
}  // namespace vbc::control
