#pragma once
/// @file
/// The scene registry: which tags sit on which objects and bins, and which tag is the world
/// reference. Plain data; app/ reads it from YAML (registry_file.hpp).

#include <optional>
#include <string>
#include <vector>

#include <visp3/core/vpHomogeneousMatrix.h>

#include "vbc/perception/tag_family.hpp"

namespace vbc::perception {

/// One tag rigidly mounted on an object, a bin or the world.
struct TagMount {
  TagFamily family = TagFamily::k36h11;
  int id = 0;
  /// Edge of the black square, m (> 0).
  double size_m = 0.0;
  /// The frame the tag is mounted on (object, bin or world), in the tag frame (ViSP's default
  /// tag frame). Identity: the object frame is the tag frame.
  vpHomogeneousMatrix t_M_o;
};

enum class SceneItemKind { kObject, kBin };

/// "object" or "bin".
const char* kind_name(SceneItemKind kind);

/// A rigid object or bin carrying one or more tags.
struct SceneItem {
  std::string name;
  SceneItemKind kind = SceneItemKind::kObject;
  /// The object's class (e.g. "cube"), or the classes a bin accepts; free text, may be empty.
  std::string class_name;
  std::vector<TagMount> tags;
};

/// Every item of a scene and the optional world reference tag (its t_M_o is t_M_w: the world
/// frame in that tag's frame).
struct SceneRegistry {
  std::vector<SceneItem> items;
  std::optional<TagMount> world_tag;

  /// @throws std::invalid_argument naming the offence: an empty or duplicate item name, an
  ///         item without tags, a non-positive or non-finite tag size, a negative id, or a tag
  ///         (family, id) used twice anywhere in the registry.
  void validate() const;

  /// The mount of tag (family, id), or nullptr.
  const TagMount* find_tag(TagFamily family, int id) const;
};

}  // namespace vbc::perception
