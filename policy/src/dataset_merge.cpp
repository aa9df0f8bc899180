#include "vbc/policy/dataset_merge.hpp"

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "vbc/common/atomic_file.hpp"
#include "vbc/policy/dataset.hpp"

namespace vbc::policy {

namespace fs = std::filesystem;

namespace {

struct Source {
  std::uint64_t seed = 0;
  fs::path dir;
};

}  // namespace

std::size_t merge_datasets(const std::vector<fs::path>& parts, const fs::path& out) {
  if (parts.empty()) throw std::invalid_argument("merge: no dataset given");
  if (fs::exists(out / "dataset.json")) {
    throw std::invalid_argument("merge: '" + out.string() + "' already holds a dataset; give a new folder");
  }
  std::string dataset_json;
  std::vector<Source> episodes;
  for (const fs::path& part : parts) {
    if (!fs::is_regular_file(part / "dataset.json")) {
      throw std::invalid_argument("merge: '" + part.string() + "' is not an episode dataset (no dataset.json)");
    }
    read_dataset_info(part);  // validates
    const std::string text = common::read_text(part / "dataset.json");
    if (dataset_json.empty()) {
      dataset_json = text;
    } else if (text != dataset_json) {
      throw std::invalid_argument("merge: the dataset.json of '" + part.string() + "' differs from that of '" +
                                  parts.front().string() + "' (classes, cameras, fps or source)");
    }
    for (const fs::path& dir : episode_folders(part)) {
      episodes.push_back({read_episode_info(dir / "episode.json").seed, dir});
    }
  }
  std::sort(episodes.begin(), episodes.end(), [](const Source& a, const Source& b) { return a.seed < b.seed; });
  for (std::size_t i = 1; i < episodes.size(); ++i) {
    if (episodes[i].seed == episodes[i - 1].seed) {
      throw std::invalid_argument("merge: seed " + std::to_string(episodes[i].seed) + " is in '" +
                                  episodes[i - 1].dir.string() + "' and '" + episodes[i].dir.string() + "'");
    }
  }
  fs::create_directories(out / "episodes");
  common::write_text_atomically(out / "dataset.json", dataset_json);
  for (std::size_t i = 0; i < episodes.size(); ++i) {
    const fs::path target = out / "episodes" / episode_folder_name(int(i));
    const fs::path temp = out / "episodes" / (".merge-" + episode_folder_name(int(i)));
    std::error_code ec;
    fs::remove_all(temp, ec);
    fs::copy(episodes[i].dir, temp, fs::copy_options::recursive, ec);
    if (!ec) fs::rename(temp, target, ec);
    if (ec) {
      fs::remove_all(temp);
      throw std::runtime_error("merge: cannot copy '" + episodes[i].dir.string() + "' to '" + target.string() +
                               "': " + ec.message());
    }
  }
  return episodes.size();
}

}  // namespace vbc::policy
