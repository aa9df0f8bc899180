#include "vbc/app/video/demo_model.hpp"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include <spdlog/spdlog.h>

#include "vbc/app/io/assets.hpp"
#include "vbc/control/phase.hpp"
#include "vbc/policy/model_info.hpp"

namespace vbc::app {

namespace fs = std::filesystem;

std::optional<policy::PolicyModel> load_demo_model(const fs::path& model_dir, bool given,
                                                   const Scenario& scenario, const SceneMatch& match,
                                                   std::string* note) {
  const fs::path dir = model_dir.empty() ? assets_dir() / "models" / "default" : model_dir;
  if (!given && !fs::exists(dir / "model.json")) {
    *note = "no model: the bundled default " + dir.string() +
            " is not there; object classes come from the scene file, actions are not classified";
    return std::nullopt;
  }
  const policy::ModelInfo info = policy::read_model_info(dir);  // checked before the network loads
  const policy::HeadSpec* object = nullptr;
  const policy::HeadSpec* action = nullptr;
  for (const auto& h : info.heads) {
    if (h.name == "object") object = &h;
    if (h.name == "action") action = &h;
  }
  if (!object || !action) {
    throw std::invalid_argument("model '" + dir.string() + "' has no 'object' and 'action' heads: not a pick-place policy");
  }
  std::vector<std::string> phases(control::kPhaseNames.begin(), control::kPhaseNames.end());
  if (action->classes != phases) {
    throw std::invalid_argument("model '" + dir.string() + "': its action classes are not the skill's phases (approach ... retreat)");
  }
  std::string missing, have;
  for (const auto& c : object->classes) have += (have.empty() ? "" : ", ") + c;
  for (const auto& m : match.objects) {
    const std::string& c = scenario.sim.objects[m.scenario].class_name;
    if (std::find(object->classes.begin(), object->classes.end(), c) == object->classes.end()) {
      missing += (missing.empty() ? "" : ", ") + c;
    }
  }
  if (!missing.empty()) {
    throw std::invalid_argument("model '" + dir.string() + "' classifies objects as {" + have +
                                "}, but scenario '" + scenario.path + "' has objects of class {" +
                                missing + "}: train a model on this scenario or pass another --model");
  }
  *note = "model " + dir.string();
  policy::PolicyModel model = policy::PolicyModel::load(dir);
  if (model.info().channels == 1) {
    spdlog::info("model '{}' was trained on grey images; each colour crop of the video is converted to grey",
                 dir.string());
  }
  return model;
}

}  // namespace vbc::app
