#pragma once
// The one shuffle of the policy component (splits, epoch order, baseline subsets).

#include <cstddef>
#include <random>
#include <utility>
#include <vector>

namespace vbc::policy::detail {

/// Fisher-Yates over mt19937_64's raw output. std::shuffle's algorithm is implementation-defined;
/// this keeps splits and epoch orders identical across standard libraries.
template <typename T>
void shuffle(std::vector<T>& items, std::mt19937_64& rng) {
  for (std::size_t i = items.size(); i > 1; --i) std::swap(items[i - 1], items[static_cast<std::size_t>(rng() % i)]);
}

}  // namespace vbc::policy::detail
