#include "vbc/perception/scene_registry.hpp"

#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>

namespace vbc::perception {

const char* kind_name(SceneItemKind kind) {
  return kind == SceneItemKind::kBin ? "bin" : "object";
}

void SceneRegistry::validate() const {
  std::set<std::string> names;
  std::map<std::pair<TagFamily, int>, std::string> owners;
  const auto check_tag = [&](const TagMount& t, const std::string& owner) {
    const std::string tag = std::string(family_name(t.family)) + " id " + std::to_string(t.id);
    if (t.id < 0) throw std::invalid_argument(owner + ": tag id " + std::to_string(t.id) + " < 0");
    if (!(t.size_m > 0.0) || !std::isfinite(t.size_m)) {
      throw std::invalid_argument(owner + ": tag " + tag + " size = " + std::to_string(t.size_m) +
                                  ". Violated constraint: size > 0");
    }
    const auto [it, inserted] = owners.emplace(std::make_pair(t.family, t.id), owner);
    if (!inserted) {
      throw std::invalid_argument("tag " + tag + " is named twice: by " + it->second + " and by " +
                                  owner);
    }
  };
  if (world_tag) check_tag(*world_tag, "the world reference");
  for (const auto& item : items) {
    if (item.name.empty()) throw std::invalid_argument("a registry item has an empty name");
    const std::string owner = std::string(kind_name(item.kind)) + " '" + item.name + "'";
    if (!names.insert(item.name).second) {
      throw std::invalid_argument("the name '" + item.name + "' is used twice in the registry");
    }
    if (item.tags.empty()) throw std::invalid_argument(owner + " has no tag");
    for (const auto& t : item.tags) check_tag(t, owner);
  }
}

const TagMount* SceneRegistry::find_tag(TagFamily family, int id) const {
  if (world_tag && world_tag->family == family && world_tag->id == id) return &*world_tag;
  for (const auto& item : items) {
    for (const auto& t : item.tags) {
      if (t.family == family && t.id == id) return &t;
    }
  }
  return nullptr;
}

}  // namespace vbc::perception
