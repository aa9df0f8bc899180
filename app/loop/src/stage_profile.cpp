#include "vbc/app/loop/stage_profile.hpp"

#include <ctime>
#include <filesystem>
#include <fstream>

#include <unistd.h>

namespace vbc::app {

void StageProfile::add(const std::string& stage, double cpu_s, double wall_s) {
  Totals& t = stages_[stage];
  t.cpu_s += cpu_s;
  t.wall_s += wall_s;
  ++t.calls;
}

void StageProfile::merge(const StageProfile& other) {
  for (const auto& [name, t] : other.stages_) {
    Totals& mine = stages_[name];
    mine.cpu_s += t.cpu_s;
    mine.wall_s += t.wall_s;
    mine.calls += t.calls;
  }
}

nlohmann::json StageProfile::to_json() const {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, t] : stages_) j[name] = {{"cpu_s", t.cpu_s}, {"wall_s", t.wall_s}, {"calls", t.calls}};
  return j;
}

StageProfile StageProfile::from_json(const nlohmann::json& j) {
  StageProfile p;
  for (auto it = j.begin(); it != j.end(); ++it) {
    p.stages_[it.key()] = {it.value().at("cpu_s").get<double>(), it.value().at("wall_s").get<double>(),
                           it.value().at("calls").get<long>()};
  }
  return p;
}

double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

double process_resident_mib() {
  std::ifstream statm("/proc/self/statm");
  long pages_total = 0, pages_resident = 0;
  if (!(statm >> pages_total >> pages_resident)) return 0;
  return double(pages_resident) * double(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

int process_open_files() {
  std::error_code ec;
  int n = 0;
  for (std::filesystem::directory_iterator it("/proc/self/fd", ec), end; !ec && it != end; it.increment(ec)) ++n;
  return ec ? -1 : n - 1;  // less the iterator's own descriptor
}

ScopedStage::ScopedStage(StageProfile* profile, std::string_view stage) : profile_(profile) {
  if (profile_ == nullptr) return;
  stage_ = stage;
  cpu0_ = process_cpu_seconds();
  wall0_ = std::chrono::steady_clock::now();
}

ScopedStage::~ScopedStage() {
  if (profile_ == nullptr) return;
  profile_->add(stage_, process_cpu_seconds() - cpu0_,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count());
}

}  // namespace vbc::app
