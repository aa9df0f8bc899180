#include "vbc/app/io/scenario_registry.hpp"

#include <stdexcept>

#include "vbc/perception/tag_family.hpp"
#include "vbc/sim/tag_texture.hpp"

namespace vbc::app {

namespace {

perception::TagMount mount(const sim::TagConfig& tag, const vpHomogeneousMatrix& x_M_tag) {
  perception::TagMount m;
  m.family = perception::parse_tag_family(tag.family);
  m.id = tag.id;
  m.size_m = tag.size;
  m.t_M_o = x_M_tag.inverse();
  return m;
}

}  // namespace

perception::SceneRegistry registry_from_scenario(const sim::SimConfig& cell) {
  perception::SceneRegistry r;
  r.world_tag = mount(cell.table.reference_tag,
                      cell.table.w_M_r * vpHomogeneousMatrix(0, 0, 0.0006, 0, 0, 0));
  for (const sim::ObjectConfig& o : cell.objects) {
    perception::SceneItem item;
    item.name = o.name;
    item.kind = perception::SceneItemKind::kObject;
    item.class_name = o.class_name;
    item.tags.push_back(mount(o.tag, sim::object_M_tag(o)));
    r.items.push_back(item);
  }
  for (const sim::BinConfig& b : cell.bins) {
    perception::SceneItem item;
    item.name = b.name;
    item.kind = perception::SceneItemKind::kBin;
    for (const std::string& c : b.classes) item.class_name += (item.class_name.empty() ? "" : ",") + c;
    item.tags.push_back(mount(b.tag, sim::bin_M_tag(b)));
    r.items.push_back(item);
  }
  r.validate();
  return r;
}

CameraFile scene_camera_file(const Scenario& scenario) {
  for (const ScenarioCamera& c : scenario.cameras) {
    if (c.on_wrist) continue;
    return CameraFile{c.view.cam, c.view.width, c.view.height, c.name};
  }
  throw std::invalid_argument("scenario '" + scenario.path + "' has no fixed (scene) camera");
}

}  // namespace vbc::app
