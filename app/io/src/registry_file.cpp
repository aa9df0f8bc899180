#include "vbc/app/io/registry_file.hpp"

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include <visp3/core/vpPoseVector.h>
#include <yaml-cpp/yaml.h>

#include "vbc/app/io/pose_yaml.hpp"
#include "vbc/common/atomic_file.hpp"

namespace vbc::app {
namespace {

namespace fs = std::filesystem;
using perception::SceneItem;
using perception::SceneItemKind;
using perception::SceneRegistry;
using perception::TagMount;

class Reader {
 public:
  explicit Reader(fs::path path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw std::invalid_argument("registry '" + path_.string() + "': " + where + ": " + what);
  }

  void only_keys(const YAML::Node& node, const std::string& where,
                 const std::set<std::string>& allowed) const {
    if (!node.IsMap()) fail(where, "expected a mapping");
    for (const auto& kv : node) {
      // A key that is itself a list or mapping ("? [a]") would make as<std::string>() throw
      // yaml-cpp's bad conversion, which names no file (tests/fuzz/regressions/registry/).
      if (kv.first.IsSequence() || kv.first.IsMap()) fail(where, "key " + flow(kv.first) + " is not a plain name");
      const auto key = kv.first.as<std::string>();
      if (!allowed.count(key)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(where, "unknown key '" + key + "' (expected " + list + ")");
      }
    }
  }

  // A string field; a list or mapping there is an error naming the field.
  std::string text(const YAML::Node& node, const std::string& where) const {
    if (node.IsSequence() || node.IsMap()) fail(where, "expected a string, not " + flow(node));
    return node.as<std::string>();
  }

  static std::string flow(const YAML::Node& node) {
    YAML::Emitter e;
    e << YAML::Flow << node;
    return e.c_str();
  }

  double number(const YAML::Node& node, const std::string& where) const {
    try {
      const double v = node.as<double>();
      if (!std::isfinite(v)) fail(where, "not a finite number");
      return v;
    } catch (const YAML::Exception&) {
      fail(where, "not a number");
    }
  }

  vpHomogeneousMatrix pose(const YAML::Node& node, const std::string& where) const {
    try {
      return parse_pose_yaml(node, where);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("registry '" + path_.string() + "': " + e.what());
    }
  }

  // A tag entry; `frame_key` ("t_M_o", or empty for none) names its optional mount pose.
  TagMount tag(const YAML::Node& node, const std::string& where, const std::string& frame_key) const {
    std::set<std::string> keys = {"family", "id", "size"};
    if (!frame_key.empty()) keys.insert(frame_key);
    only_keys(node, where, keys);
    TagMount t;
    if (node["family"]) {
      try {
        t.family = perception::parse_tag_family(text(node["family"], where + ".family"));
      } catch (const std::invalid_argument& e) {
        fail(where + ".family", e.what());
      }
    }
    if (!node["id"]) fail(where, "missing 'id'");
    const double id = number(node["id"], where + ".id");
    if (id < 0 || id != std::floor(id) || id > 1e6) fail(where + ".id", "expected an integer >= 0");
    t.id = static_cast<int>(id);
    if (!node["size"]) fail(where, "missing 'size' (black-square edge, m)");
    t.size_m = number(node["size"], where + ".size");
    if (!(t.size_m > 0)) {
      fail(where + ".size", std::to_string(t.size_m) + ". Violated constraint: size > 0");
    }
    if (!frame_key.empty() && node[frame_key]) {
      t.t_M_o = pose(node[frame_key], where + "." + frame_key);
    }
    return t;
  }

  void items(const YAML::Node& list, const char* section, SceneItemKind kind,
             SceneRegistry* out) const {
    if (!list) return;
    if (!list.IsSequence()) fail(section, "expected a list");
    const char* class_key = kind == SceneItemKind::kBin ? "accepts" : "class";
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string where = std::string(section) + "[" + std::to_string(i) + "]";
      only_keys(list[i], where, {"name", class_key, "tags"});
      SceneItem item;
      item.kind = kind;
      if (!list[i]["name"]) fail(where, "missing 'name'");
      item.name = text(list[i]["name"], where + ".name");
      if (list[i][class_key]) item.class_name = text(list[i][class_key], where + "." + class_key);
      const YAML::Node tags = list[i]["tags"];
      if (!tags || !tags.IsSequence() || tags.size() == 0) fail(where, "needs a non-empty 'tags' list");
      for (std::size_t k = 0; k < tags.size(); ++k) {
        item.tags.push_back(tag(tags[k], where + ".tags[" + std::to_string(k) + "]", "t_M_o"));
      }
      out->items.push_back(std::move(item));
    }
  }

  SceneRegistry read() const {
    YAML::Node root;
    try {
      root = YAML::LoadFile(path_.string());
    } catch (const YAML::BadFile&) {
      throw std::invalid_argument("cannot read registry '" + path_.string() + "'");
    } catch (const YAML::Exception& e) {
      throw std::invalid_argument("registry '" + path_.string() + "': " + e.msg + " (line " +
                                  std::to_string(e.mark.line + 1) + ")");
    }
    if (!root || root.IsNull()) fail("top level", "the file is empty");
    only_keys(root, "top level", {"world", "objects", "bins"});
    SceneRegistry registry;
    if (const YAML::Node world = root["world"]) {
      only_keys(world, "world", {"tag", "t_M_w"});
      if (!world["tag"]) fail("world", "missing 'tag'");
      registry.world_tag = tag(world["tag"], "world.tag", "");
      if (world["t_M_w"]) registry.world_tag->t_M_o = pose(world["t_M_w"], "world.t_M_w");
    }
    items(root["objects"], "objects", SceneItemKind::kObject, &registry);
    items(root["bins"], "bins", SceneItemKind::kBin, &registry);
    if (registry.items.empty() && !registry.world_tag) fail("top level", "no objects, bins or world");
    try {
      registry.validate();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("registry '" + path_.string() + "': " + e.what());
    }
    return registry;
  }

 private:
  fs::path path_;
};

}  // namespace

perception::SceneRegistry load_registry_file(const fs::path& path) {
  if (!fs::is_regular_file(path)) {
    throw std::invalid_argument("cannot read registry '" + path.string() + "': no such file");
  }
  return Reader(path).read();
}

namespace {

void emit_pose(YAML::Emitter& out, const char* key, const vpHomogeneousMatrix& M) {
  out << YAML::Key << key << YAML::Value;
  emit_pose_yaml(out, M);
}

void emit_tag(YAML::Emitter& out, const TagMount& t, const char* frame_key) {
  out << YAML::BeginMap;
  out << YAML::Key << "family" << YAML::Value << std::string(perception::family_name(t.family));
  out << YAML::Key << "id" << YAML::Value << t.id;
  out << YAML::Key << "size" << YAML::Value << t.size_m;
  if (frame_key != nullptr) emit_pose(out, frame_key, t.t_M_o);
  out << YAML::EndMap;
}

}  // namespace

void save_registry_file(const fs::path& path, const perception::SceneRegistry& registry) {
  YAML::Emitter out;
  out.SetDoublePrecision(9);
  out << YAML::BeginMap;
  if (registry.world_tag) {
    out << YAML::Key << "world" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "tag" << YAML::Value;
    emit_tag(out, *registry.world_tag, nullptr);
    emit_pose(out, "t_M_w", registry.world_tag->t_M_o);
    out << YAML::EndMap;
  }
  for (const SceneItemKind kind : {SceneItemKind::kObject, SceneItemKind::kBin}) {
    const bool bins = kind == SceneItemKind::kBin;
    bool open = false;
    for (const SceneItem& item : registry.items) {
      if (item.kind != kind) continue;
      if (!open) out << YAML::Key << (bins ? "bins" : "objects") << YAML::Value << YAML::BeginSeq;
      open = true;
      out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << item.name;
      if (!item.class_name.empty()) {
        out << YAML::Key << (bins ? "accepts" : "class") << YAML::Value << item.class_name;
      }
      out << YAML::Key << "tags" << YAML::Value << YAML::BeginSeq;
      for (const TagMount& t : item.tags) emit_tag(out, t, "t_M_o");
      out << YAML::EndSeq << YAML::EndMap;
    }
    if (open) out << YAML::EndSeq;
  }
  out << YAML::EndMap;
  common::AtomicFile file(path);
  file.stream() << out.c_str() << '\n';
  file.commit();
}

}  // namespace vbc::app
