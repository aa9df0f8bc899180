#pragma once
/// @file
/// Behaviour-cloning training in LibTorch (CPU, all threads), with a checkpoint each epoch
/// and resume, and the export of the trained network to ONNX. The model directory receives
/// model.onnx, model.json, checkpoint.pt, metrics.json and PNG plots (learning curves,
/// confusion matrices). It is written as `<out>.partial/` and renamed to `<out>` only when
/// everything is written, so a failed training leaves no partial model.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "vbc/policy/dataset.hpp"
#include "vbc/policy/evaluation.hpp"
#include "vbc/policy/policy_config.hpp"

namespace vbc::policy {

/// The figures of one epoch; per-head vectors follow the data set's heads.
struct EpochMetrics {
  int epoch = 0;  ///< 1-based
  double lr = 0.0;
  double train_loss = 0.0;
  double val_loss = 0.0;             ///< 0 without a validation split
  std::vector<double> train_accuracy;
  std::vector<double> val_accuracy;  ///< empty without a validation split
  double seconds = 0.0;
};

/// What the progress callback sees.
struct TrainProgress {
  /// kNotice: `notice` says something the user should know (an interrupted run resumed, or
  /// discarded), before any other stage.
  enum class Stage { kDecoding, kTraining, kEpochEnd, kNotice };
  Stage stage = Stage::kDecoding;
  int epoch = 0;            ///< 1-based, kTraining and kEpochEnd
  int epochs = 0;
  std::size_t done = 0;     ///< samples decoded or trained in this epoch
  std::size_t total = 0;
  double loss = 0.0;        ///< running mean training loss of the epoch
  double accuracy = 0.0;    ///< running training accuracy of the first head
  const EpochMetrics* metrics = nullptr;  ///< kEpochEnd only
  std::string notice;                     ///< kNotice only
};
using TrainCallback = std::function<void(const TrainProgress&)>;

struct TrainResult {
  std::filesystem::path model_dir;
  std::vector<EpochMetrics> history;   ///< every epoch, resumed ones included
  bool early_stopped = false;
  std::vector<HeadReport> val_reports;  ///< final per-class metrics on the validation split
  std::size_t parameters = 0;
  std::size_t train_samples = 0, val_samples = 0;
};

/// Data-parallel training over several processes (LibTorch's c10d: a TCPStore rendezvous and a
/// Gloo process group). Every rank trains on its share of each global batch of cfg.batch
/// samples, the gradients are summed over the ranks at each step, and the result equals one
/// process with the same configuration (batch-norm statistics are those of the global batch).
/// Rank 0 alone writes the model directory.
struct DataParallelConfig {
  int rank = 0;        ///< 0 .. world_size-1
  int world_size = 1;  ///< 1: one process, no rendezvous
  int local_world_size = 1;  ///< ranks on this machine: threads 0 means cores / this
  std::string master_addr = "127.0.0.1";  ///< host of the store (rank 0, or torchrun's agent)
  int master_port = 29500;
  /// The store is torchrun's agent's (TORCHELASTIC_USE_AGENT_STORE=True): every rank joins as
  /// a client, under `store_prefix`.
  bool agent_store = false;
  std::string store_prefix = "vbc";
  double timeout_s = 300.0;  ///< rendezvous and each collective
};

/// Trains on `data` (split by group with cfg.val_fraction and cfg.seed) and writes the model
/// directory `out_dir`. With `resume`, continues from the checkpoint in `<out>.partial/`
/// (an interrupted run) or else `<out>/` up to cfg.epochs, with the checkpoint's own
/// configuration (only epochs and threads are taken from cfg): the result equals an
/// uninterrupted run bit for bit.
/// With parallel.world_size > 1 every rank must call it with the same data, cfg and
/// out_dir; cfg.batch is the global batch and a multiple of the world size; with `resume`,
/// every rank must be able to read the checkpoint.
/// @throws std::invalid_argument for a bad cfg; std::runtime_error for unusable data (no
/// training samples, a head with one class), a missing or mismatched checkpoint, a failed
/// rendezvous (timeout, port in use) or a lost peer.
TrainResult train(const Dataset& data, const PolicyConfig& cfg,
                  const std::filesystem::path& out_dir, bool resume,
                  const TrainCallback& progress = {}, const DataParallelConfig& parallel = {});

/// Class-balancing loss weights n / (K n_k) from per-class sample counts n_k (n their sum, K
/// the number of classes), so every class weighs the same in the loss; 0 for an empty class.
std::vector<float> balanced_class_weights(const std::vector<std::size_t>& counts);

/// The learning rate of 0-based epoch `epoch`: constant lr; step lr * 0.1^(epoch / lr_step_epochs);
/// cosine 0.01 lr + 0.99 lr (1 + cos(pi epoch / epochs)) / 2.
double learning_rate(const PolicyConfig& cfg, int epoch);

/// Writes model.onnx and model.json into `out_dir` (created) from a checkpoint.pt alone.
/// @throws std::runtime_error for an unreadable checkpoint.
void export_checkpoint(const std::filesystem::path& checkpoint,
                       const std::filesystem::path& out_dir);

}  // namespace vbc::policy
