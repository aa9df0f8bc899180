#include "vbc/app/loop/evaluation.hpp"

#include <poll.h>
#include <sched.h>
#include <sys/prctl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <functional>
#include <map>
#include <stdexcept>
#include <thread>

#include <spdlog/spdlog.h>

#include "vbc/app/io/scenario_file.hpp"
#include "vbc/app/loop/expert_policy.hpp"
#include "vbc/app/loop/recorded_results.hpp"
#include "vbc/app/loop/stage_profile.hpp"
#include "vbc/policy/verify_dataset.hpp"
#include "vbc/policy/dataset.hpp"

namespace vbc::app {

namespace fs = std::filesystem;
using nlohmann::json;

int available_cores() {
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1u, std::thread::hardware_concurrency());
}

int default_jobs(const Shard& shard) { return shard.source == "mpi" ? 1 : available_cores(); }

namespace {

using Emit = std::function<void(const json& record, const json& timing)>;

using Recorded = std::map<std::uint64_t, RecordedEpisode>;

// Runs spec.seeds[i] for every i in `mine`, in this process; one already in `recorded` (an
// interrupted run's) gives its record instead.
ReportMeta run_here(const EvaluationSpec& spec, const std::vector<std::size_t>& mine, const Recorded& recorded,
                    const Emit& emit) {
  const Scenario scenario = load_scenario(spec.scenario);
  std::unique_ptr<Policy> policy = make_policy(spec.policy, spec.policy_options);
  if (auto* expert = dynamic_cast<ExpertPolicy*>(policy.get()); expert != nullptr && !spec.plots.empty()) {
    expert->set_plot_dir(spec.plots);
  }
  EpisodeRunner runner(scenario, spec.run);
  const bool record = !spec.run.record_dir.empty();
  const ReportMeta meta = report_meta(scenario, *policy, spec.run.faults);
  for (const std::size_t i : mine) {
    const std::uint64_t seed = spec.seeds[i];
    if (const auto kept = reusable_record(recorded, seed, meta)) {
      // Recorded by an earlier, interrupted run of the same command: its record stands.
      emit(*kept, json{{"seed", seed}, {"wall_time_s", 0.0}, {"resident_mib", process_resident_mib()},
                       {"open_files", process_open_files()}, {"reused", true}});
      continue;
    }
    std::optional<int> index;
    if (record) index = *spec.first_index + static_cast<int>(i);
    const EpisodeResult r = runner.run(*policy, seed, index);
    spdlog::debug("episode seed {}: {} in {:.1f} s sim, {:.1f} s wall, {} integrator steps", seed,
                  r.success ? "success" : "failure", r.duration_s, r.wall_time_s, r.integrator_steps);
    if (r.stalled) spdlog::warn("episode seed {}: {}", seed, r.stall);
    emit(episode_record(r), episode_timing(r));
  }
  policy->finish_run();
  runner.finish();
  return meta;
}

void write_all(int fd, const std::string& text) {
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) ::_exit(3);  // the parent is gone
    p += n;
    left -= std::size_t(n);
  }
}

// A forked worker: runs its episodes, one JSON line each, then {"meta"}; never returns.
[[noreturn]] void worker_main(const EvaluationSpec& spec, const std::vector<std::size_t>& mine, const Recorded& recorded,
                              int fd) {
  int code = 0;
  try {
    const ReportMeta meta = run_here(spec, mine, recorded, [&](const json& record, const json& timing) {
      write_all(fd, json{{"record", record}, {"timing", timing}}.dump() + "\n");
    });
    write_all(fd, json{{"meta", meta_json(meta)}}.dump() + "\n");
  } catch (const std::exception& e) {
    write_all(fd, json{{"error", e.what()}}.dump() + "\n");
    code = 1;
  }
  ::close(fd);
  ::_exit(code);  // no atexit handlers, no flushing of the parent's buffers
}

struct Worker {
  pid_t pid = -1;
  int fd = -1;
  std::string buffer;
  bool sent_meta = false;
};

void stop_workers(std::vector<Worker>& workers) {
  for (Worker& w : workers) {
    if (w.pid > 0) ::kill(w.pid, SIGTERM);
  }
  for (Worker& w : workers) {
    if (w.pid > 0) ::waitpid(w.pid, nullptr, 0);
    if (w.fd >= 0) ::close(w.fd);
    w.pid = -1;
    w.fd = -1;
  }
}

}  // namespace

EvaluationResult run_evaluation(const EvaluationSpec& in, const ProgressFactory& progress) {
  EvaluationSpec spec = in;
  if (spec.jobs < 1) {
    throw std::invalid_argument("--jobs = " + std::to_string(spec.jobs) + ". Violated constraint: jobs >= 1");
  }
  if (spec.jobs > 1 && !spec.run.video.empty()) {
    throw std::invalid_argument("--video writes one video of all episodes in order: it needs --jobs 1");
  }
  if (!spec.run.record_dir.empty()) {
    if (const std::size_t n = policy::remove_interrupted_writes(spec.run.record_dir)) {
      spdlog::info("removed {} unfinished episode(s) of an interrupted run from {}", n, spec.run.record_dir.string());
    }
    if (!spec.first_index) spec.first_index = policy::next_episode_index(spec.run.record_dir);
  }
  // Read once, before the workers fork: each takes the records of its own seeds.
  const Recorded recorded = spec.run.record_dir.empty() ? Recorded{} : recorded_episodes(spec.run.record_dir);
  const int jobs = std::min<int>(spec.jobs, std::max<std::size_t>(1, spec.seeds.size()));
  const auto wall0 = std::chrono::steady_clock::now();
  const auto bar = start_progress(progress, "sim", spec.seeds.size());
  EvaluationResult result;
  int successes = 0, finished = 0;
  auto take = [&](const json& record, const json& timing) {
    successes += record.at("success").get<bool>() ? 1 : 0;
    ++finished;
    result.records.push_back(record);
    result.timings.push_back(timing);
    bar->advance(1, std::to_string(successes) + "/" + std::to_string(finished) + " ok");
  };

  if (jobs == 1) {
    std::vector<std::size_t> all(spec.seeds.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    result.meta = run_here(spec, all, recorded, take);
  } else {
    std::vector<Worker> workers(static_cast<std::size_t>(jobs));
    for (int j = 0; j < jobs; ++j) {
      std::vector<std::size_t> mine;
      for (std::size_t i = std::size_t(j); i < spec.seeds.size(); i += std::size_t(jobs)) mine.push_back(i);
      int fds[2];
      if (::pipe(fds) != 0) {
        stop_workers(workers);
        throw std::runtime_error(std::string("--jobs: cannot create a pipe: ") + std::strerror(errno));
      }
      const pid_t parent = ::getpid();
      const pid_t pid = ::fork();
      if (pid < 0) {
        ::close(fds[0]);
        ::close(fds[1]);
        stop_workers(workers);
        throw std::runtime_error(std::string("--jobs: cannot start a worker: ") + std::strerror(errno));
      }
      if (pid == 0) {
        // A worker dies with its parent (a killed `vbc sim`): none goes on writing episodes
        // that the rerun of the command records as well.
        ::prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (::getppid() != parent) ::_exit(3);
        ::close(fds[0]);
        for (int k = 0; k < j; ++k) ::close(workers[std::size_t(k)].fd);
        worker_main(spec, mine, recorded, fds[1]);
      }
      ::close(fds[1]);
      workers[std::size_t(j)].pid = pid;
      workers[std::size_t(j)].fd = fds[0];
    }
    std::optional<json> meta;
    try {
      std::size_t open = workers.size();
      while (open > 0) {
        std::vector<pollfd> fds;
        std::vector<Worker*> who;
        for (Worker& w : workers) {
          if (w.fd >= 0) {
            fds.push_back({w.fd, POLLIN, 0});
            who.push_back(&w);
          }
        }
        if (::poll(fds.data(), fds.size(), -1) < 0) {
          if (errno == EINTR) continue;
          throw std::runtime_error(std::string("--jobs: poll failed: ") + std::strerror(errno));
        }
        for (std::size_t k = 0; k < fds.size(); ++k) {
          if (fds[k].revents == 0) continue;
          Worker& w = *who[k];
          char chunk[65536];
          const ssize_t n = ::read(w.fd, chunk, sizeof chunk);
          if (n < 0 && errno == EINTR) continue;
          if (n <= 0) {
            ::close(w.fd);
            w.fd = -1;
            --open;
            continue;
          }
          w.buffer.append(chunk, std::size_t(n));
          std::size_t eol;
          while ((eol = w.buffer.find('\n')) != std::string::npos) {
            const json line = json::parse(w.buffer.substr(0, eol));
            w.buffer.erase(0, eol + 1);
            if (line.contains("record")) {
              take(line.at("record"), line.at("timing"));
            } else if (line.contains("meta")) {
              meta = line.at("meta");
              w.sent_meta = true;
            } else if (line.contains("error")) {
              // One worker failed: the run cannot be whole, stop the others now (catch below).
              throw std::runtime_error(line.at("error").get<std::string>());
            }
          }
        }
      }
    } catch (...) {
      stop_workers(workers);
      throw;
    }
    for (std::size_t j = 0; j < workers.size(); ++j) {
      Worker& w = workers[j];
      int status = 0;
      ::waitpid(w.pid, &status, 0);
      w.pid = -1;
      if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !w.sent_meta) {
        throw std::runtime_error("--jobs: worker " + std::to_string(j) + " died (" +
                                 (WIFSIGNALED(status) ? std::string("signal ") + strsignal(WTERMSIG(status))
                                                      : "exit code " + std::to_string(WEXITSTATUS(status))) +
                                 ")");
      }
    }
    result.meta = meta_from_json(*meta);
  }
  bar->finish();
  // Again at the end: a writer of the killed run may have been still dying at the start.
  if (!spec.run.record_dir.empty()) policy::remove_interrupted_writes(spec.run.record_dir);
  sort_by_seed(result.records);
  sort_by_seed(result.timings);
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return result;
}

}  // namespace vbc::app
