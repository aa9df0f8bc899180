#include "vbc/app/io/scene_sampling.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>
#include <visp3/core/vpRxyzVector.h>
#include <visp3/core/vpThetaUVector.h>

namespace vbc::app {

namespace {

// Uniform draws from one stream; integers without std::uniform_int_distribution, whose
// results differ between standard libraries.
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed) {}
  double uniform(double a, double b) { return a + (b - a) * u01_(rng_); }
  int integer(int lo, int hi) {  // [lo, hi]
    return std::min(hi, lo + static_cast<int>(u01_(rng_) * (hi - lo + 1)));
  }
  std::mt19937_64& rng() { return rng_; }
  std::uniform_real_distribution<double>& u01() { return u01_; }

 private:
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> u01_{0.0, 1.0};
};

sim::Rgb draw_color(const ColorDraw& c, Draw& d, const sim::Rgb& own) {
  switch (c.mode) {
    case ColorDraw::Mode::kOwn: return own;
    case ColorDraw::Mode::kPalette:
      return c.palette[static_cast<std::size_t>(d.integer(0, static_cast<int>(c.palette.size()) - 1))];
    case ColorDraw::Mode::kHsv: {
      double total = 0;
      for (const auto& b : c.hue_bands) total += b[1] - b[0];
      double h = d.uniform(0, total);
      for (const auto& b : c.hue_bands) {
        if (h <= b[1] - b[0]) {
          h += b[0];
          break;
        }
        h -= b[1] - b[0];
      }
      return hsv_to_rgb(h, d.uniform(c.saturation_min, c.saturation_max), d.uniform(c.value_min, c.value_max));
    }
  }
  return own;
}

// The family's object list: classes in shuffled rounds (so the counts of two classes differ by
// at most one), each from one of its templates, scaled, coloured.
std::vector<sim::ObjectConfig> draw_objects(const Scenario& s, Draw& d, std::vector<PlacementRegion>* yaw_of) {
  const Randomisation& z = s.randomisation;
  std::vector<std::string> classes;
  std::map<std::string, std::vector<std::size_t>> templates;
  for (std::size_t i = 0; i < s.sim.objects.size(); ++i) {
    const std::string& c = s.sim.objects[i].class_name;
    if (templates[c].empty()) classes.push_back(c);
    templates[c].push_back(i);
  }
  const int count = d.integer(z.objects.count_min, z.objects.count_max);
  std::vector<sim::ObjectConfig> out;
  std::vector<std::string> round;
  std::map<std::string, int> numbered;
  for (int k = 0; k < count; ++k) {
    if (round.empty()) {
      round = classes;
      for (std::size_t i = round.size(); i > 1; --i) {  // Fisher-Yates
        std::swap(round[i - 1], round[static_cast<std::size_t>(d.integer(0, static_cast<int>(i) - 1))]);
      }
    }
    const std::string cls = round.back();
    round.pop_back();
    const std::vector<std::size_t>& mine = templates[cls];
    const std::size_t t = mine[static_cast<std::size_t>(d.integer(0, static_cast<int>(mine.size()) - 1))];
    sim::ObjectConfig o = s.sim.objects[t];
    o.name = cls + "_" + std::to_string(++numbered[cls]);
    const double scale = d.uniform(z.objects.size_scale_min, z.objects.size_scale_max);
    for (double& v : o.size) v *= scale;
    o.mass *= scale * scale * scale;
    o.color = draw_color(z.colors, d, o.color);
    out.push_back(o);
    yaw_of->push_back(s.regions[t]);
  }
  return out;
}

std::vector<sim::ObjectConfig> draw_distractors(const Randomisation& z, Draw& d) {
  std::vector<sim::ObjectConfig> out;
  const int count = d.integer(z.distractors.count_min, z.distractors.count_max);
  for (int k = 0; k < count; ++k) {
    sim::ObjectConfig o;
    o.name = "distractor_" + std::to_string(k + 1);
    o.class_name.clear();
    o.distractor = true;
    o.shape = z.distractors.shapes[static_cast<std::size_t>(
        d.integer(0, static_cast<int>(z.distractors.shapes.size()) - 1))];
    const double a = d.uniform(z.distractors.size_min, z.distractors.size_max);
    const double b = d.uniform(z.distractors.size_min, z.distractors.size_max);
    const double c = d.uniform(z.distractors.size_min, z.distractors.size_max);
    switch (o.shape) {
      case sim::ObjectShape::kBox: o.size = {a, b, c}; break;
      case sim::ObjectShape::kCylinder: o.size = {a, 0.0, c}; break;
      case sim::ObjectShape::kSphere: o.size = {a, 0.0, 0.0}; break;
      case sim::ObjectShape::kPen: o.size = {d.uniform(2.5, 4.0) * a, a, 0.0}; break;
    }
    o.mass = 0.05;
    o.color = draw_color(z.colors, d, {0.5, 0.5, 0.5});
    out.push_back(o);
  }
  return out;
}

// A re-mounted camera: up to `shift` along each axis, turned by up to `turn` about a random axis.
vpHomogeneousMatrix jitter(const vpHomogeneousMatrix& w_M_c, double shift, double turn, Draw& d) {
  const vpTranslationVector t(d.uniform(-shift, shift), d.uniform(-shift, shift), d.uniform(-shift, shift));
  vpColVector axis({d.uniform(-1, 1), d.uniform(-1, 1), d.uniform(-1, 1)});
  if (axis.frobeniusNorm() < 1e-6) axis = vpColVector({0, 0, 1});
  axis.normalize();
  const double angle = d.uniform(0, turn);
  const vpThetaUVector tu(angle * axis[0], angle * axis[1], angle * axis[2]);
  return vpHomogeneousMatrix(t, vpRotationMatrix()) * w_M_c * vpHomogeneousMatrix(vpTranslationVector(), vpRotationMatrix(tu));
}

}  // namespace

sim::Rgb hsv_to_rgb(double hue_deg, double saturation, double value) {
  const double h = std::fmod(std::fmod(hue_deg, 360.0) + 360.0, 360.0) / 60.0;
  const double c = value * saturation, x = c * (1 - std::fabs(std::fmod(h, 2.0) - 1)), m = value - c;
  sim::Rgb rgb{};
  switch (static_cast<int>(h)) {
    case 0: rgb = {c, x, 0}; break;
    case 1: rgb = {x, c, 0}; break;
    case 2: rgb = {0, c, x}; break;
    case 3: rgb = {0, x, c}; break;
    case 4: rgb = {x, 0, c}; break;
    default: rgb = {c, 0, x}; break;
  }
  for (double& v : rgb) v = std::clamp(v + m, 0.0, 1.0);
  return rgb;
}

EpisodeScene sample_scene(const Scenario& s, std::uint64_t seed) {
  EpisodeScene scene;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const auto uniform = [&](double a, double b) { return a + (b - a) * u01(rng); };
  // The family's own stream: the draws above (and sort3's episodes) do not move when a
  // scenario gains family keys.
  Draw family(seed ^ 0x6a09e667f3bcc908ULL);
  sim::SimConfig& c = scene.cell;
  c = s.sim;
  const Randomisation& z = s.randomisation;
  std::vector<PlacementRegion> regions = s.regions;
  if (z.objects.enabled) {
    regions.clear();
    c.objects = draw_objects(s, family, &regions);
    for (PlacementRegion& g : regions) {  // the family's region, the template's yaw
      g.x_min = z.objects.region.x_min;
      g.x_max = z.objects.region.x_max;
      g.y_min = z.objects.region.y_min;
      g.y_max = z.objects.region.y_max;
    }
  } else if (z.colors.mode != ColorDraw::Mode::kOwn) {
    for (sim::ObjectConfig& o : c.objects) o.color = draw_color(z.colors, family, o.color);
  }
  for (sim::ObjectConfig& o : draw_distractors(z, family)) {
    PlacementRegion g = z.objects.enabled ? z.objects.region : PlacementRegion{};
    if (!z.objects.enabled) {  // around the task objects' regions
      g = regions.empty() ? PlacementRegion{} : regions.front();
      for (const PlacementRegion& r : regions) {
        g.x_min = std::min(g.x_min, r.x_min);
        g.x_max = std::max(g.x_max, r.x_max);
        g.y_min = std::min(g.y_min, r.y_min);
        g.y_max = std::max(g.y_max, r.y_max);
      }
    }
    g.yaw_min = -M_PI;
    g.yaw_max = M_PI;
    c.objects.push_back(o);
    regions.push_back(g);
  }
  const bool place = z.positions || z.objects.enabled || z.distractors.count_max > 0;
  const bool move_bins = z.bin_shift > 0 || z.bin_turn > 0;
  if (place || move_bins) {
    // Rejection sampling: each object in its region, clear of the ones placed before it and
    // of the bins.
    for (int attempt = 0;; ++attempt) {
      if (attempt == 1000) {
        throw std::runtime_error("scenario '" + s.path + "': seed " + std::to_string(seed) +
                                 ": no placement without overlap in 1000 draws; widen the regions");
      }
      for (std::size_t b = 0; move_bins && b < c.bins.size(); ++b) {
        const vpHomogeneousMatrix& k = s.sim.bins[b].w_M_k;
        c.bins[b].w_M_k = vpHomogeneousMatrix(vpTranslationVector(family.uniform(-z.bin_shift, z.bin_shift),
                                                                  family.uniform(-z.bin_shift, z.bin_shift), 0),
                                              vpRotationMatrix()) *
                          k * vpHomogeneousMatrix(0, 0, 0, 0, 0, family.uniform(-z.bin_turn, z.bin_turn));
      }
      for (std::size_t i = 0; place && i < c.objects.size(); ++i) {
        const PlacementRegion& g = regions[i];
        // The original objects keep the scenario's stream; a family's draw from its own.
        if (!z.objects.enabled && i < s.sim.objects.size()) {
          if (!z.positions) continue;  // fixed objects stay where the scenario puts them
          // One expression, as before families existed, so that the compiler's order of
          // argument evaluation (and so every sort3 episode) stays what it was.
          c.objects[i].w_M_o = sim::rest_pose(c.objects[i], uniform(g.x_min, g.x_max),
                                              uniform(g.y_min, g.y_max), uniform(g.yaw_min, g.yaw_max));
          continue;
        }
        const double x = family.uniform(g.x_min, g.x_max), y = family.uniform(g.y_min, g.y_max);
        c.objects[i].w_M_o = sim::rest_pose(c.objects[i], x, y, family.uniform(g.yaw_min, g.yaw_max));
      }
      try {
        c.validate();
        break;
      } catch (const std::invalid_argument&) {
        continue;
      }
    }
  }
  for (sim::ObjectConfig& o : c.objects) {
    for (double& ch : o.color) ch = std::clamp(ch + uniform(-z.color_jitter, z.color_jitter), 0.0, 1.0);
  }
  if (z.tag_ids) {
    std::set<int> used;
    for (sim::ObjectConfig& o : c.objects) {
      if (o.distractor) continue;
      int id = 0;
      do {
        id = z.tag_id_min + int(u01(rng) * (z.tag_id_max - z.tag_id_min + 1));
      } while (!used.insert(id).second);
      o.tag.id = std::min(id, z.tag_id_max);
    }
  }
  if (z.table_texture) {
    // Seeded wood-like noise around the table colour.
    cv::Mat noise(256, 256, CV_32FC1);
    cv::RNG cvrng(seed ^ 0x9e3779b97f4a7c15ULL);
    cvrng.fill(noise, cv::RNG::NORMAL, 0, 1);
    cv::GaussianBlur(noise, noise, cv::Size(0, 0), 6, 1.5);
    cv::normalize(noise, noise, -1, 1, cv::NORM_MINMAX);
    cv::Mat tex(256, 256, CV_8UC3);
    for (int y = 0; y < 256; ++y) {
      for (int x = 0; x < 256; ++x) {
        const double k = 1 + 0.12 * noise.at<float>(y, x);
        cv::Vec3b& p = tex.at<cv::Vec3b>(y, x);
        for (int ch = 0; ch < 3; ++ch) p[ch] = cv::saturate_cast<uchar>(255 * c.table.color[ch] * k);
      }
    }
    c.table.texture = tex;
  }
  sim::RenderConfig& render = scene.render;
  render = s.render;
  render.noise_sigma = z.image_noise;
  render.noise_seed = seed;
  if (z.lighting) {
    const double az = uniform(-M_PI, M_PI), el = uniform(0.6, 1.3);
    render.light_direction = {-std::cos(el) * std::cos(az), -std::cos(el) * std::sin(az), -std::sin(el)};
    render.ambient = uniform(0.3, 0.5);
    render.diffuse = uniform(0.4, 0.65);
  }
  scene.cameras = s.cameras;
  if (z.camera_shift > 0 || z.camera_turn > 0) {
    for (ScenarioCamera& cam : scene.cameras) {
      if (!cam.on_wrist) cam.view.w_M_c = jitter(cam.view.w_M_c, z.camera_shift, z.camera_turn, family);
    }
  }
  return scene;
}

sim::SimConfig sample_episode(const Scenario& s, std::uint64_t seed, sim::RenderConfig* render) {
  EpisodeScene scene = sample_scene(s, seed);
  if (render) *render = scene.render;
  return std::move(scene.cell);
}

}  // namespace vbc::app
