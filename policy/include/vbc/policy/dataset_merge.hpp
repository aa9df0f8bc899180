#pragma once
/// @file
/// One episode dataset from several (the shards of a collection run on many machines): the
/// episodes of all parts, renumbered episodes/000000, 000001, ... in seed order, which is the
/// dataset one process collecting every seed would have written.

#include <cstddef>
#include <filesystem>
#include <vector>

namespace vbc::policy {

/// Copies the episodes of `parts` into `out` (created; it must not hold a dataset yet), each
/// episode whole or not at all. @returns the number of episodes.
/// @throws std::invalid_argument for no part, a part that is not an episode dataset, parts whose
/// dataset.json differ (other classes, cameras or frame rate), a seed in two parts, or an `out`
/// that already holds a dataset; std::runtime_error when a copy fails.
std::size_t merge_datasets(const std::vector<std::filesystem::path>& parts, const std::filesystem::path& out);

}  // namespace vbc::policy
