#include "vbc/app/video/demo_scene.hpp"

#include <cmath>
#include <stdexcept>

#include "vbc/perception/tag_family.hpp"

namespace vbc::app {

namespace {

bool same_tag(const perception::TagMount& m, const sim::TagConfig& t) {
  return m.id == t.id && m.family == perception::parse_tag_family(t.family);
}

std::string tag_text(const perception::TagMount& m) {
  return std::string(perception::family_name(m.family)) + ":" + std::to_string(m.id);
}

template <typename Config>
std::vector<SceneMatch::Item> match_kind(const perception::SceneRegistry& registry,
                                         perception::SceneItemKind kind,
                                         const std::vector<Config>& configs,
                                         const std::string& scenario_path,
                                         const std::string& registry_name) {
  const char* what = kind == perception::SceneItemKind::kBin ? "bin" : "object";
  std::vector<SceneMatch::Item> out;
  std::vector<int> used(configs.size(), -1);
  for (std::size_t r = 0; r < registry.items.size(); ++r) {
    const perception::SceneItem& item = registry.items[r];
    if (item.kind != kind) continue;
    int found = -1;
    std::string tags;
    for (const perception::TagMount& m : item.tags) {
      tags += (tags.empty() ? "" : ", ") + tag_text(m);
      for (std::size_t s = 0; s < configs.size(); ++s) {
        if (!same_tag(m, configs[s].tag)) continue;
        if (found >= 0 && found != int(s)) {
          throw std::invalid_argument("scene file '" + registry_name + "': " + what + " '" + item.name +
                                      "' carries the tags of two " + what + "s of scenario '" +
                                      scenario_path + "'");
        }
        found = int(s);
      }
    }
    if (found < 0) {
      std::string known;
      for (const Config& c : configs) {
        known += (known.empty() ? "" : ", ") + c.name + " (" + c.tag.family + ":" + std::to_string(c.tag.id) + ")";
      }
      throw std::invalid_argument("scene file '" + registry_name + "' disagrees with scenario '" +
                                  scenario_path + "': " + what + " '" + item.name + "' (tags " + tags +
                                  ") is none of the scenario's " + what + "s: " + known);
    }
    if (used[found] >= 0) {
      throw std::invalid_argument("scene file '" + registry_name + "': " + what + "s '" +
                                  registry.items[used[found]].name + "' and '" + item.name +
                                  "' are both " + configs[found].name + " of scenario '" + scenario_path + "'");
    }
    used[found] = int(r);
    out.push_back({r, std::size_t(found)});
  }
  return out;
}

}  // namespace

SceneMatch match_scene(const perception::SceneRegistry& registry, const Scenario& scenario,
                       const std::string& registry_name) {
  SceneMatch m;
  m.objects = match_kind(registry, perception::SceneItemKind::kObject, scenario.sim.objects,
                         scenario.path, registry_name);
  m.bins = match_kind(registry, perception::SceneItemKind::kBin, scenario.sim.bins, scenario.path,
                      registry_name);
  if (m.objects.empty() || m.bins.empty()) {
    throw std::invalid_argument("scene file '" + registry_name + "' lists no " +
                                (m.objects.empty() ? "object" : "bin") +
                                ": a demonstration needs objects and bins");
  }
  if (!registry.world_tag) {
    throw std::invalid_argument("scene file '" + registry_name +
                                "' has no world tag (world: tag:): object positions on the table "
                                "need it");
  }
  return m;
}

Scenario execution_scenario(const Scenario& scenario, const SceneMatch& match,
                            const ObservedScene& observed) {
  Scenario s = scenario;
  s.sim.objects.clear();
  s.regions.clear();
  for (std::size_t k = 0; k < match.objects.size(); ++k) {
    if (k >= observed.objects.size() || !observed.objects[k]) continue;
    sim::ObjectConfig o = scenario.sim.objects[match.objects[k].scenario];
    const vpHomogeneousMatrix& w_M_o = *observed.objects[k];
    o.w_M_o = sim::rest_pose(o, w_M_o[0][3], w_M_o[1][3], std::atan2(w_M_o[1][0], w_M_o[0][0]));
    s.sim.objects.push_back(o);
    s.regions.push_back(scenario.regions.empty() ? PlacementRegion{} : scenario.regions[match.objects[k].scenario]);
  }
  for (std::size_t k = 0; k < match.bins.size(); ++k) {
    if (k >= observed.bins.size() || !observed.bins[k]) continue;
    const vpHomogeneousMatrix& w_M_k = *observed.bins[k];
    sim::BinConfig& b = s.sim.bins[match.bins[k].scenario];
    b.w_M_k = vpHomogeneousMatrix(w_M_k[0][3], w_M_k[1][3], 0, 0, 0, std::atan2(w_M_k[1][0], w_M_k[0][0]));
  }
  s.randomisation = Randomisation{};
  s.randomisation.positions = false;
  try {
    s.sim.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("the poses seen in the video do not give a valid scene in scenario '" +
                                scenario.path + "': " + e.what());
  }
  return s;
}

}  // namespace vbc::app
