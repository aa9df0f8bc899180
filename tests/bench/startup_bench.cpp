// Start-up of the vbc executable (BENCHMARKS.md "## start-up"): `vbc --help` and `vbc detect` on
// one image, each as a fresh process, beside the reference the same commands with LibTorch
// loaded into the process first (LD_PRELOAD), which is what every command paid while vbc
// linked it. Wall time per process is the manual time; the child's user + system CPU is the
// counter "child_cpu_s". The part of `vbc detect` that is not loading libraries is mostly the
// detector's construction: libapriltag's decode table for 2 corrected bits (the default) beside
// 1 bit, in this process.
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "vbc/perception/tag_detector.hpp"

extern char** environ;

namespace {

const std::string kImage = VBC_TESTDATA_DIR "/perception/AprilTag.pgm";
const std::string kCamera = VBC_TESTDATA_DIR "/perception/AprilTag.xml";

struct ChildRun {
  double wall_s;
  double cpu_s;
};

// Runs `args` with stdout and stderr to /dev/null; `preload` goes into LD_PRELOAD.
ChildRun run_child(const std::vector<std::string>& args, const std::string& preload) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<std::string> env_text;
  for (char** e = environ; *e; ++e) {
    if (std::string(*e).rfind("LD_PRELOAD=", 0) != 0) env_text.emplace_back(*e);
  }
  if (!preload.empty()) env_text.push_back("LD_PRELOAD=" + preload);
  std::vector<char*> envp;
  for (auto& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);

  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&files, 2, "/dev/null", O_WRONLY, 0);
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int err = posix_spawn(&pid, argv[0], &files, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&files);
  if (err != 0) throw std::runtime_error("cannot start " + args[0]);
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) throw std::runtime_error(args[0] + " failed");
  const auto seconds = [](const timeval& t) { return t.tv_sec + t.tv_usec * 1e-6; };
  return {wall, seconds(usage.ru_utime) + seconds(usage.ru_stime)};
}

void bench_command(benchmark::State& state, std::vector<std::string> args, const std::string& preload) {
  args.insert(args.begin(), VBC_BINARY);
  double cpu = 0.0;
  for (auto _ : state) {
    const ChildRun r = run_child(args, preload);
    state.SetIterationTime(r.wall_s);
    cpu += r.cpu_s;
  }
  state.counters["child_cpu_s"] = benchmark::Counter(cpu / static_cast<double>(state.iterations()));
}

const std::vector<std::string> kHelp = {"--help"};
const std::vector<std::string> kDetect = {"--log-level", "warn", "detect", kImage, "--tag-size", "0.053",
                                          "--camera", kCamera};

}  // namespace

BENCHMARK_CAPTURE(bench_command, help, kHelp, "")->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(bench_command, help_libtorch_preloaded, kHelp, VBC_LIBTORCH)
    ->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(bench_command, detect_one_image, kDetect, "")->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(bench_command, detect_one_image_libtorch_preloaded, kDetect, VBC_LIBTORCH)
    ->UseManualTime()->Unit(benchmark::kMillisecond);

static void detector_construction(benchmark::State& state) {
  vbc::perception::TagDetectorConfig config;
  config.max_corrected_bits = static_cast<int>(state.range(0));
  for (auto _ : state) {
    vbc::perception::TagDetector detector(config);
    benchmark::DoNotOptimize(&detector);
  }
}
BENCHMARK(detector_construction)->ArgName("corrected_bits")->Arg(2)->Arg(1)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
