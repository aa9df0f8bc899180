#include "vbc/app/loop/shard.hpp"

#include <cstdlib>
#include <stdexcept>

namespace vbc::app {

int parse_count(const std::string& text, const std::string& what) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos || text.size() > 9) {
    throw std::invalid_argument(what + " = '" + text + "'. Violated constraint: a non-negative integer");
  }
  return std::stoi(text);
}

namespace {

Shard checked(int index, int count, const std::string& source, const std::string& what) {
  if (count < 1 || index < 0 || index >= count) {
    throw std::invalid_argument(what + " = " + std::to_string(index) + "/" + std::to_string(count) +
                                ". Violated constraint: 0 <= index < count");
  }
  return {index, count, source};
}

}  // namespace

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  if (slash == std::string::npos) {
    throw std::invalid_argument("--shard = '" + text + "'. Violated constraint: the form i/N, e.g. 0/4");
  }
  const int index = parse_count(text.substr(0, slash), "--shard index");
  const int count = parse_count(text.substr(slash + 1), "--shard count");
  return checked(index, count, "--shard", "--shard");
}

EnvLookup process_environment() {
  return [](const std::string& name) -> std::optional<std::string> {
    const char* v = std::getenv(name.c_str());
    if (v == nullptr) return std::nullopt;
    return std::string(v);
  };
}

Shard shard_from_environment(const EnvLookup& env) {
  auto get = [&](const std::string& name) { return env(name); };
  auto number = [&](const std::string& name) { return parse_count(*get(name), name); };
  auto require = [&](const std::string& name, const std::string& because) {
    if (!get(name)) throw std::invalid_argument(because + " is set but " + name + " is not");
  };

  if (get("SLURM_ARRAY_TASK_ID")) {
    // --array=a-b[:s]: shard (ID - MIN) / STEP of COUNT (the sbatch man page). A list such as
    // --array=1,5,15 has no uniform step: give --shard explicitly there.
    require("SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_ID");
    const int id = number("SLURM_ARRAY_TASK_ID");
    const int min = get("SLURM_ARRAY_TASK_MIN") ? number("SLURM_ARRAY_TASK_MIN") : 0;
    const int step = get("SLURM_ARRAY_TASK_STEP") ? number("SLURM_ARRAY_TASK_STEP") : 1;
    if (step < 1 || id < min || (id - min) % step != 0) {
      throw std::invalid_argument("SLURM_ARRAY_TASK_ID = " + std::to_string(id) +
                                  " is not MIN + k * STEP: give --shard i/N for an array list");
    }
    return checked((id - min) / step, number("SLURM_ARRAY_TASK_COUNT"), "slurm-array", "SLURM_ARRAY_TASK_*");
  }
  if (get("JOB_COMPLETION_INDEX")) {
    if (!get("VBC_SHARD_COUNT")) {
      throw std::invalid_argument(
          "JOB_COMPLETION_INDEX is set but VBC_SHARD_COUNT is not: Kubernetes does not tell a pod "
          "its Job's completions; set VBC_SHARD_COUNT to it in the pod template");
    }
    return checked(number("JOB_COMPLETION_INDEX"), number("VBC_SHARD_COUNT"), "kubernetes",
                   "JOB_COMPLETION_INDEX/VBC_SHARD_COUNT");
  }
  if (get("OMPI_COMM_WORLD_RANK")) {
    require("OMPI_COMM_WORLD_SIZE", "OMPI_COMM_WORLD_RANK");
    return checked(number("OMPI_COMM_WORLD_RANK"), number("OMPI_COMM_WORLD_SIZE"), "mpi", "OMPI_COMM_WORLD_*");
  }
  if (get("SLURM_PROCID") && get("SLURM_NTASKS")) {
    return checked(number("SLURM_PROCID"), number("SLURM_NTASKS"), "slurm-tasks", "SLURM_PROCID/SLURM_NTASKS");
  }
  return {};
}

Shard resolve_shard(const std::string& explicit_text, const EnvLookup& env) {
  return explicit_text.empty() ? shard_from_environment(env) : parse_shard(explicit_text);
}

}  // namespace vbc::app
