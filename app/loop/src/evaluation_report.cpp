#include "vbc/app/loop/evaluation_report.hpp"

#include <algorithm>
#include <optional>
#include <set>
#include <stdexcept>

#include "vbc/app/loop/expert_policy.hpp"

namespace vbc::app {

using nlohmann::json;

ReportMeta report_meta(const Scenario& scenario, const Policy& policy, const FaultSpec& faults) {
  return {scenario.name, policy.name(), policy.uses(), policy.report_config(),
          faults.any() ? faults.to_json() : json(nullptr)};
}

json meta_json(const ReportMeta& m) {
  json j = {{"scenario", m.scenario}, {"policy", m.policy}, {"uses", m.uses}, {"policy_config", m.policy_config}};
  if (!m.faults.is_null()) j["faults"] = m.faults;
  return j;
}

ReportMeta meta_from_json(const json& j) {
  ReportMeta m;
  m.scenario = j.at("scenario").get<std::string>();
  m.policy = j.at("policy").get<std::string>();
  m.uses = j.at("uses").get<std::vector<std::string>>();
  m.policy_config = j.value("policy_config", json::object());
  if (j.contains("faults")) m.faults = j["faults"];
  return m;
}

json episode_record(const EpisodeResult& r) {
  json placed = json::array();
  for (const Placement& p : r.placed) {
    placed.push_back({{"object", p.object},
                      {"class", p.class_name},
                      {"bin", p.bin.empty() ? json(nullptr) : json(p.bin)},
                      {"correct", p.correct},
                      {"error_m", p.error_m}});
  }
  json j = {{"seed", r.seed},
            {"success", r.success},
            {"duration_s", r.duration_s},
            {"sim_time_s", r.sim_time_s},
            {"timed_out", r.timed_out},
            {"arm_clear", r.arm_clear},
            {"placed", placed},
            {"integrator_steps", r.integrator_steps},
            {"command", {{"max_speed_fraction", r.max_speed_fraction}, {"max_acceleration_rad_s2", r.max_acceleration}}},
            {"grasps_slipped", r.grasps_slipped},
            {"grasps_overloaded", r.grasps_overloaded},
            {"stalled", r.stalled},
            {"policy_stats", r.policy_stats}};
  if (r.stalled) j["stall"] = r.stall;
  return j;
}

json episode_timing(const EpisodeResult& r) {
  json j = {{"seed", r.seed},
            {"wall_time_s", r.wall_time_s},
            {"resident_mib", r.resident_mib},
            {"open_files", r.open_files}};
  if (!r.profile.stages().empty()) j["profile"] = r.profile.to_json();
  return j;
}

json profile_summary(const json& episode_timings, double sim_time_s) {
  StageProfile total;
  bool any = false;
  for (const json& e : episode_timings) {
    if (!e.contains("profile")) continue;
    total.merge(StageProfile::from_json(e["profile"]));
    any = true;
  }
  if (!any) return nullptr;
  // What the named top-level stages leave of the episode: set-up, world state, bookkeeping.
  const auto& all = total.stages();
  if (const auto episode = all.find("episode"); episode != all.end()) {
    double cpu = episode->second.cpu_s, wall = episode->second.wall_s;
    for (const auto& [name, t] : all) {
      if (name != "episode" && name.find('/') == std::string::npos) {
        cpu -= t.cpu_s;
        wall -= t.wall_s;
      }
    }
    total.add("other", cpu, wall);
  }
  json stages = json::object();
  for (const auto& [name, t] : total.stages()) {
    stages[name] = {{"cpu_s", t.cpu_s},
                    {"wall_s", t.wall_s},
                    {"calls", t.calls},
                    {"cpu_s_per_sim_s", sim_time_s > 0 ? t.cpu_s / sim_time_s : 0.0}};
  }
  return {{"sim_time_s", sim_time_s}, {"stages", stages}};
}

void sort_by_seed(std::vector<json>& entries) {
  std::stable_sort(entries.begin(), entries.end(), [](const json& a, const json& b) {
    return a.at("seed").get<std::uint64_t>() < b.at("seed").get<std::uint64_t>();
  });
}

void add_stats(json& a, const json& b) {
  if (a.is_null()) {
    a = b;
    return;
  }
  if (a.is_object() && b.is_object()) {
    for (auto it = b.begin(); it != b.end(); ++it) add_stats(a[it.key()], it.value());
  } else if (a.is_array() && b.is_array()) {
    for (const json& x : b) a.push_back(x);
  } else if (a.is_number_integer() && b.is_number_integer()) {
    a = a.get<long long>() + b.get<long long>();
  } else if (a.is_number() && b.is_number()) {
    a = a.get<double>() + b.get<double>();
  } else {
    a = b;
  }
}

std::vector<GraspAlignment> grasps_from_json(const json& grasps) {
  std::vector<GraspAlignment> out;
  for (const json& g : grasps) {
    GraspAlignment a;
    a.seed = g.at("seed").get<std::uint64_t>();
    a.object = g.at("object").get<std::string>();
    a.horizontal_m = g.at("horizontal_m").get<double>();
    a.vertical_m = g.at("vertical_m").get<double>();
    a.yaw_rad = g.at("yaw_rad").get<double>();
    out.push_back(a);
  }
  return out;
}

json build_report(const ReportMeta& meta, std::vector<json> records, const json& timing) {
  sort_by_seed(records);
  int successes = 0, slipped = 0, overloaded = 0;
  double sim_time = 0;
  json worst = {{"max_speed_fraction", 0.0}, {"max_acceleration_rad_s2", 0.0}};
  json stats = json::object();
  for (std::size_t i = 0; i < records.size(); ++i) {
    const json& r = records[i];
    if (i > 0 && r.at("seed") == records[i - 1].at("seed")) {
      throw std::invalid_argument("episode seed " + r.at("seed").dump() + " appears twice in the report");
    }
    successes += r.at("success").get<bool>() ? 1 : 0;
    sim_time += r.at("sim_time_s").get<double>();
    add_stats(stats, r.value("policy_stats", json::object()));
    slipped += r.value("grasps_slipped", 0);
    overloaded += r.value("grasps_overloaded", 0);
    if (r.contains("command")) {
      for (const char* k : {"max_speed_fraction", "max_acceleration_rad_s2"}) {
        if (r["command"].value(k, 0.0) > worst[k].get<double>()) {
          worst[k] = r["command"][k];
          worst[std::string(k) + "_seed"] = r.at("seed");
        }
      }
    }
  }
  const int episodes = static_cast<int>(records.size());
  json report = {{"episodes", episodes},
                 {"successes", successes},
                 {"success_rate", episodes ? double(successes) / episodes : 0.0},
                 {"sim_time_s", sim_time},
                 {"worst_command", worst},
                 {"grasps_slipped", slipped},
                 {"grasps_overloaded", overloaded}};
  const json meta_fields = meta_json(meta);  // a named value: items() does not extend a temporary's life
  for (auto it = meta_fields.begin(); it != meta_fields.end(); ++it) report[it.key()] = it.value();
  for (auto it = stats.begin(); it != stats.end(); ++it) {
    if (it.key() == "grasps") {
      report["grasp_alignment"] = grasp_alignment_report(grasps_from_json(it.value()));
    } else {
      report[it.key()] = it.value();
    }
  }
  for (auto it = meta.policy_config.begin(); it != meta.policy_config.end(); ++it) {
    add_stats(report[it.key()], it.value());
  }
  report["episodes_detail"] = std::move(records);
  report["timing"] = timing;
  if (timing.contains("episodes")) {
    const json profile = profile_summary(timing["episodes"], sim_time);
    if (!profile.is_null()) report["timing"]["profile"] = profile;
  }
  return report;
}

json merge_reports(const std::vector<json>& reports, const std::vector<std::string>& where) {
  if (reports.empty()) throw std::invalid_argument("merge: no report given");
  auto name = [&](std::size_t i) { return i < where.size() ? "'" + where[i] + "'" : "report " + std::to_string(i); };
  std::vector<json> records;
  std::optional<ReportMeta> meta;
  double wall = 0;
  std::vector<json> episode_walls;
  std::set<std::uint64_t> seeds;
  for (std::size_t i = 0; i < reports.size(); ++i) {
    const json& r = reports[i];
    if (!r.is_object() || !r.contains("episodes_detail") || !r.contains("policy")) {
      throw std::invalid_argument("merge: " + name(i) + " is not a vbc sim report (no episodes_detail)");
    }
    ReportMeta m;
    try {
      m = meta_from_json(r);
    } catch (const json::exception& e) {
      throw std::invalid_argument("merge: " + name(i) + ": " + e.what());
    }
    if (!meta) {
      meta = m;
    } else if (m.scenario != meta->scenario || m.policy != meta->policy || m.uses != meta->uses ||
               m.policy_config != meta->policy_config) {
      throw std::invalid_argument("merge: " + name(i) + " evaluates scenario '" + m.scenario + "' with '" +
                                  m.policy + "', the first report scenario '" + meta->scenario + "' with '" +
                                  meta->policy + "'");
    }
    for (const json& e : r.at("episodes_detail")) {
      const auto seed = e.at("seed").get<std::uint64_t>();
      if (!seeds.insert(seed).second) {
        throw std::invalid_argument("merge: episode seed " + std::to_string(seed) + " is in two reports (" +
                                    name(i) + " and an earlier one)");
      }
      records.push_back(e);
    }
    const json timing = r.value("timing", json::object());
    wall = std::max(wall, timing.value("wall_time_s", 0.0));
    for (const json& e : timing.value("episodes", json::array())) episode_walls.push_back(e);
  }
  sort_by_seed(episode_walls);
  const json timing = {{"wall_time_s", wall}, {"parts", reports.size()}, {"episodes", episode_walls}};
  return build_report(*meta, std::move(records), timing);
}

json without_timing(json report) {
  report.erase("timing");
  return report;
}

}  // namespace vbc::app
