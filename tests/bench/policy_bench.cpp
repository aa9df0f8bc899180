// The policy CNN, both presets at their default inputs (fast 96, paper 480): LibTorch training
// throughput (images/s, one Adam step per iteration on a fixed batch) and single-crop
// inference latency, OpenCV DNN on the exported ONNX side by side with LibTorch eager on the
// same weights and input. Targets: fast inference <= 3 ms per crop; OpenCV DNN no slower than
// LibTorch eager.

#include <unistd.h>

#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <thread>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include "vbc/policy/policy_model.hpp"
#include "vbc/policy/torch_reference.hpp"

namespace {

using vbc::policy::Arch;
using vbc::policy::HeadSpec;
using vbc::policy::PolicyModel;
using vbc::policy::internal::TorchReference;

const std::vector<HeadSpec> kHeads = {{"object", {"a", "b", "c"}},
                                      {"action", {"p0", "p1", "p2", "p3", "p4", "p5", "p6", "p7", "p8"}}};

int threads() { return static_cast<int>(std::max(1U, std::thread::hardware_concurrency())); }
int input_size(Arch arch) { return arch == Arch::kPaper ? 480 : 96; }

std::vector<float> random_planar(int count, int size) {
  std::mt19937_64 rng(7);
  std::normal_distribution<float> normal(0.0F, 1.0F);
  std::vector<float> v(static_cast<std::size_t>(count) * 3 * size * size);
  for (auto& x : v) x = normal(rng);
  return v;
}

// One network per preset, exported once, shared by the OpenCV DNN and LibTorch benchmarks.
struct Pair {
  std::unique_ptr<TorchReference> torch;
  std::unique_ptr<PolicyModel> dnn;
};

Pair& pair(Arch arch) {
  static std::map<Arch, Pair> pairs;
  Pair& p = pairs[arch];
  if (!p.torch) {
    const int s = input_size(arch);
    p.torch = std::make_unique<TorchReference>(arch, s, kHeads, 1, threads());
    const auto dir = std::filesystem::temp_directory_path() /
                     ("vbc_policy_bench_" + std::to_string(::getpid()) + "_" + std::to_string(s));
    p.torch->export_model(dir, vbc::policy::Normalisation{});
    p.dnn = std::make_unique<PolicyModel>(PolicyModel::load(dir));
    std::filesystem::remove_all(dir);
  }
  return p;
}

void BM_TrainStep_LibTorch(benchmark::State& state, Arch arch, int batch) {
  const int s = input_size(arch);
  TorchReference net(arch, s, kHeads, 1, threads());
  const auto x = random_planar(batch, s);
  std::vector<std::vector<int>> labels(2);
  for (int i = 0; i < batch; ++i) {
    labels[0].push_back(i % 3);
    labels[1].push_back(i % 9);
  }
  net.train_step(x, batch, labels);  // warm-up (optimiser state allocation)
  for (auto _ : state) benchmark::DoNotOptimize(net.train_step(x, batch, labels));
  state.SetItemsProcessed(state.iterations() * batch);
}

void BM_Infer_OpenCvDnn(benchmark::State& state, Arch arch) {
  Pair& p = pair(arch);
  const auto x = random_planar(1, input_size(arch));
  p.dnn->predict_planar(x, 1);  // warm-up (layer allocation)
  for (auto _ : state) benchmark::DoNotOptimize(p.dnn->predict_planar(x, 1));
  state.SetItemsProcessed(state.iterations());
}

void BM_Infer_LibTorch(benchmark::State& state, Arch arch) {
  Pair& p = pair(arch);
  const auto x = random_planar(1, input_size(arch));
  p.torch->predict_planar(x, 1);
  for (auto _ : state) benchmark::DoNotOptimize(p.torch->predict_planar(x, 1));
  state.SetItemsProcessed(state.iterations());
}

// What the app pays per tick: crop + resize + normalise + OpenCV DNN, from a 640x480 frame.
void BM_Tick_OpenCvDnn_CropAndPredict(benchmark::State& state) {
  Pair& p = pair(Arch::kFast);
  cv::Mat frame(480, 640, CV_8UC3);
  cv::randu(frame, 0, 255);
  for (auto _ : state) {
    const cv::Mat crop = p.dnn->crop(frame, {300, 200, 60, 50});
    benchmark::DoNotOptimize(p.dnn->predict({crop}));
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK_CAPTURE(BM_TrainStep_LibTorch, fast_96_batch32, Arch::kFast, 32)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK_CAPTURE(BM_TrainStep_LibTorch, paper_480_batch8, Arch::kPaper, 8)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_CAPTURE(BM_Infer_OpenCvDnn, fast_96, Arch::kFast)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_Infer_LibTorch, fast_96, Arch::kFast)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_Infer_OpenCvDnn, paper_480, Arch::kPaper)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK_CAPTURE(BM_Infer_LibTorch, paper_480, Arch::kPaper)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK(BM_Tick_OpenCvDnn_CropAndPredict)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
