// Labels taken a few frames ahead within each episode (dataset.hpp, anticipate_labels).
#include <algorithm>
#include <map>
#include <utility>
#include <vector>

#include "vbc/policy/dataset.hpp"

namespace vbc::policy {

void anticipate_labels(Dataset& data, const std::string& head, int frames) {
  const int h = data.head_index(head);
  if (h < 0 || frames <= 0) return;
  const auto hi = static_cast<std::size_t>(h);
  // Per group, the labelled frames in frame order with their labels, read before any change.
  std::map<int, std::vector<std::pair<int, int>>> labelled;  // group -> (frame, label)
  for (const Sample& s : data.samples) {
    if (s.labels[hi] >= 0) labelled[s.group].emplace_back(s.frame, s.labels[hi]);
  }
  for (auto& [group, rows] : labelled) std::sort(rows.begin(), rows.end());
  for (Sample& s : data.samples) {
    if (s.labels[hi] < 0) continue;
    const auto& rows = labelled[s.group];
    const auto later = std::lower_bound(rows.begin(), rows.end(), std::make_pair(s.frame + frames, -1));
    s.labels[hi] = later == rows.end() ? rows.back().second : later->second;
  }
}

}  // namespace vbc::policy
