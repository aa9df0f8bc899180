#include "vbc/app/io/class_bins.hpp"

#include <algorithm>
#include <stdexcept>

#include "vbc/control/phase.hpp"
#include "vbc/policy/dataset.hpp"

namespace vbc::app {

namespace {

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return "[" + s + "]";
}

}  // namespace

ClassBins match_classes(const policy::ModelInfo& model, const std::string& model_dir,
                        const Scenario& scenario) {
  auto fail = [&](const std::string& why) {
    throw std::invalid_argument("model '" + model_dir + "' does not fit scenario '" + scenario.path +
                                "': " + why);
  };
  ClassBins out;
  for (std::size_t h = 0; h < model.heads.size(); ++h) {
    if (model.heads[h].name == policy::kObjectHead) out.object_head = static_cast<int>(h);
    if (model.heads[h].name == policy::kActionHead) out.action_head = static_cast<int>(h);
  }
  if (out.object_head < 0 || out.action_head < 0) {
    fail("it needs both an 'object' and an 'action' head (train it on an episode dataset)");
  }
  std::vector<std::string> phases;
  for (const auto& p : control::kPhaseNames) phases.emplace_back(p);
  const auto& actions = model.heads[static_cast<std::size_t>(out.action_head)].classes;
  if (actions != phases) {
    fail("its action classes " + joined(actions) + " are not the skill's phases " + joined(phases));
  }
  const sim::SimConfig& cell = scenario.sim;
  std::vector<std::string> accepted;
  for (const auto& b : cell.bins) {
    for (const auto& c : b.classes) {
      if (std::find(accepted.begin(), accepted.end(), c) == accepted.end()) accepted.push_back(c);
    }
  }
  out.classes = model.heads[static_cast<std::size_t>(out.object_head)].classes;
  for (const std::string& c : out.classes) {
    int bin = -1;
    for (std::size_t b = 0; b < cell.bins.size() && bin < 0; ++b) {
      const auto& cls = cell.bins[b].classes;
      if (std::find(cls.begin(), cls.end(), c) != cls.end()) bin = static_cast<int>(b);
    }
    if (bin < 0) fail("no bin accepts its object class '" + c + "' (the bins accept " + joined(accepted) + ")");
    const auto proto = std::find_if(cell.objects.begin(), cell.objects.end(),
                                    [&](const sim::ObjectConfig& o) { return o.class_name == c; });
    if (proto == cell.objects.end()) {
      fail("no object of its class '" + c + "' in the scenario to take the shape and size from");
    }
    out.bin.push_back(bin);
    out.geometry.push_back(*proto);
  }
  for (const sim::ObjectConfig& o : cell.objects) {
    if (std::find(out.classes.begin(), out.classes.end(), o.class_name) == out.classes.end()) {
      fail("object '" + o.name + "' has class '" + o.class_name + "', not one of the model's " +
           joined(out.classes));
    }
  }
  return out;
}

}  // namespace vbc::app
