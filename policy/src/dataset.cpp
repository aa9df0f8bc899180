#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>

#include "vbc/policy/dataset.hpp"

#include "shuffle.hpp"

namespace vbc::policy {

int Dataset::head_index(const std::string& name) const {
  for (std::size_t i = 0; i < heads.size(); ++i) {
    if (heads[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

DataFormat parse_data_format(const std::string& name) {
  if (name == "episodes") return DataFormat::kEpisodes;
  if (name == "imagefolder") return DataFormat::kImageFolder;
  if (name == "cifar10") return DataFormat::kCifar10;
  if (name == "idx") return DataFormat::kIdx;
  throw std::invalid_argument("unknown data format '" + name +
                              "' (expected episodes, imagefolder, cifar10 or idx)");
}

Dataset read_dataset(const std::filesystem::path& root, DataFormat format, DataPart part) {
  switch (format) {
    case DataFormat::kEpisodes: return read_episode_dataset(root);
    case DataFormat::kImageFolder: return read_image_folder(root);
    case DataFormat::kCifar10: return read_cifar10(root, part);
    case DataFormat::kIdx: return read_idx(root, part);
  }
  throw std::invalid_argument("read_dataset: bad format");
}

std::vector<std::size_t> first_per_class(const Dataset& data, std::size_t per_class) {
  std::vector<std::size_t> out;
  if (per_class == 0 || data.heads.empty()) {
    out.resize(data.samples.size());
    std::iota(out.begin(), out.end(), std::size_t{0});
    return out;
  }
  std::vector<std::size_t> taken(data.heads[0].classes.size(), 0);
  for (std::size_t i = 0; i < data.samples.size(); ++i) {
    const auto& labels = data.samples[i].labels;
    const int label = labels.empty() ? -1 : labels[0];
    if (label < 0 || taken[static_cast<std::size_t>(label)] >= per_class) continue;
    ++taken[static_cast<std::size_t>(label)];
    out.push_back(i);
  }
  return out;
}

Dataset subset(const Dataset& data, const std::vector<std::size_t>& indices) {
  Dataset out = data;
  out.samples.clear();
  for (std::size_t i : indices) out.samples.push_back(data.samples.at(i));
  return out;
}

Split split_by_group(const Dataset& data, double val_fraction, std::uint64_t seed) {
  std::set<int> distinct;
  for (const auto& s : data.samples) distinct.insert(s.group);
  std::vector<int> groups(distinct.begin(), distinct.end());
  std::mt19937_64 rng(seed);
  detail::shuffle(groups, rng);
  std::size_t n_val = static_cast<std::size_t>(std::lround(val_fraction * groups.size()));
  if (val_fraction > 0.0 && n_val == 0 && groups.size() >= 2) n_val = 1;
  if (n_val >= groups.size() && groups.size() >= 1) n_val = groups.size() - 1;
  const std::set<int> val_groups(groups.begin(), groups.begin() + static_cast<long>(n_val));
  Split split;
  for (std::size_t i = 0; i < data.samples.size(); ++i) {
    (val_groups.count(data.samples[i].group) ? split.val : split.train).push_back(i);
  }
  return split;
}

std::vector<std::vector<std::size_t>> class_counts(const Dataset& data,
                                                   const std::vector<std::size_t>& indices) {
  std::vector<std::vector<std::size_t>> counts;
  for (const auto& h : data.heads) counts.emplace_back(h.classes.size(), 0);
  for (std::size_t i : indices) {
    const auto& labels = data.samples.at(i).labels;
    for (std::size_t h = 0; h < counts.size() && h < labels.size(); ++h) {
      if (labels[h] >= 0) ++counts[h][static_cast<std::size_t>(labels[h])];
    }
  }
  return counts;
}

}  // namespace vbc::policy
