#include "vbc/app/loop/lying_object.hpp"

#include <algorithm>
#include <cmath>

#include "vbc/app/loop/servo_driver.hpp"

namespace vbc::app {

std::optional<LyingGrasp> lying_grasp(const sim::ObjectConfig& object, const perception::TagPose& pose,
                                      const vpHomogeneousMatrix& w_M_c) {
  if (object.shape == sim::ObjectShape::kSphere) return std::nullopt;
  const std::array<double, 3> e = sim::half_extents(object);
  // A box most likely lies on one of its larger sides: its smaller half width is the height.
  // A pen lies along its x whatever it does; rolled about it, its tag faces sideways, and its
  // smaller half width (its radius) is the height too.
  const double lying_half_width = object.shape == sim::ObjectShape::kCylinder ? e[0] : std::min(e[0], e[1]);
  vpHomogeneousMatrix w_M_t = w_M_c * pose.c_M_t;
  if (pose.has_alternative) {
    const vpHomogeneousMatrix other = w_M_c * pose.alternative_c_M_t;
    if (std::fabs(other[2][2]) < std::fabs(w_M_t[2][2])) w_M_t = other;  // nearer the horizontal
  }
  const double upright_top = 2 * e[2];
  if (!(w_M_t[2][3] < 0.5 * (upright_top + lying_half_width))) return std::nullopt;
  const double nx = w_M_t[0][2], ny = w_M_t[1][2];
  const double horizontal = std::hypot(nx, ny);
  if (horizontal < std::sqrt(0.5)) return std::nullopt;  // normal more than 45 deg off the horizontal
  const double ux = nx / horizontal, uy = ny / horizontal;  // the tag's outward normal, level
  // The centre: the tag's face is half the object's height (its z) from it, along the normal.
  const double cx = w_M_t[0][3] - e[2] * ux, cy = w_M_t[1][3] - e[2] * uy;
  LyingGrasp g;
  g.top_above_centre = lying_half_width;
  // A can's pads close across its diameter, perpendicular to its axis (the normal); a box's
  // across the faces the normal leaves through.
  const bool across_axis = object.shape == sim::ObjectShape::kCylinder;
  const double yaw = std::atan2(uy, ux) + (across_axis ? M_PI / 2 : 0.0);
  // The centre rests half the width above the table, the top a full width.
  g.w_M_top = vpHomogeneousMatrix(cx, cy, 2 * lying_half_width, 0, 0, yaw);
  if (across_axis) {
    g.half_extents = {e[0], e[2], e[0]};
  } else {
    g.half_extents = {e[2], std::max(e[0], e[1]), lying_half_width};
  }
  return g;
}

std::optional<LyingGrasp> unseen_grasp(const sim::ObjectConfig& object, const vpTranslationVector& w_point,
                                       double yaw) {
  if (object.shape == sim::ObjectShape::kPen) return std::nullopt;
  const std::array<double, 3> e = sim::half_extents(object);
  LyingGrasp g;
  switch (object.shape) {
    case sim::ObjectShape::kBox:
      // On a larger side: its smallest size is the height; either of the others may be across.
      g.top_above_centre = std::min({e[0], e[1], e[2]});
      g.half_extents = {std::max({e[0], e[1], e[2]}), std::max({e[0], e[1], e[2]}), g.top_above_centre};
      break;
    case sim::ObjectShape::kCylinder:
      g.top_above_centre = e[2];  // on its end
      g.half_extents = e;
      break;
    default:  // a sphere
      g.top_above_centre = e[0];
      g.half_extents = e;
      break;
  }
  g.w_M_top = vpHomogeneousMatrix(w_point[0], w_point[1], 2 * g.top_above_centre, 0, 0, yaw);
  return g;
}

double unseen_grasp_yaw(const vpTranslationVector& w_point, const vpTranslationVector& w_base,
                        const std::vector<sim::BinConfig>& bins, const std::vector<vpHomogeneousMatrix>& w_M_bins,
                        double near_wall) {
  double best = near_wall;
  std::optional<double> along_wall;
  for (std::size_t i = 0; i < bins.size() && i < w_M_bins.size(); ++i) {
    const vpHomogeneousMatrix k_M_p = w_M_bins[i].inverse() * vpHomogeneousMatrix(w_point, vpRotationMatrix());
    const double bin_yaw = std::atan2(w_M_bins[i][1][0], w_M_bins[i][0][0]);
    for (int axis = 0; axis < 2; ++axis) {
      const double outer = 0.5 * bins[i].inner_size[static_cast<std::size_t>(axis)] + bins[i].wall_thickness;
      const double across = std::fabs(k_M_p[static_cast<unsigned>(axis)][3]);  // toward the walls normal to `axis`
      const double along = std::fabs(k_M_p[static_cast<unsigned>(1 - axis)][3]);
      if (along > outer) continue;  // beyond the wall's ends
      const double gap = across - outer;  // from the wall's outer face, outward
      if (gap > -bins[i].wall_thickness && gap < best) {
        best = gap;
        // The wall runs along the bin's other axis: the pads close along it.
        along_wall = bin_yaw + (axis == 0 ? M_PI / 2 : 0.0);
      }
    }
  }
  if (along_wall) return *along_wall;
  return std::atan2(w_point[1] - w_base[1], w_point[0] - w_base[0]);
}

control::SkillTask lying_pick_place_task(const LyingGrasp& grasp, const sim::BinConfig& bin,
                                         const vpHomogeneousMatrix& k_M_slot) {
  control::SkillTask task;
  task.blind = true;
  task.grasp_height = -grasp.top_above_centre;
  task.grasp_yaw = 0.0;  // the virtual tag's x is the pads' axis already
  task.grasp_offset = 0.0;
  task.place_height = grasp.top_above_centre + 0.01;
  task.held_half_extents = grasp.half_extents;
  task.tag_M_place = bin_tag_M_place(bin, k_M_slot);
  return task;
}

}  // namespace vbc::app
