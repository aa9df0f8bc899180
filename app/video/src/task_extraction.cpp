#include "vbc/app/video/task_extraction.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vbc::app {

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Index of the bin whose footprint holds (x, y), or -1.
int bin_at(const std::vector<BinRegion>& bins, double x, double y) {
  for (std::size_t b = 0; b < bins.size(); ++b) {
    const vpHomogeneousMatrix k_M_w = bins[b].w_M_k.inverse();
    const double kx = k_M_w[0][0] * x + k_M_w[0][1] * y + k_M_w[0][3];
    const double ky = k_M_w[1][0] * x + k_M_w[1][1] * y + k_M_w[1][3];
    if (std::fabs(kx) <= 0.5 * bins[b].size_x && std::fabs(ky) <= 0.5 * bins[b].size_y) {
      return static_cast<int>(b);
    }
  }
  return -1;
}

[[noreturn]] void violated(const char* field, double value, const char* rule) {
  throw std::invalid_argument(std::string("TaskExtractionConfig::") + field + " = " +
                              std::to_string(value) + ". Violated constraint: " + rule);
}

}  // namespace

void TaskExtractionConfig::validate() const {
  if (min_start_frames < 1) violated("min_start_frames", min_start_frames, "min_start_frames >= 1");
  if (min_rest_frames < 1) violated("min_rest_frames", min_rest_frames, "min_rest_frames >= 1");
  if (!(rest_tolerance_m > 0) || !std::isfinite(rest_tolerance_m)) {
    violated("rest_tolerance_m", rest_tolerance_m, "rest_tolerance_m > 0, finite");
  }
  if (!(moved_m > 0) || !std::isfinite(moved_m)) violated("moved_m", moved_m, "moved_m > 0, finite");
}

ExtractedTask extract_task(const std::vector<ObjectTrack>& tracks, const std::vector<BinRegion>& bins,
                           const TaskExtractionConfig& config) {
  config.validate();
  ExtractedTask task;
  for (const ObjectTrack& track : tracks) {
    const std::vector<TrackPoint>& p = track.points;
    for (std::size_t i = 1; i < p.size(); ++i) {
      if (p[i].frame <= p[i - 1].frame) {
        throw std::invalid_argument("extract_task: track of '" + track.object + "': frame " +
                                    std::to_string(p[i].frame) + " follows frame " +
                                    std::to_string(p[i - 1].frame) + " (frames must increase)");
      }
    }
    const auto start_n = static_cast<std::size_t>(config.min_start_frames);
    const auto rest_n = static_cast<std::size_t>(config.min_rest_frames);
    if (p.size() < start_n) {
      task.others.push_back({track.object, "seen too briefly (" + std::to_string(p.size()) + " frames)"});
      continue;
    }
    std::vector<double> xs, ys, zs;
    for (std::size_t i = 0; i < start_n; ++i) {
      if (bin_at(bins, p[i].x, p[i].y) >= 0) break;
      xs.push_back(p[i].x);
      ys.push_back(p[i].y);
      zs.push_back(p[i].z);
    }
    if (xs.size() < start_n) {
      task.others.push_back({track.object, "started inside a bin"});
      continue;
    }
    const double x0 = median(xs), y0 = median(ys), z0 = median(zs);
    const auto moved = [&](const TrackPoint& q) {
      return std::sqrt((q.x - x0) * (q.x - x0) + (q.y - y0) * (q.y - y0) + (q.z - z0) * (q.z - z0)) >
             config.moved_m;
    };
    // The final rest: the longest run at the end of the track inside one bin, low.
    const auto resting_in = [&](const TrackPoint& q) {
      return q.z <= track.rest_z + config.rest_tolerance_m ? bin_at(bins, q.x, q.y) : -1;
    };
    const int bin = resting_in(p.back());
    std::size_t rest_begin = p.size();
    while (bin >= 0 && rest_begin > 0 && resting_in(p[rest_begin - 1]) == bin) --rest_begin;
    const std::size_t rest_frames = p.size() - rest_begin;
    const bool any_move = std::any_of(p.begin(), p.end(), moved);
    if (bin < 0 || rest_frames < rest_n) {
      task.others.push_back({track.object, any_move ? "moved but did not end at rest in a bin" : "not moved"});
      continue;
    }
    // Picked: just after its last sighting at the start position before the final rest (a
    // held object's tag is often hidden by the gripper).
    std::size_t last_home = 0;
    for (std::size_t i = 0; i < rest_begin; ++i) {
      if (!moved(p[i])) last_home = i;
    }
    const double frame_s = last_home + 1 < p.size() && p[last_home + 1].frame > p[last_home].frame
                               ? (p[last_home + 1].t - p[last_home].t) / (p[last_home + 1].frame - p[last_home].frame)
                               : 0.0;
    DemoStep step;
    step.object = track.object;
    step.bin = bins[static_cast<std::size_t>(bin)].bin;
    step.picked_frame = p[last_home].frame + 1;
    step.picked_at_s = p[last_home].t + frame_s;
    step.placed_frame = p[rest_begin].frame;
    step.placed_at_s = p[rest_begin].t;
    step.start_x = x0;
    step.start_y = y0;
    task.steps.push_back(step);
  }
  std::stable_sort(task.steps.begin(), task.steps.end(),
                   [](const DemoStep& a, const DemoStep& b) { return a.placed_frame < b.placed_frame; });
  return task;
}

}  // namespace vbc::app
