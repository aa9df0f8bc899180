// c10d for data-parallel training: the rendezvous (TCPStore, or torchrun's agent store), the
// Gloo process group and the few collectives the training loop needs.
#include "data_parallel.hpp"

#include <torch/csrc/distributed/c10d/PrefixStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

namespace vbc::policy::detail {

namespace {

// LibTorch's what() carries a C++ stack trace: users get the first line.
std::string first_line(const std::exception& e) {
  std::string s = e.what();
  if (const auto* c = dynamic_cast<const c10::Error*>(&e)) s = c->what_without_backtrace();
  const auto nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

bool loopback(const std::string& host) {
  return host == "localhost" || host.rfind("127.", 0) == 0 || host == "::1";
}

// The address other ranks reach this one at. Only LibTorch's Python binding reads
// GLOO_SOCKET_IFNAME, so it is read here; on one machine, loopback.
std::shared_ptr<::gloo::transport::Device> make_device(const std::string& master) {
  if (const char* ifname = std::getenv("GLOO_SOCKET_IFNAME"); ifname && *ifname) {
    return c10d::ProcessGroupGloo::createDeviceForInterface(ifname);
  }
  if (loopback(master)) return c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1");
  return c10d::ProcessGroupGloo::createDefaultDevice();
}

// All-reduce (sum) that autograd sees through: the gradient of a sum over the ranks is the sum
// of the ranks' gradients.
struct AllReduceSum : torch::autograd::Function<AllReduceSum> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x, DataParallel* dp) {
    ctx->saved_data["dp"] = static_cast<std::int64_t>(reinterpret_cast<std::intptr_t>(dp));
    torch::Tensor y = x.detach().clone();
    dp->sum(y);
    return y;
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad) {
    auto* dp = reinterpret_cast<DataParallel*>(static_cast<std::intptr_t>(ctx->saved_data["dp"].toInt()));
    torch::Tensor g = grad[0].contiguous().clone();
    dp->sum(g);
    return {g, torch::Tensor()};
  }
};

}  // namespace

struct DataParallel::Group {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<c10d::ProcessGroupGloo> pg;
  std::string where;  // "rank r of n at host:port", for messages

  void wait(const c10::intrusive_ptr<c10d::Work>& work) {
    try {
      work->wait();
    } catch (const std::exception& e) {
      throw std::runtime_error("data-parallel training, " + where + ": a collective failed (a peer exited or " +
                               "timed out?): " + first_line(e));
    }
  }
};

DataParallel::DataParallel(const DataParallelConfig& cfg) : rank_(cfg.rank), world_(cfg.world_size) {
  if (world_ < 1 || rank_ < 0 || rank_ >= world_) {
    throw std::invalid_argument("DataParallelConfig::rank = " + std::to_string(rank_) + ", world_size = " +
                                std::to_string(world_) + ". Violated constraint: 0 <= rank < world_size");
  }
  if (world_ == 1) return;
  if (cfg.master_port < 1 || cfg.master_port > 65535) {
    throw std::invalid_argument("DataParallelConfig::master_port = " + std::to_string(cfg.master_port) +
                                ". Violated constraint: 1 <= master_port <= 65535");
  }
  group_ = std::make_unique<Group>();
  group_->where = "rank " + std::to_string(rank_) + " of " + std::to_string(world_) + " at " + cfg.master_addr +
                  ":" + std::to_string(cfg.master_port);
  const auto timeout = std::chrono::milliseconds(static_cast<std::int64_t>(cfg.timeout_s * 1000.0));
  try {
    c10d::TCPStoreOptions so;
    so.port = static_cast<std::uint16_t>(cfg.master_port);
    // Under torchrun's static rendezvous its agent hosts the store: every rank is a client.
    so.isServer = rank_ == 0 && !cfg.agent_store;
    so.numWorkers = static_cast<std::size_t>(world_);
    so.waitWorkers = !cfg.agent_store;
    so.timeout = timeout;
    auto tcp = c10::make_intrusive<c10d::TCPStore>(cfg.master_addr, so);
    group_->store = c10::make_intrusive<c10d::PrefixStore>(cfg.store_prefix, tcp);
    auto opts = c10d::ProcessGroupGloo::Options::create(timeout);
    opts->devices.push_back(make_device(cfg.master_addr));
    group_->pg = c10::make_intrusive<c10d::ProcessGroupGloo>(group_->store, rank_, world_, opts);
  } catch (const std::exception& e) {
    const std::string why = first_line(e);
    std::string hint;
    if (why.find("Address already in use") != std::string::npos) {
      hint = " (the port is taken: another run, a stale process, or a launcher that hosts the store "
             "itself; choose another MASTER_PORT)";
    } else if (why.find("imeout") != std::string::npos || why.find("timed out") != std::string::npos) {
      hint = " (not every rank arrived within " + std::to_string(cfg.timeout_s) + " s)";
    }
    throw std::runtime_error("data-parallel rendezvous failed, " + group_->where + ": " + why + hint);
  }
}

DataParallel::~DataParallel() = default;

void DataParallel::broadcast(torch::nn::Module& module) {
  if (!distributed()) return;
  torch::NoGradGuard no_grad;
  std::vector<at::Tensor> all;
  for (auto& p : module.parameters()) all.push_back(p);
  for (auto& b : module.buffers()) all.push_back(b);
  for (auto& t : all) {
    std::vector<at::Tensor> one{t.data()};
    group_->wait(group_->pg->broadcast(one));
  }
}

void DataParallel::sum(torch::Tensor& t) {
  if (!distributed()) return;
  std::vector<at::Tensor> one{t};
  group_->wait(group_->pg->allreduce(one));
}

void DataParallel::sum_gradients(torch::nn::Module& module) {
  if (!distributed()) return;
  // One collective for all gradients: a flat copy, summed, copied back.
  std::vector<torch::Tensor> grads;
  for (auto& p : module.parameters()) {
    if (!p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
    grads.push_back(p.grad());
  }
  std::vector<torch::Tensor> flat_parts;
  for (auto& g : grads) flat_parts.push_back(g.reshape({-1}));
  torch::Tensor flat = torch::cat(flat_parts);
  sum(flat);
  std::int64_t at = 0;
  for (auto& g : grads) {
    const std::int64_t n = g.numel();
    g.copy_(flat.narrow(0, at, n).view_as(g));
    at += n;
  }
}

void DataParallel::barrier() {
  if (!distributed()) return;
  group_->wait(group_->pg->barrier());
}

torch::Tensor DataParallel::sync_batch_norm(const torch::Tensor& x, torch::nn::BatchNorm2dImpl& bn) {
  const std::int64_t c = x.size(1);
  const auto shape = std::vector<std::int64_t>{1, c, 1, 1};
  const double local_count = static_cast<double>(x.numel() / c);
  // Sums first, then the squared deviations from the global mean (two passes, as ATen does).
  torch::Tensor count = torch::full({1}, local_count, x.options());
  torch::Tensor stats = AllReduceSum::apply(torch::cat({x.sum({0, 2, 3}), count}), this);
  const double n = stats[c].item<double>();
  const torch::Tensor mean = stats.narrow(0, 0, c) / n;
  const torch::Tensor d = x - mean.view(shape);
  const torch::Tensor var = AllReduceSum::apply((d * d).sum({0, 2, 3}), this) / n;
  const double eps = bn.options.eps();
  torch::Tensor y = d * torch::rsqrt(var + eps).view(shape);
  if (bn.options.affine()) y = y * bn.weight.view(shape) + bn.bias.view(shape);
  if (bn.options.track_running_stats()) {
    torch::NoGradGuard no_grad;
    bn.num_batches_tracked += 1;
    const double m = bn.options.momentum() ? *bn.options.momentum()
                                           : 1.0 / static_cast<double>(bn.num_batches_tracked.item<std::int64_t>());
    bn.running_mean.mul_(1.0 - m).add_(mean.detach(), m);
    // The running variance is the unbiased one, as in ATen's batch_norm.
    bn.running_var.mul_(1.0 - m).add_(var.detach() * (n / std::max(1.0, n - 1.0)), m);
  }
  return y;
}

}  // namespace vbc::policy::detail
