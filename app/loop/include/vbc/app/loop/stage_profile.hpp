#pragma once
/// @file
/// Where a closed-loop episode's time goes (`vbc sim --profile`): CPU and wall seconds summed
/// per named stage ("physics", "render scene", "tag detection", "cnn", ...). CPU time is the
/// whole process's, so work a stage hands to helper threads (llvmpipe's rasteriser, OpenCV's
/// pool) counts in that stage. Stages nest by name: "policy/cnn" is part of "policy", whose
/// time includes it.

#include <chrono>
#include <map>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace vbc::app {

class StageProfile {
 public:
  struct Totals {
    double cpu_s = 0;
    double wall_s = 0;
    long calls = 0;
  };

  void add(const std::string& stage, double cpu_s, double wall_s);
  const std::map<std::string, Totals>& stages() const { return stages_; }
  /// Adds every stage of `other` into this one.
  void merge(const StageProfile& other);
  /// {"<stage>": {"cpu_s", "wall_s", "calls"}} (json_of and from_json round-trip).
  nlohmann::json to_json() const;
  static StageProfile from_json(const nlohmann::json& j);

 private:
  std::map<std::string, Totals> stages_;
};

/// This process's CPU time so far [s] (all threads).
double process_cpu_seconds();
/// This process's resident memory [MiB] (/proc/self/statm; 0 where unreadable).
double process_resident_mib();
/// This process's open file descriptors (/proc/self/fd; -1 where unreadable).
int process_open_files();

/// Times its scope into `profile` under `stage`; does nothing, and copies nothing, when
/// `profile` is null (it sits on the loop's every tick).
class ScopedStage {
 public:
  ScopedStage(StageProfile* profile, std::string_view stage);
  ~ScopedStage();
  ScopedStage(const ScopedStage&) = delete;
  ScopedStage& operator=(const ScopedStage&) = delete;

 private:
  StageProfile* profile_;
  std::string stage_;
  double cpu0_ = 0;
  std::chrono::steady_clock::time_point wall0_;
};

}  // namespace vbc::app
