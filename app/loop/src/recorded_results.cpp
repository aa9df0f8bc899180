#include "vbc/app/loop/recorded_results.hpp"

#include <stdexcept>

#include "vbc/common/atomic_file.hpp"
#include "vbc/policy/dataset.hpp"

namespace vbc::app {

namespace fs = std::filesystem;
using nlohmann::json;

std::string result_file_text(const ReportMeta& meta, const json& record) {
  return json{{"format", "vbc-sim-result"}, {"version", 1}, {"meta", meta_json(meta)}, {"record", record}}.dump(2) + "\n";
}

std::map<std::uint64_t, RecordedEpisode> recorded_episodes(const fs::path& root) {
  std::map<std::uint64_t, RecordedEpisode> out;
  for (const fs::path& dir : policy::episode_folders(root)) {
    RecordedEpisode e;
    e.dir = dir;
    const std::uint64_t seed = policy::read_episode_info(dir / "episode.json").seed;
    const fs::path file = dir / kResultFile;
    if (fs::is_regular_file(file)) {
      try {
        const json j = json::parse(common::read_text(file));
        e.meta = j.at("meta");
        e.record = j.at("record");
        if (!e.meta->is_object() || !e.record->is_object() || e.record->value("seed", json()) != json(seed)) {
          throw std::runtime_error("meta and record must be objects, the record of seed " + std::to_string(seed));
        }
      } catch (const std::exception& ex) {
        throw std::runtime_error("'" + file.string() + "': not a result of vbc sim: " + ex.what());
      }
    }
    out[seed] = std::move(e);
  }
  return out;
}

std::optional<json> reusable_record(const std::map<std::uint64_t, RecordedEpisode>& recorded, std::uint64_t seed,
                                    const ReportMeta& meta) {
  const auto it = recorded.find(seed);
  if (it == recorded.end()) return std::nullopt;
  const RecordedEpisode& e = it->second;
  if (!e.record) {
    throw std::runtime_error("'" + e.dir.string() + "' holds seed " + std::to_string(seed) + " without " + kResultFile +
                             " (not recorded by this vbc sim): record into a new folder");
  }
  if (*e.meta != meta_json(meta)) {
    throw std::runtime_error("'" + e.dir.string() + "' holds seed " + std::to_string(seed) +
                             " from another run (scenario, policy, model or faults differ: " + e.meta->dump() +
                             "): record into a new folder");
  }
  return e.record;
}

}  // namespace vbc::app
