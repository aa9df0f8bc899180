#pragma once
// Test support: an EnvLookup over a fixed set of variables, for the code that reads its
// launcher's environment (shards, training ranks).

#include <map>
#include <optional>
#include <string>

#include "vbc/app/loop/shard.hpp"

namespace vbc::test {

inline app::EnvLookup env_of(std::map<std::string, std::string> vars) {
  return [vars = std::move(vars)](const std::string& name) -> std::optional<std::string> {
    const auto it = vars.find(name);
    if (it == vars.end()) return std::nullopt;
    return it->second;
  };
}

}  // namespace vbc::test
