#include "corner_refinement.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace vbc::perception::internal {
namespace {

constexpr double kMinBitPx = 3.0;        // smaller bits: keep libapriltag's corners
constexpr double kMaxHalfProfilePx = 2.0;  // wider profiles pick up blur and ink halos
constexpr double kProfileStepPx = 0.25;
constexpr int kMaxSamplesPerEdge = 32;
constexpr int kMinSamplesPerEdge = 6;
constexpr double kMinContrast = 20.0;    // grey levels between the black and white sides
constexpr double kMaxCornerShiftPx = 1.0;

// Bilinear grey value at (u, v), ViSP convention (pixel centres at integers); NaN outside.
double bilinear(const vpImage<unsigned char>& I, double u, double v) {
  const double fu = std::floor(u), fv = std::floor(v);
  const int j = static_cast<int>(fu), i = static_cast<int>(fv);
  if (i < 0 || j < 0 || i + 1 >= static_cast<int>(I.getHeight()) ||
      j + 1 >= static_cast<int>(I.getWidth())) {
    return std::nan("");
  }
  const double a = u - fu, b = v - fv;
  const unsigned char* r0 = I[static_cast<unsigned>(i)] + j;
  const unsigned char* r1 = I[static_cast<unsigned>(i + 1)] + j;
  return (1 - b) * ((1 - a) * r0[0] + a * r0[1]) + b * ((1 - a) * r1[0] + a * r1[1]);
}

}  // namespace

bool refine_tag_corners(const vpImage<unsigned char>& image, std::array<vpImagePoint, 4>& corners,
                        int black_bits) {
  double edge = 0.0, cu = 0.0, cv = 0.0;
  for (std::size_t k = 0; k < 4; ++k) {
    edge += vpImagePoint::distance(corners[k], corners[(k + 1) % 4]) / 4.0;
    cu += corners[k].get_u() / 4.0;
    cv += corners[k].get_v() / 4.0;
  }
  const double bit = edge / black_bits;
  if (!(bit >= kMinBitPx)) return false;
  // Stay within the black border (inside) and the white border (outside): half a bit each way.
  const double r = std::min(0.5 * bit, kMaxHalfProfilePx);
  const int steps = static_cast<int>(std::ceil(2.0 * r / kProfileStepPx));
  const double h = 2.0 * r / steps;

  std::array<cv::Vec4f, 4> lines;
  std::vector<cv::Point2f> points;
  for (std::size_t k = 0; k < 4; ++k) {
    const double au = corners[k].get_u(), av = corners[k].get_v();
    const double bu = corners[(k + 1) % 4].get_u(), bv = corners[(k + 1) % 4].get_v();
    const double length = std::hypot(bu - au, bv - av);
    const double du = (bu - au) / length, dv = (bv - av) / length;
    double nu = -dv, nv = du;  // outward normal, towards the white border
    if (nu * (0.5 * (au + bu) - cu) + nv * (0.5 * (av + bv) - cv) < 0) {
      nu = -nu;
      nv = -nv;
    }
    points.clear();
    const int samples = std::clamp(static_cast<int>(0.7 * length), kMinSamplesPerEdge,
                                   kMaxSamplesPerEdge);
    for (int s = 0; s < samples; ++s) {
      // The middle 70% of the edge: near the corners the profile crosses the other edge.
      const double t = length * (0.15 + 0.7 * (s + 0.5) / samples);
      const double pu = au + t * du, pv = av + t * dv;
      const double dark = bilinear(image, pu - r * nu, pv - r * nv);
      const double bright = bilinear(image, pu + r * nu, pv + r * nv);
      if (!(bright - dark > kMinContrast)) continue;
      // Area method: for a step at offset e, the normalised profile integrates to r - e over
      // [-r, r] (exact for a pixel-box-filtered step, unlike a threshold crossing).
      double area = 0.0;
      bool inside = true;
      for (int q = 0; q < steps && inside; ++q) {
        const double o = -r + (q + 0.5) * h;
        const double value = bilinear(image, pu + o * nu, pv + o * nv);
        inside = !std::isnan(value);
        area += (value - dark) / (bright - dark) * h;
      }
      if (!inside) continue;
      const double e = r - area;
      points.emplace_back(static_cast<float>(pu + e * nu), static_cast<float>(pv + e * nv));
    }
    if (static_cast<int>(points.size()) < kMinSamplesPerEdge) return false;
    cv::fitLine(points, lines[k], cv::DIST_L2, 0, 0.01, 0.01);
  }

  std::array<vpImagePoint, 4> refined;
  for (std::size_t k = 0; k < 4; ++k) {
    // Corner k joins the edge (k-1 -> k) and the edge (k -> k+1).
    const cv::Vec4f& l1 = lines[(k + 3) % 4];
    const cv::Vec4f& l2 = lines[k];
    const double det = -l1[0] * l2[1] + l2[0] * l1[1];
    if (std::abs(det) < 1e-6) return false;
    const double rx = l2[2] - l1[2], ry = l2[3] - l1[3];
    const double t = (-rx * l2[1] + l2[0] * ry) / det;
    refined[k].set_uv(l1[2] + t * l1[0], l1[3] + t * l1[1]);
    if (!(vpImagePoint::distance(refined[k], corners[k]) <= kMaxCornerShiftPx)) return false;
  }
  corners = refined;
  return true;
}

}  // namespace vbc::perception::internal
