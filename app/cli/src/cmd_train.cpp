// vbc train: behaviour-cloning training of the policy CNN (LibTorch), written as a model
// directory (model.onnx, model.json, checkpoint.pt, metrics.json, plots).
#include <cstdio>
#include <memory>

#include <spdlog/spdlog.h>

#include "policy_cli.hpp"
#include "vbc/app/cli/commands.hpp"
#include "vbc/app/cli/progress.hpp"
#include "vbc/app/loop/train_ranks.hpp"
#include "vbc/policy/trainer.hpp"

namespace vbc::app {

namespace {

struct TrainOptions {
  std::string data, format, arch = "fast", out, optimizer = "adam", schedule = "cosine";
  policy::PolicyConfig cfg;
  int epochs = 0;  // 0: the preset default (or, with --resume, the checkpoint's)
  bool resume = false, no_augment = false, no_balance = false;
  double rendezvous_timeout_s = 300.0;
};

int run_train(const TrainOptions& o) {
  policy::PolicyConfig cfg = o.cfg;
  cfg.arch = policy::parse_arch(o.arch);
  cfg.optimizer = o.optimizer == "sgd" ? policy::Optimizer::kSgd : policy::Optimizer::kAdam;
  cfg.schedule = o.schedule == "step" ? policy::LrSchedule::kStep
                 : o.schedule == "constant" ? policy::LrSchedule::kConstant : policy::LrSchedule::kCosine;
  cfg.augment.enabled = !o.no_augment;
  cfg.balance_classes = !o.no_balance;
  cfg.epochs = o.epochs > 0 ? o.epochs : (o.resume ? 0 : cfg.epochs);
  if (!o.resume) cfg.validate();

  if (o.resume) {
    spdlog::info("train --resume: the checkpoint's configuration holds; only --epochs and --threads apply");
  }
  policy::DataParallelConfig parallel = train_ranks_from_environment();
  parallel.timeout_s = o.rendezvous_timeout_s;
  const bool leader = parallel.rank == 0;
  if (parallel.world_size > 1) {
    spdlog::info("train: data-parallel, rank {} of {} ({} on this machine), store {}:{}{}, global batch {}",
                 parallel.rank, parallel.world_size, parallel.local_world_size, parallel.master_addr,
                 parallel.master_port, parallel.agent_store ? " (torchrun's agent)" : "", cfg.batch);
  }
  const auto format = resolve_data_format(o.data, o.format);
  const policy::Dataset data = policy::read_dataset(o.data, format);
  spdlog::info("train: {} samples, {} head(s), format {}", data.samples.size(), data.heads.size(), data.format);

  std::unique_ptr<ProgressBar> bar;
  int bar_epoch = -1;
  std::size_t shown = 0;  // steps the current bar has advanced
  auto progress = [&](const policy::TrainProgress& p) {
    if (!leader) return;  // one progress display, rank 0's
    using Stage = policy::TrainProgress::Stage;
    if (p.stage == Stage::kNotice) {
      spdlog::info("train: {}", p.notice);
      return;
    }
    if (p.stage == Stage::kDecoding) {
      if (p.done <= shown) return;
      if (!bar) bar = std::make_unique<ProgressBar>("decode", p.total);
      bar->advance(p.done - shown);
      shown = p.done;
      if (p.done == p.total) bar.reset();  // before normalisation and the first batch
      return;
    }
    if (p.stage == Stage::kTraining) {
      if (bar_epoch != p.epoch) {
        bar.reset();
        bar = std::make_unique<ProgressBar>("epoch " + std::to_string(p.epoch) + "/" + std::to_string(p.epochs), p.total);
        bar_epoch = p.epoch;
        shown = 0;
      }
      char status[96];
      std::snprintf(status, sizeof status, "loss %.4f acc %.3f", p.loss, p.accuracy);
      if (p.done > shown) bar->advance(p.done - shown, status);
      shown = p.done;
      return;
    }
    bar.reset();
    const policy::EpochMetrics& m = *p.metrics;
    std::string line = "epoch " + std::to_string(m.epoch) + "/" + std::to_string(p.epochs);
    char buf[64];
    std::snprintf(buf, sizeof buf, ": train loss %.4f", m.train_loss);
    line += buf;
    for (std::size_t h = 0; h < m.train_accuracy.size(); ++h) {
      std::snprintf(buf, sizeof buf, ", %s acc %.3f", data.heads[h].name.c_str(), m.train_accuracy[h]);
      line += buf;
    }
    if (!m.val_accuracy.empty()) {
      std::snprintf(buf, sizeof buf, " | val loss %.4f", m.val_loss);
      line += buf;
      for (std::size_t h = 0; h < m.val_accuracy.size(); ++h) {
        std::snprintf(buf, sizeof buf, ", %s acc %.3f", data.heads[h].name.c_str(), m.val_accuracy[h]);
        line += buf;
      }
    }
    std::fprintf(stderr, "%s\n", line.c_str());
  };
  const policy::TrainResult r = policy::train(data, cfg, o.out, o.resume, progress, parallel);
  bar.reset();
  if (!leader) {
    std::printf("rank %d of %d: trained %zu epoch(s); rank 0 wrote the model\n", parallel.rank, parallel.world_size,
                r.history.size());
    return kExitOk;
  }
  std::printf("trained %zu epoch(s)%s on %zu samples (%zu held out), %zu parameters\n", r.history.size(),
              r.early_stopped ? " (stopped early)" : "", r.train_samples, r.val_samples, r.parameters);
  for (const auto& rep : r.val_reports) {
    std::printf("  validation %s accuracy %.4f over %zu samples\n", rep.name.c_str(), rep.accuracy, rep.samples);
  }
  std::printf("model: %s\n", r.model_dir.string().c_str());
  return kExitOk;
}

}  // namespace

void add_train_command(CLI::App& root, CommandBody& body) {
  auto o = std::make_shared<TrainOptions>();
  CLI::App* cmd = root.add_subcommand("train", "Train the behaviour-cloning CNN and write a model directory");
  cmd->footer(
      "Exit codes: 0 success, 1 bad input or failed run (a failed rendezvous included), 2 bad command line.\n"
      "Data-parallel over several processes (docs/distributed-training.md): the ranks come from torchrun "
      "(RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT), mpirun (OMPI_COMM_WORLD_RANK/_SIZE) or srun "
      "(SLURM_PROCID, SLURM_NTASKS), with MASTER_ADDR/MASTER_PORT naming rank 0 (default 127.0.0.1:29500). "
      "--batch is the global batch, split over the ranks; rank 0 writes the model. --threads 0 shares "
      "the cores among the ranks of a machine.");
  cmd->add_option("--data", o->data, "data set folder")->required();
  add_format_option(*cmd, o->format);
  cmd->add_option("--arch", o->arch, "fast (default) or paper")->check(CLI::IsMember({"fast", "paper"}))->capture_default_str();
  cmd->add_option("--input-size", o->cfg.input_size,
                  "network input side in pixels (default: still images their own side, rounded up to a "
                  "multiple of 8 (fast) or 4 (paper); video crops fast 96, paper 480)");
  cmd->add_option("--epochs", o->epochs,
                  "epochs in total (default 20, more for a small set: at least 3,000 steps; with --resume the checkpoint's)");
  cmd->add_option("--batch", o->cfg.batch, "batch size")->capture_default_str();
  cmd->add_option("--lr", o->cfg.lr, "initial learning rate")->capture_default_str();
  cmd->add_option("--seed", o->cfg.seed, "seed of initialisation, split, shuffling, augmentation")->capture_default_str();
  cmd->add_option("--val-fraction", o->cfg.val_fraction, "fraction of episodes held out for validation")->capture_default_str();
  cmd->add_option("--max-per-class", o->cfg.max_per_class,
                  "train on the first N samples of each object class only (0 = all)")->capture_default_str();
  cmd->add_option("--optimizer", o->optimizer, "adam or sgd")->check(CLI::IsMember({"adam", "sgd"}))->capture_default_str();
  cmd->add_option("--weight-decay", o->cfg.weight_decay, "L2 weight decay")->capture_default_str();
  cmd->add_option("--schedule", o->schedule, "learning-rate schedule: cosine, step or constant")
      ->check(CLI::IsMember({"cosine", "step", "constant"}))->capture_default_str();
  cmd->add_option("--patience", o->cfg.early_stop_patience,
                  "early stopping: epochs without validation improvement (0 = off; default: a quarter of the epochs, "
                  "at least 5)");
  cmd->add_option("--roi-margin", o->cfg.roi_margin, "crop margin around the object's ROI, fraction of its side")
      ->capture_default_str();
  cmd->add_flag("--no-augment", o->no_augment, "train without augmentation");
  cmd->add_option("--hue-jitter", o->cfg.augment.hue_deg,
                  "augmentation: turn each crop's hue by up to this many degrees (180: any colour, "
                  "so classes are told by shape)")
      ->check(CLI::Range(0.0, 180.0))->capture_default_str();
  cmd->add_option("--shift", o->cfg.augment.shift_px,
                  "augmentation: largest shift in pixels of the network input (default: 4, at most a sixteenth "
                  "of the input side)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--rotation", o->cfg.augment.rotation_deg, "augmentation: largest rotation in degrees")
      ->check(CLI::Range(0.0, 45.0))->capture_default_str();
  cmd->add_option("--flip", o->cfg.augment.flip_probability,
                  "augmentation: probability of a left-right mirror image (for classes a mirror does not change)")
      ->check(CLI::Range(0.0, 1.0))->capture_default_str();
  cmd->add_option("--label-smoothing", o->cfg.label_smoothing,
                  "cross-entropy target (1 - e) one-hot + e uniform (fast preset)")
      ->check(CLI::Range(0.0, 0.99))->capture_default_str();
  cmd->add_option("--action-lookahead", o->cfg.action_lookahead_s,
                  "episode data: the action head learns the phase this many seconds ahead, so that at a "
                  "phase's goal it already names the next one (0 = the frame's own phase)")
      ->check(CLI::Range(0.0, 10.0))->capture_default_str();
  cmd->add_flag("--grey", o->cfg.grey,
                "fast preset: train on the images' luminance (a 1-channel network), so that the model "
                "cannot tell objects by colour");
  cmd->add_flag("--no-balance", o->no_balance, "no class-balancing loss weights");
  cmd->add_option("--threads", o->cfg.threads, "CPU threads (0 = all)")->capture_default_str();
  cmd->add_flag("--resume", o->resume, "continue from the checkpoint of --out (or of an interrupted run)");
  cmd->add_option("--rendezvous-timeout", o->rendezvous_timeout_s,
                  "data-parallel: seconds to wait for the other ranks, and for each collective")
      ->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--out", o->out, "model directory to write")->required();
  cmd->callback([o, &body] { body = [o] { return run_train(*o); }; });
}

}  // namespace vbc::app
