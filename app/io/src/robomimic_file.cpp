// What the robomimic writer and reader share: the train/valid split of split_train_val.py and
// the exact action scale.
#include <algorithm>
#include <cmath>
#include <random>

#include "robomimic_layout.hpp"
#include "vbc/app/io/robomimic_file.hpp"

namespace vbc::app {

namespace robomimic {

double power_of_two_scale(double max_abs) {
  if (!(max_abs > 0.0) || !std::isfinite(max_abs)) return 1.0;
  int e = 0;
  const double m = std::frexp(max_abs, &e);  // max_abs = m * 2^e, m in [0.5, 1)
  return std::ldexp(1.0, m == 0.5 ? e - 1 : e);
}

nlohmann::json camera_json(const policy::CameraSpec& c) {
  return {{"name", c.name}, {"width_px", c.width_px}, {"height_px", c.height_px},
          {"px", c.px},     {"py", c.py},             {"u0", c.u0},
          {"v0", c.v0}};
}

policy::CameraSpec camera_from_json(const nlohmann::json& j) {
  policy::CameraSpec c;
  c.name = j.at("name").get<std::string>();
  c.width_px = j.value("width_px", 0);
  c.height_px = j.value("height_px", 0);
  c.px = j.value("px", 0.0);
  c.py = j.value("py", 0.0);
  c.u0 = j.value("u0", 0.0);
  c.v0 = j.value("v0", 0.0);
  return c;
}

}  // namespace robomimic

namespace {

// numpy's random_interval (distributions.c) on MT19937's 32-bit draws: a masked draw,
// rejected until it is <= max. RandomState.shuffle calls it for i = n-1 ... 1.
std::uint32_t random_interval(std::mt19937& mt, std::uint32_t max) {
  if (max == 0) return 0;
  std::uint32_t mask = max;
  for (int s = 1; s < 32; s <<= 1) mask |= mask >> s;
  std::uint32_t value = 0;
  while ((value = (static_cast<std::uint32_t>(mt()) & mask)) > max) {
  }
  return value;
}

}  // namespace

std::vector<std::string> robomimic_valid_split(std::vector<std::string> names, double ratio, std::uint32_t seed) {
  // split_train_val.py: demos = sorted(keys); num_val = int(ratio * n); mask[:num_val] = 1;
  // np.random.shuffle(mask) after np.random.seed(0). std::mt19937 seeded with s is numpy's
  // legacy seeding (init_genrand), so the same demos come out.
  std::sort(names.begin(), names.end());
  const std::size_t n = names.size();
  const auto num_val = static_cast<std::size_t>(std::max(0.0, ratio * static_cast<double>(n)));
  std::vector<char> mask(n, 0);
  std::fill(mask.begin(), mask.begin() + static_cast<std::ptrdiff_t>(std::min(num_val, n)), 1);
  std::mt19937 mt(seed);
  for (std::size_t i = n; i-- > 1;) std::swap(mask[i], mask[random_interval(mt, static_cast<std::uint32_t>(i))]);
  std::vector<std::string> valid;
  for (std::size_t i = 0; i < n; ++i) {
    if (mask[i]) valid.push_back(names[i]);
  }
  return valid;
}

}  // namespace vbc::app
