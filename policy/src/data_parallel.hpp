#pragma once
// The process group of data-parallel training (trainer.hpp's DataParallelConfig): LibTorch's
// c10d, a TCPStore rendezvous and a Gloo process group. Private to the training module; the
// c10d and Gloo headers stay in data_parallel.cpp.

#include <torch/torch.h>

#include <memory>

#include "vbc/policy/trainer.hpp"

namespace vbc::policy::detail {

class DataParallel {
 public:
  /// World size 1: no rendezvous, every collective a no-op. Otherwise joins the others.
  /// @throws std::runtime_error naming the address, rank and cause (timeout, port in use).
  explicit DataParallel(const DataParallelConfig& cfg);
  ~DataParallel();
  DataParallel(const DataParallel&) = delete;
  DataParallel& operator=(const DataParallel&) = delete;

  int rank() const { return rank_; }
  int world_size() const { return world_; }
  bool distributed() const { return world_ > 1; }
  bool leader() const { return rank_ == 0; }

  /// Rank 0's parameters and buffers, on every rank.
  void broadcast(torch::nn::Module& module);
  /// Sums `t` (dense, contiguous) over the ranks, in place.
  void sum(torch::Tensor& t);
  /// Sums every parameter's gradient over the ranks (an undefined gradient counts as zeros).
  void sum_gradients(torch::nn::Module& module);
  /// Returns once every rank got here.
  void barrier();

  /// Batch norm in training mode over the ranks' batches together: the mean and variance of
  /// the global batch (also in the backward pass), and the running statistics updated as
  /// torch::nn::BatchNorm2d does with them. A rank's batch may be empty.
  torch::Tensor sync_batch_norm(const torch::Tensor& x, torch::nn::BatchNorm2dImpl& bn);

 private:
  struct Group;
  std::unique_ptr<Group> group_;
  int rank_ = 0, world_ = 1;
};

}  // namespace vbc::policy::detail
