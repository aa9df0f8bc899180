// Data-parallel `vbc train`: two processes on localhost (torchrun's environment, a free
// MASTER_PORT) against one process with the same global batch and seed. The weights are read
// back from both checkpoint.pt files with LibTorch's own archive reader and compared tensor by
// tensor; the trainer's recorded figures play no part.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <torch/torch.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "shapes.hpp"

namespace vbc::policy {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;
using ::testing::HasSubstr;

// A TCP port nobody listens on now (the kernel's choice for port 0).
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

// `vbc train ARGS` in a child process with `env` added, stdout and stderr to `log`.
pid_t spawn_train(const std::vector<std::string>& args, const std::map<std::string, std::string>& env,
                  const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
  std::FILE* out = std::freopen(log.c_str(), "w", stdout);
  if (out == nullptr || ::dup2(::fileno(stdout), 2) < 0) ::_exit(126);
  std::vector<std::string> all = {VBC_BINARY, "train"};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execv(argv[0], argv.data());
  ::_exit(127);
}

int exit_code(pid_t pid) {
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Every tensor of a (nested) archive by its dotted name: parameters and buffers of the network.
void flatten(torch::serialize::InputArchive& archive, const std::string& prefix,
             std::map<std::string, torch::Tensor>* out) {
  for (const std::string& key : archive.keys()) {
    torch::Tensor t;
    if (archive.try_read(key, t)) {
      (*out)[prefix + key] = t;
      continue;
    }
    torch::serialize::InputArchive child;
    if (archive.try_read(key, child)) flatten(child, prefix + key + ".", out);
  }
}

std::map<std::string, torch::Tensor> network_tensors(const fs::path& checkpoint) {
  torch::serialize::InputArchive root, model;
  root.load_from(checkpoint.string());
  root.read("model", model);
  std::map<std::string, torch::Tensor> tensors;
  flatten(model, "", &tensors);
  return tensors;
}

struct Runs {
  fs::path single, parallel, rank1_out;
};

// One process, then two, on the same data and flags (--batch is the global batch).
Runs train_both_ways(const fs::path& dir, const std::vector<std::string>& flags) {
  const fs::path data = dir / "shapes";
  testing::write_shape_folder(data, 12, 32, 3);
  std::vector<std::string> common = {"--data", data.string(), "--input-size", "32", "--threads", "1"};
  common.insert(common.end(), flags.begin(), flags.end());
  Runs r{dir / "single", dir / "parallel", dir / "rank1"};

  auto with_out = [&](const fs::path& out) {
    auto a = common;
    a.insert(a.end(), {"--out", out.string()});
    return a;
  };
  const pid_t one = spawn_train(with_out(r.single), {}, dir / "single.log");
  EXPECT_EQ(exit_code(one), 0) << slurp(dir / "single.log");

  const std::string port = std::to_string(free_port());
  std::map<std::string, std::string> env = {
      {"WORLD_SIZE", "2"}, {"MASTER_ADDR", "127.0.0.1"}, {"MASTER_PORT", port}};
  env["RANK"] = "0";
  const pid_t rank0 = spawn_train(with_out(r.parallel), env, dir / "rank0.log");
  env["RANK"] = "1";
  // Rank 1 is given another --out only to show that it writes nothing there.
  const pid_t rank1 = spawn_train(with_out(r.rank1_out), env, dir / "rank1.log");
  EXPECT_EQ(exit_code(rank0), 0) << slurp(dir / "rank0.log");
  EXPECT_EQ(exit_code(rank1), 0) << slurp(dir / "rank1.log");
  EXPECT_THAT(slurp(dir / "rank1.log"), HasSubstr("rank 1 of 2"));
  return r;
}

void expect_same_weights(const Runs& r) {
  ASSERT_TRUE(fs::is_regular_file(r.single / "checkpoint.pt"));
  ASSERT_TRUE(fs::is_regular_file(r.parallel / "checkpoint.pt"));
  const auto a = network_tensors(r.single / "checkpoint.pt");
  const auto b = network_tensors(r.parallel / "checkpoint.pt");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  double worst = 0.0;
  for (const auto& [name, t] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    const torch::Tensor u = b.at(name);
    ASSERT_EQ(t.sizes(), u.sizes()) << name;
    const double d = (t.to(torch::kFloat64) - u.to(torch::kFloat64)).abs().max().item<double>();
    EXPECT_LE(d, 1e-5) << name;
    worst = std::max(worst, d);
  }
  std::printf("%zu tensors, largest difference %.3g\n", a.size(), worst);
  for (const char* f : {"model.onnx", "model.json", "metrics.json", "learning_curves.png"}) {
    EXPECT_TRUE(fs::is_regular_file(r.parallel / f)) << f;
  }
  EXPECT_FALSE(fs::exists(r.rank1_out));
  EXPECT_FALSE(fs::exists(r.rank1_out.string() + ".partial"));
}

// SGD at a small learning rate, few steps: the two runs differ by the rounding of sums taken in
// another order, which training amplifies. The fast preset's batch norm over small batches
// amplifies it most: the same single process with 2 threads instead of 1 already differs by
// 9e-4 after 5 steps of 8 at lr 0.01. Adam would amplify it further: its step is the gradient
// over its own running magnitude, so for a gradient near zero a step of the learning rate.
//
// The fast preset has batch norm: two ranks must normalise by the global batch's statistics.
// 29 training samples, one global batch of 32 per epoch, split 16 + 13.
TEST(DataParallel, TwoProcessesReachTheWeightsOfOneFastPreset) {
  TempDir dir("dp_fast");
  const Runs r = train_both_ways(dir.path, {"--arch", "fast", "--epochs", "3", "--batch", "32", "--seed", "5",
                                            "--val-fraction", "0.2", "--patience", "0", "--optimizer", "sgd",
                                            "--lr", "0.01"});
  expect_same_weights(r);
}

// The paper preset (no batch norm, mean-squared-error loss). 36 samples in batches of 10: the
// last batch of 6 is split 5 + 1.
TEST(DataParallel, TwoProcessesReachTheWeightsOfOnePaperPreset) {
  TempDir dir("dp_paper");
  const Runs r = train_both_ways(dir.path, {"--arch", "paper", "--epochs", "2", "--batch", "10", "--seed", "2",
                                            "--val-fraction", "0", "--no-augment", "--optimizer", "sgd",
                                            "--lr", "0.01"});
  expect_same_weights(r);
}

// An empty share: 3 samples (one per class) in a batch of 8 are all rank 0's; rank 1 still
// takes part in every collective, batch norm's included.
TEST(DataParallel, ARankWithAnEmptyShareOfTheBatch) {
  TempDir dir("dp_empty");
  const Runs r = train_both_ways(dir.path, {"--arch", "fast", "--epochs", "3", "--batch", "8", "--seed", "5",
                                            "--val-fraction", "0", "--max-per-class", "1", "--optimizer", "sgd",
                                            "--lr", "0.01"});
  expect_same_weights(r);
}

TEST(DataParallel, AMissingRankIsAClearTimeout) {
  TempDir dir("dp_timeout");
  testing::write_shape_folder(dir.path / "shapes", 2, 32, 3);
  const pid_t p = spawn_train({"--data", (dir.path / "shapes").string(), "--epochs", "1", "--rendezvous-timeout", "2",
                               "--out", (dir.path / "m").string()},
                              {{"RANK", "0"}, {"WORLD_SIZE", "2"}, {"MASTER_PORT", std::to_string(free_port())}},
                              dir.path / "log");
  EXPECT_EQ(exit_code(p), 1);
  const std::string log = slurp(dir.path / "log");
  EXPECT_THAT(log, HasSubstr("data-parallel rendezvous failed, rank 0 of 2 at 127.0.0.1:"));
  EXPECT_FALSE(fs::exists(dir.path / "m"));
  EXPECT_FALSE(fs::exists(dir.path / "m.partial"));
}

TEST(DataParallel, APortInUseIsNamed) {
  TempDir dir("dp_port");
  testing::write_shape_folder(dir.path / "shapes", 2, 32, 3);
  // Someone else listens on the port.
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  socklen_t len = sizeof a;
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::listen(fd, 1), 0);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  const pid_t p = spawn_train({"--data", (dir.path / "shapes").string(), "--epochs", "1", "--rendezvous-timeout", "2",
                               "--out", (dir.path / "m").string()},
                              {{"RANK", "0"}, {"WORLD_SIZE", "2"}, {"MASTER_PORT", std::to_string(ntohs(a.sin_port))}},
                              dir.path / "log");
  EXPECT_EQ(exit_code(p), 1);
  ::close(fd);
  EXPECT_THAT(slurp(dir.path / "log"), HasSubstr("the port is taken"));
}

}  // namespace
}  // namespace vbc::policy
