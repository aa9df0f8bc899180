#pragma once
/// @file
/// The simulator's record of an episode kept in its recorded folder (`result.json` beside
/// episode.json), so that a rerun of `vbc sim --record DIR` after a crash takes the episodes
/// already in DIR as they are and runs only the others, into the same report.

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "vbc/app/loop/evaluation_report.hpp"

namespace vbc::app {

/// The file name inside an episode folder.
inline constexpr const char* kResultFile = "result.json";

/// result.json's text: {"format": "vbc-sim-result", "version": 1, "meta": meta_json(meta),
/// "record": record}.
std::string result_file_text(const ReportMeta& meta, const nlohmann::json& record);

struct RecordedEpisode {
  std::filesystem::path dir;
  /// meta and record of result.json; empty for an episode recorded without one (a dataset of
  /// vbc before result.json, or of `vbc dataset import`).
  std::optional<nlohmann::json> meta, record;
};

/// The finished episodes of the dataset at `root` by seed (empty when there is none).
/// @throws std::runtime_error naming the file when an episode.json or result.json is unreadable.
std::map<std::uint64_t, RecordedEpisode> recorded_episodes(const std::filesystem::path& root);

/// The record of `seed`'s episode for a run with `meta`, when `recorded` holds it: the episode
/// need not run again. @throws std::runtime_error when the recorded episode has no result.json
/// or was recorded by another scenario, policy, model or faults (the report would mix runs).
std::optional<nlohmann::json> reusable_record(const std::map<std::uint64_t, RecordedEpisode>& recorded,
                                              std::uint64_t seed, const ReportMeta& meta);

}  // namespace vbc::app
