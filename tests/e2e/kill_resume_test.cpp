// The kill harness of crash-safe files (issue 14, label slow): `vbc collect`, `vbc train` and
// `vbc sim --record` killed with SIGKILL at random moments. After each kill, every file left
// must verify (a dataset whose episodes are whole, a checkpoint that loads, no half model);
// the rerun of the same command must then finish the job with the very files, byte for byte,
// that an uninterrupted run writes (the episodes' sizes and CRC-32 by seed, the model, the
// report). The expectation is the uninterrupted run, made first, not the code's own output.
//
// VBC_KILL_COUNT   kills per command (default 20; CI does not run this test)
// VBC_KILL_SEED    seed of the random moments (default 14)
// VBC_KILL_REPORT  write every kill's row and the totals as JSON to this file

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../support/run_command.hpp"
#include "../support/short_scenario.hpp"
#include "vbc/policy/dataset.hpp"
#include "vbc/policy/verify_dataset.hpp"

namespace vbc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::atoi(v) : fallback;
}

// The command runs as the child itself (exec), so that the kill hits vbc, not a shell; its
// --jobs workers must then die with it (PR_SET_PDEATHSIG).
pid_t spawn(const std::string& command) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const std::string line = "exec " + command + " >/dev/null 2>&1";
    ::execl("/bin/sh", "sh", "-c", line.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

// Waits up to `seconds`; true when the process ended by itself before (then no kill).
bool ended_within(pid_t pid, double seconds) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

// No process whose command line names `marker` (the command's output folder) is left: the
// --jobs workers of a killed parent included. Read from /proc, not pgrep, whose own shell
// would match.
bool no_process_left(const std::string& marker) {
  for (int i = 0; i < 200; ++i) {
    bool found = false;
    for (const auto& e : fs::directory_iterator("/proc")) {
      const std::string name = e.path().filename().string();
      if (name.find_first_not_of("0123456789") != std::string::npos || std::stoi(name) == ::getpid()) continue;
      std::ifstream in(e.path() / "cmdline", std::ios::binary);
      std::string cmdline((std::istreambuf_iterator<char>(in)), {});
      if (cmdline.find(marker) != std::string::npos) {
        found = true;
        break;
      }
    }
    if (!found) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

// Ran to its end: success, or a task not achieved (exit 3: a short episode places nothing).
bool ran_to_the_end(int exit_code) { return exit_code == 0 || exit_code == 3; }

using Digests = std::map<std::uint64_t, std::map<std::string, policy::FileDigest>>;

Digests digests_by_seed(const fs::path& root) {
  Digests d;
  for (const fs::path& dir : policy::episode_folders(root)) {
    const policy::EpisodeInfo e = policy::read_episode_info(dir / "episode.json");
    d[e.seed] = e.files;
  }
  return d;
}

std::string bytes_of(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

json report_without_timing(const fs::path& file) {
  json j = json::parse(std::ifstream(file));
  j.erase("timing");
  return j;
}

// A dataset on disk as it must be: verifies, and every episode it holds is the reference's
// episode of that seed (all of them when `complete`).
std::string dataset_problem(const fs::path& root, const Digests& reference, bool complete) {
  if (!fs::exists(root / "dataset.json")) return complete ? "no dataset" : "";
  const policy::DatasetCheck check = policy::verify_episode_dataset(root);
  if (!check.ok()) return check.problems.front();
  const Digests now = digests_by_seed(root);
  for (const auto& [seed, files] : now) {
    const auto ref = reference.find(seed);
    if (ref == reference.end()) return "seed " + std::to_string(seed) + " is not one of the run's";
    if (ref->second != files) return "seed " + std::to_string(seed) + ": files differ from the uninterrupted run's";
  }
  if (complete && now.size() != reference.size()) {
    return std::to_string(now.size()) + " episodes, the uninterrupted run has " + std::to_string(reference.size());
  }
  if (complete && !check.interrupted.empty()) return "an unfinished episode folder is left";
  return "";
}

class KillResume : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vbc_kill_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // sort3 cut to 4 simulated seconds: several episodes, each finished, per run.
    test::write_short_sort3(dir_ / "short.yaml", 4.0);
    kills_ = env_int("VBC_KILL_COUNT", 20);
    rng_.seed(static_cast<unsigned>(env_int("VBC_KILL_SEED", 14)));
  }
  void TearDown() override {
    fs::remove_all(dir_);
    if (const char* out = std::getenv("VBC_KILL_REPORT")) {
      json j = json::object();
      if (fs::exists(out)) j = json::parse(std::ifstream(out));
      for (auto it = table_.begin(); it != table_.end(); ++it) j[it.key()] = it.value();
      std::ofstream(out) << j.dump(2) << "\n";
    }
  }

  // Runs `command(target)` into `reference` uninterrupted, timed; then `kills_` times into a
  // fresh target: start, kill at a random moment of the reference's duration, check, rerun,
  // check. `check(target, complete)` returns "" or the problem.
  void harness(const std::string& name, const std::function<std::string(const fs::path&)>& command,
               const std::function<std::string(const fs::path&, bool)>& check) {
    const fs::path reference = dir_ / (name + "_reference");
    const auto t0 = Clock::now();
    const auto r = test::run_command(command(reference));
    ASSERT_TRUE(ran_to_the_end(r.exit_code)) << r.output;
    const double duration = std::chrono::duration<double>(Clock::now() - t0).count();
    // Moments over the whole run; a run that ends before its moment (the machine was quicker
    // than for the reference) is not a kill: another moment is drawn, until `kills_` kills.
    std::uniform_real_distribution<double> moment(0.0, duration);
    json rows = json::array();
    int passed = 0, killed = 0, attempts = 0;
    while (killed < kills_ && attempts < 3 * kills_) {
      const int k = attempts++;
      const fs::path target = dir_ / (name + "_" + std::to_string(k));
      const double at = moment(rng_);
      const pid_t pid = spawn(command(target));
      if (ended_within(pid, at)) {
        rows.push_back({{"attempt", k}, {"at_s", at}, {"killed", false}});
        fs::remove_all(target);
        fs::remove_all(target.string() + ".partial");
        continue;
      }
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
      ++killed;
      std::string problem;
      if (!no_process_left(target.string())) problem = "a process of the killed command still runs";
      if (problem.empty()) problem = check(target, false);
      const std::string after_kill = problem;
      if (problem.empty()) {
        const auto rerun = test::run_command(command(target));
        if (!ran_to_the_end(rerun.exit_code)) problem = "the rerun failed: " + rerun.output.substr(0, 400);
      }
      if (problem.empty()) problem = check(target, true);
      rows.push_back({{"attempt", k}, {"at_s", at}, {"killed", true}, {"files_after_kill", after_kill.empty() ? "ok" : after_kill},
                      {"resumed", problem.empty() ? "ok" : problem}});
      EXPECT_EQ(problem, "") << name << " kill " << k << " at " << at << " s";
      passed += problem.empty() ? 1 : 0;
      fs::remove_all(target);
      fs::remove_all(target.string() + ".partial");
    }
    EXPECT_EQ(killed, kills_) << name << ": the runs kept ending before their moment";
    table_[name] = {{"kills", killed}, {"passed", passed}, {"runs_that_ended_first", attempts - killed},
                    {"reference_s", duration}, {"rows", rows}};
    std::printf("%s: %d of %d kills verified and resumed (%d more runs ended before their moment; reference %.1f s)\n",
                name.c_str(), passed, killed, attempts - killed, duration);
  }

  fs::path dir_;
  int kills_ = 20;
  std::mt19937 rng_;
  json table_ = json::object();
};

TEST_F(KillResume, CollectResumesToTheUninterruptedDataset) {
  const std::string scenario = (dir_ / "short.yaml").string();
  Digests reference;
  auto command = [&](const fs::path& out) {
    return std::string(VBC_BINARY) + " collect --scenario " + scenario + " --seed 40 --episodes 6 --jobs 2 --out " +
           out.string();
  };
  harness("collect", command, [&](const fs::path& target, bool complete) {
    if (reference.empty()) reference = digests_by_seed(dir_ / "collect_reference");
    return dataset_problem(target, reference, complete);
  });
}

TEST_F(KillResume, SimRecordResumesToTheUninterruptedReport) {
  const std::string scenario = (dir_ / "short.yaml").string();
  Digests reference;
  json reference_report;
  auto command = [&](const fs::path& out) {
    return std::string(VBC_BINARY) + " sim --scenario " + scenario + " --policy scripted --seed 60 --episodes 6 --jobs 2 --record " +
           out.string() + " --json " + out.string() + ".json";
  };
  harness("sim_record", command, [&](const fs::path& target, bool complete) -> std::string {
    if (reference.empty()) {
      reference = digests_by_seed(dir_ / "sim_record_reference");
      reference_report = report_without_timing(dir_ / "sim_record_reference.json");
    }
    std::string problem = dataset_problem(target, reference, complete);
    if (!problem.empty() || !complete) return problem;
    if (report_without_timing(target.string() + ".json") != reference_report) return "the report differs";
    return "";
  });
}

TEST_F(KillResume, TrainResumesToTheUninterruptedModel) {
  // The data: a short collection, made once.
  const fs::path data = dir_ / "data";
  const auto r = test::run_command(std::string(VBC_BINARY) + " collect --scenario " + (dir_ / "short.yaml").string() +
                                   " --seed 80 --episodes 4 --out " + data.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto command = [&](const fs::path& out) {
    return std::string(VBC_BINARY) + " train --data " + data.string() +
           " --input-size 32 --epochs 8 --batch 16 --threads 1 --out " + out.string();
  };
  harness("train", command, [&](const fs::path& target, bool complete) -> std::string {
    const fs::path ref = dir_ / "train_reference";
    const fs::path partial = target.string() + ".partial";
    if (!complete) {
      // A checkpoint left behind loads (export reads all of it); a model is whole or absent.
      if (fs::exists(partial / "checkpoint.pt")) {
        const auto e = test::run_command(std::string(VBC_BINARY) + " export --checkpoint " + (partial / "checkpoint.pt").string() +
                                         " --out " + (dir_ / "exported").string());
        fs::remove_all(dir_ / "exported");
        if (e.exit_code != 0) return "the checkpoint does not load: " + e.output.substr(0, 300);
      }
      if (!fs::exists(target)) return "";
    }
    for (const char* f : {"model.onnx", "model.json"}) {
      if (!fs::exists(target / f)) return std::string("the model has no ") + f;
      if (bytes_of(target / f) != bytes_of(ref / f)) return std::string(f) + " differs from the uninterrupted run's";
    }
    if (complete && fs::exists(partial)) return "the run's .partial folder is left";
    return "";
  });
}

}  // namespace
}  // namespace vbc
