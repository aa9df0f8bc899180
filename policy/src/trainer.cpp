// The training loop (LibTorch), its checkpoint and resume, and the model directory. Built into
// the training module (libvbc_policy_torch.so), which vbc loads only to train or export.
#include "torch_backend.hpp"

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <random>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "vbc/common/atomic_file.hpp"
#include "data_parallel.hpp"
#include "plots.hpp"
#include "shuffle.hpp"
#include "torch_net.hpp"
#include "vbc/policy/loader.hpp"
#include "vbc/policy/model_info.hpp"

namespace vbc::policy {

namespace fs = std::filesystem;
using nlohmann::json;
using detail::DataParallel;
using detail::PolicyNet;

namespace {

// ---- configuration and state as JSON (in the checkpoint) -------------------------------------

json config_to_json(const PolicyConfig& c) {
  return {{"arch", arch_name(c.arch)},
          {"input_size", c.effective_input_size()},
          {"roi_margin", c.roi_margin},
          {"augment", {{"enabled", c.augment.enabled}, {"shift_px", c.augment.shift_px},
                       {"rotation_deg", c.augment.rotation_deg}, {"brightness", c.augment.brightness},
                       {"contrast", c.augment.contrast}, {"saturation", c.augment.saturation},
                       {"hue_deg", c.augment.hue_deg}, {"flip_probability", c.augment.flip_probability}}},
          {"epochs", c.epochs}, {"batch", c.batch},
          {"optimizer", c.optimizer == Optimizer::kSgd ? "sgd" : "adam"},
          {"lr", c.lr}, {"momentum", c.momentum}, {"weight_decay", c.weight_decay},
          {"schedule", c.schedule == LrSchedule::kCosine ? "cosine" : (c.schedule == LrSchedule::kStep ? "step" : "constant")},
          {"lr_step_epochs", c.lr_step_epochs}, {"balance_classes", c.balance_classes},
          {"early_stop_patience", c.early_stop_patience}, {"label_smoothing", c.label_smoothing},
          {"val_fraction", c.val_fraction}, {"max_per_class", c.max_per_class},
          {"action_lookahead_s", c.action_lookahead_s}, {"grey", c.grey}, {"seed", c.seed}};
}

PolicyConfig config_from_json(const json& j) {
  PolicyConfig c;
  c.arch = parse_arch(j.at("arch").get<std::string>());
  c.input_size = j.at("input_size").get<int>();
  c.roi_margin = j.at("roi_margin").get<double>();
  const json& a = j.at("augment");
  c.augment.enabled = a.at("enabled").get<bool>();
  c.augment.shift_px = a.at("shift_px").get<int>();
  c.augment.rotation_deg = a.at("rotation_deg").get<double>();
  c.augment.brightness = a.at("brightness").get<double>();
  c.augment.contrast = a.at("contrast").get<double>();
  c.augment.saturation = a.at("saturation").get<double>();
  c.augment.hue_deg = a.value("hue_deg", 0.0);  // absent in checkpoints before hue rotation
  c.augment.flip_probability = a.value("flip_probability", 0.0);  // and before flips
  c.label_smoothing = j.value("label_smoothing", 0.0);
  c.epochs = j.at("epochs").get<int>();
  c.batch = j.at("batch").get<int>();
  c.optimizer = j.at("optimizer").get<std::string>() == "sgd" ? Optimizer::kSgd : Optimizer::kAdam;
  c.lr = j.at("lr").get<double>();
  c.momentum = j.at("momentum").get<double>();
  c.weight_decay = j.at("weight_decay").get<double>();
  const std::string s = j.at("schedule").get<std::string>();
  c.schedule = s == "cosine" ? LrSchedule::kCosine : (s == "step" ? LrSchedule::kStep : LrSchedule::kConstant);
  c.lr_step_epochs = j.at("lr_step_epochs").get<int>();
  c.balance_classes = j.at("balance_classes").get<bool>();
  c.early_stop_patience = j.at("early_stop_patience").get<int>();
  c.val_fraction = j.at("val_fraction").get<double>();
  c.max_per_class = j.value("max_per_class", std::size_t{0});
  c.action_lookahead_s = j.value("action_lookahead_s", 0.0);  // absent before anticipation
  c.grey = j.value("grey", false);                            // absent before grey training
  c.seed = j.at("seed").get<std::uint64_t>();
  return c;
}

json epoch_to_json(const EpochMetrics& m) {
  return {{"epoch", m.epoch}, {"lr", m.lr}, {"train_loss", m.train_loss}, {"val_loss", m.val_loss},
          {"train_accuracy", m.train_accuracy}, {"val_accuracy", m.val_accuracy}, {"seconds", m.seconds}};
}

EpochMetrics epoch_from_json(const json& j) {
  EpochMetrics m;
  m.epoch = j.at("epoch").get<int>();
  m.lr = j.at("lr").get<double>();
  m.train_loss = j.at("train_loss").get<double>();
  m.val_loss = j.at("val_loss").get<double>();
  m.train_accuracy = j.at("train_accuracy").get<std::vector<double>>();
  m.val_accuracy = j.at("val_accuracy").get<std::vector<double>>();
  m.seconds = j.at("seconds").get<double>();
  return m;
}

json report_to_json(const HeadReport& r) {
  return {{"name", r.name}, {"classes", r.classes}, {"samples", r.samples}, {"accuracy", r.accuracy},
          {"precision", r.precision}, {"recall", r.recall}, {"confusion", r.confusion}};
}

// ---- shuffling, losses ------------------------------------------------------------------------

// Every batch allocates and frees the same tensors. glibc hands blocks above its mmap
// threshold (128 KiB at first) straight back to the kernel and trims the heap top, so each
// batch paid for fresh zeroed pages: 30 % of training's CPU went to the kernel, and the fast
// preset on 28x28 photographs ran at 900 instead of 2,700 images/s (BENCHMARKS.md). Keeping
// freed memory in the process costs only the peak it already had. Blocks above 32 MiB (the
// largest threshold glibc takes) are always mapped unless mapping is off: the paper preset at
// 480x480 allocates 470 MB activations and Adam temporaries each step, and spent 0.4 s of
// every image in the kernel until they came from the heap too.
void keep_freed_memory() {
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);  // glibc's largest on 64-bit
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, -1);  // never trim: the next step wants the pages again
  mallopt(M_TOP_PAD, 64 * 1024 * 1024);
}

std::vector<std::size_t> epoch_order(std::size_t n, std::uint64_t seed, int epoch) {
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::mt19937_64 rng(augmentation_seed(seed, epoch, std::numeric_limits<std::size_t>::max()));
  detail::shuffle(order, rng);
  return order;
}

// A head's loss over a batch is sum / weight: the class-weighted sum of per-sample losses and
// the sum of the weights. Unlabelled samples (-1) weigh 0. `weights` per class; `smoothing`
// mixes the one-hot target with the uniform one (cross-entropy only).
struct LossParts {
  torch::Tensor sum, weight;
};

LossParts head_loss_parts(Arch arch, const torch::Tensor& logits, const torch::Tensor& target,
                          const torch::Tensor& weights, double smoothing) {
  const torch::Tensor mask = target.ge(0);
  const torch::Tensor safe = target.clamp_min(0);
  const torch::Tensor w = weights.index_select(0, safe) * mask.to(torch::kFloat32);
  torch::Tensor per_sample;
  if (arch == Arch::kPaper) {
    // The reference: mean squared error between the softmax and the one-hot label.
    const torch::Tensor onehot = torch::one_hot(safe, logits.size(1)).to(torch::kFloat32);
    per_sample = (torch::softmax(logits, 1) - onehot).pow(2).mean(1);
  } else {
    const torch::Tensor log_p = torch::log_softmax(logits, 1);
    per_sample = -log_p.gather(1, safe.unsqueeze(1)).squeeze(1);
    if (smoothing > 0.0) per_sample = (1.0 - smoothing) * per_sample - smoothing * log_p.mean(1);
  }
  return {(per_sample * w).sum(), w.sum()};
}

// The loss of one head over a batch: the weighted mean.
torch::Tensor head_loss(Arch arch, const torch::Tensor& logits, const torch::Tensor& target,
                        const torch::Tensor& weights, double smoothing = 0.0) {
  if (target.ge(0).sum().item<std::int64_t>() == 0) return torch::zeros({});
  const LossParts parts = head_loss_parts(arch, logits, target, weights, smoothing);
  // Every labelled sample of the batch is of a class absent from training (weight 0).
  if (parts.weight.item<float>() <= 0.0F) return torch::zeros({});
  return parts.sum / parts.weight;
}

// Rank `rank`'s rows of each global batch of `batch` rows of `order`: batch / world
// consecutive rows from rank * batch / world on (fewer, or none, in a short last batch). The
// ranks' shares together are `order`, batch for batch.
std::vector<std::size_t> rank_share(const std::vector<std::size_t>& order, std::size_t batch, int rank, int world) {
  const std::size_t local = batch / static_cast<std::size_t>(world);
  std::vector<std::size_t> share;
  for (std::size_t at = 0; at < order.size(); at += batch) {
    const std::size_t from = std::min(order.size(), at + static_cast<std::size_t>(rank) * local);
    const std::size_t to = std::min(order.size(), from + local);
    share.insert(share.end(), order.begin() + static_cast<long>(from), order.begin() + static_cast<long>(to));
  }
  return share;
}

struct Labels {
  std::vector<std::vector<std::int64_t>> per_head;  // [head][row]
};

Labels gather_labels(const Dataset& data, const std::vector<std::size_t>& indices) {
  Labels l;
  l.per_head.assign(data.heads.size(), {});
  for (std::size_t i : indices) {
    for (std::size_t h = 0; h < data.heads.size(); ++h) l.per_head[h].push_back(data.samples[i].labels[h]);
  }
  return l;
}

torch::Tensor batch_targets(const Labels& labels, std::size_t head, const std::vector<std::size_t>& rows) {
  std::vector<std::int64_t> t;
  t.reserve(rows.size());
  for (std::size_t r : rows) t.push_back(labels.per_head[head][r]);
  return torch::tensor(t, torch::kLong);
}

struct PassResult {
  double loss = 0.0;
  std::vector<double> accuracy;
  std::vector<std::vector<int>> predicted;  // [head][row], evaluation passes only
};

// Validation: no augmentation, no gradient, batch-norm statistics frozen. Data-parallel, each
// rank takes a consecutive part of the rows, and the figures and predictions are summed.
PassResult evaluate_pass(PolicyNet& net, Arch arch, const std::vector<cv::Mat>& inputs, const Labels& labels,
                         const std::vector<torch::Tensor>& weights, const Normalisation& norm, int batch,
                         DataParallel& dp) {
  torch::NoGradGuard no_grad;
  net->eval();
  const std::size_t heads = labels.per_head.size();
  PassResult r;
  r.predicted.assign(heads, std::vector<int>(inputs.size(), -1));
  const auto part = [&](int rank) { return inputs.size() * static_cast<std::size_t>(rank) / static_cast<std::size_t>(dp.world_size()); };
  std::vector<std::size_t> order(part(dp.rank() + 1) - part(dp.rank()));
  std::iota(order.begin(), order.end(), part(dp.rank()));
  AugmentConfig none;
  none.enabled = false;
  BatchPrefetcher pf(inputs, order, batch, norm, none, 0, 0);
  Batch b;
  double loss_sum = 0.0;
  std::size_t n = 0;
  std::vector<std::size_t> correct(heads, 0), labelled(heads, 0);
  const int s = inputs.empty() ? 0 : inputs[0].rows;
  const int c = inputs.empty() ? 0 : inputs[0].channels();
  while (pf.next(b)) {
    const auto count = static_cast<std::int64_t>(b.rows.size());
    const auto x = torch::from_blob(b.inputs.data(), {count, c, s, s}, torch::kFloat32);
    const auto logits = net->forward(x);
    torch::Tensor loss = torch::zeros({});
    for (std::size_t h = 0; h < heads; ++h) {
      const auto target = batch_targets(labels, h, b.rows);
      loss = loss + head_loss(arch, logits[h], target, weights[h]);
      const auto pred = logits[h].argmax(1);
      const auto* p = pred.data_ptr<std::int64_t>();
      const auto* t = target.data_ptr<std::int64_t>();
      for (std::int64_t i = 0; i < count; ++i) {
        r.predicted[h][b.rows[static_cast<std::size_t>(i)]] = static_cast<int>(p[i]);
        if (t[i] < 0) continue;
        ++labelled[h];
        if (p[i] == t[i]) ++correct[h];
      }
    }
    loss_sum += loss.item<double>() * static_cast<double>(count);
    n += static_cast<std::size_t>(count);
  }
  if (dp.distributed()) {
    // Predictions travel as p + 1 (0 where another rank predicts), figures as doubles.
    torch::Tensor pred = torch::zeros({static_cast<std::int64_t>(heads), static_cast<std::int64_t>(inputs.size())}, torch::kLong);
    torch::Tensor figures = torch::zeros({static_cast<std::int64_t>(2 + 2 * heads)}, torch::kFloat64);
    auto* pp = pred.data_ptr<std::int64_t>();
    auto* f = figures.data_ptr<double>();
    for (std::size_t h = 0; h < heads; ++h) {
      for (std::size_t i : order) pp[h * inputs.size() + i] = r.predicted[h][i] + 1;
      f[2 + 2 * h] = static_cast<double>(correct[h]);
      f[3 + 2 * h] = static_cast<double>(labelled[h]);
    }
    f[0] = loss_sum;
    f[1] = static_cast<double>(n);
    dp.sum(pred);
    dp.sum(figures);
    for (std::size_t h = 0; h < heads; ++h) {
      for (std::size_t i = 0; i < inputs.size(); ++i) r.predicted[h][i] = static_cast<int>(pp[h * inputs.size() + i] - 1);
      correct[h] = static_cast<std::size_t>(f[2 + 2 * h]);
      labelled[h] = static_cast<std::size_t>(f[3 + 2 * h]);
    }
    loss_sum = f[0];
    n = static_cast<std::size_t>(f[1]);
  }
  r.loss = n ? loss_sum / static_cast<double>(n) : 0.0;
  for (std::size_t h = 0; h < heads; ++h) r.accuracy.push_back(labelled[h] ? static_cast<double>(correct[h]) / labelled[h] : 0.0);
  return r;
}

std::unique_ptr<torch::optim::Optimizer> make_optimizer(PolicyNet& net, const PolicyConfig& c) {
  if (c.optimizer == Optimizer::kSgd) {
    return std::make_unique<torch::optim::SGD>(
        net->parameters(), torch::optim::SGDOptions(c.lr).momentum(c.momentum).weight_decay(c.weight_decay));
  }
  return std::make_unique<torch::optim::Adam>(net->parameters(),
                                              torch::optim::AdamOptions(c.lr).weight_decay(c.weight_decay));
}

void replace_directory(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::path old;
  if (fs::exists(to)) {
    old = to.parent_path() / (to.filename().string() + ".old-" + std::to_string(::getpid()));
    fs::remove_all(old, ec);
    fs::rename(to, old, ec);
    if (ec) throw std::runtime_error("cannot replace '" + to.string() + "': " + ec.message());
  }
  fs::rename(from, to, ec);
  if (ec) {
    if (!old.empty()) fs::rename(old, to, ec);
    throw std::runtime_error("cannot move the trained model to '" + to.string() + "': " + ec.message());
  }
  if (!old.empty()) fs::remove_all(old, ec);
}

void write_model_files(const fs::path& dir, PolicyNet& net, const ModelInfo& info) {
  common::write_text_atomically(dir / "model.onnx", detail::export_onnx(net, info));
  common::write_text_atomically(dir / "model.json", model_info_json(info));
}

// The caller's configuration and the data set's identity, as a fresh run records them.
json request_json(const PolicyConfig& cfg, const Dataset& data) {
  PolicyConfig c = cfg;
  c.threads = 0;
  json heads = json::array();
  for (const auto& h : data.heads) heads.push_back({{"name", h.name}, {"classes", h.classes}});
  return {{"config", config_to_json(c)},
          {"data", {{"root", fs::absolute(data.root).lexically_normal().string()}, {"format", data.format},
                    {"samples", data.samples.size()}, {"heads", heads}}}};
}

void notify(const TrainCallback& progress, const std::string& text) {
  if (!progress) return;
  TrainProgress p;
  p.stage = TrainProgress::Stage::kNotice;
  p.notice = text;
  progress(p);
}

// The training state of `work`'s checkpoint when it is an interrupted run of `request`.
std::optional<json> interrupted_run_of(const fs::path& work, const json& request, const TrainCallback& progress) {
  const fs::path checkpoint = work / "checkpoint.pt";
  if (!fs::is_regular_file(checkpoint)) return std::nullopt;
  try {
    json state = json::parse(detail::read_checkpoint_state(checkpoint));
    if (state.value("request", json()) == request) return state;
    notify(progress, "'" + work.string() + "' holds an interrupted run of another configuration or data set; starting over");
  } catch (const std::exception& e) {
    notify(progress, "'" + checkpoint.string() + "' is unreadable (" + e.what() + "); starting over");
  }
  return std::nullopt;
}

}  // namespace

namespace torch_backend {

TrainResult train(const Dataset& all_data, const PolicyConfig& cfg_in, const fs::path& out_dir, bool resume,
                  const TrainCallback& progress, const DataParallelConfig& parallel) {
  PolicyConfig cfg = cfg_in;
  fs::path out = out_dir;
  if (!out.has_filename()) out = out.parent_path();  // "models/x/" -> "models/x"
  const fs::path work = out.parent_path() / (out.filename().string() + ".partial");

  // ---- resume: the checkpoint's configuration, the caller's epochs and threads ----
  json state;
  fs::path checkpoint;
  // What this run was asked for (threads aside, which change no weight): a rerun of the same
  // command after a crash finds it in the interrupted run's checkpoint and resumes.
  const json request = request_json(cfg_in, all_data);
  std::optional<json> interrupted;
  if (!resume && parallel.world_size == 1) interrupted = interrupted_run_of(work, request, progress);
  const bool same_command = interrupted.has_value();
  if (same_command) {
    notify(progress, "resuming the interrupted run in '" + work.string() +
                         "' (same configuration and data; delete it to start over)");
    resume = true;
    checkpoint = work / "checkpoint.pt";
    state = std::move(*interrupted);
  }
  if (resume) {
    for (const fs::path& dir : {work, out}) {
      if (checkpoint.empty() && fs::is_regular_file(dir / "checkpoint.pt")) checkpoint = dir / "checkpoint.pt";
    }
    if (checkpoint.empty()) {
      throw std::runtime_error("--resume: no checkpoint.pt in '" + work.string() + "' or '" + out.string() + "'");
    }
    try {
      if (!same_command) state = json::parse(detail::read_checkpoint_state(checkpoint));
      cfg = config_from_json(state.at("config"));
    } catch (const json::exception& e) {
      throw std::runtime_error("'" + checkpoint.string() + "': malformed training state: " + e.what());
    }
    if (!same_command) cfg.epochs = cfg_in.epochs > 0 ? cfg_in.epochs : cfg.epochs;  // else as resolved then
    cfg.threads = cfg_in.threads;
  }
  cfg.input_size = cfg.effective_input_size(all_data.native_side);  // recorded resolved
  cfg.augment.shift_px = cfg.augment.effective_shift(cfg.input_size);
  cfg.validate();
  if (cfg.batch % parallel.world_size != 0) {
    throw std::invalid_argument("PolicyConfig::batch = " + std::to_string(cfg.batch) + " over " +
                                std::to_string(parallel.world_size) +
                                " processes. Violated constraint: the global batch is a multiple of the world size");
  }
  // The samples change only for anticipated labels or a per-class limit: a copy only then.
  const bool anticipate = cfg.action_lookahead_s > 0;
  Dataset prepared;
  if (anticipate) {
    if (!(all_data.fps > 0)) {
      throw std::runtime_error("action_lookahead_s needs an episode dataset (videos with a frame rate)");
    }
    prepared = all_data;
    anticipate_labels(prepared, kActionHead, static_cast<int>(std::lround(cfg.action_lookahead_s * all_data.fps)));
  }
  const Dataset& labelled = anticipate ? prepared : all_data;
  if (cfg.max_per_class) prepared = subset(labelled, first_per_class(labelled, cfg.max_per_class));
  const Dataset& data = (anticipate || cfg.max_per_class) ? prepared : all_data;
  if (data.heads.empty()) throw std::runtime_error("the data set has no label head");
  for (const auto& h : data.heads) {
    if (h.classes.size() < 2) throw std::runtime_error("head '" + h.name + "' has fewer than two classes");
  }
  const int size = cfg.effective_input_size();
  // The paper's reference design takes RGB; fast takes what the data has (grey stays grey),
  // or grey when asked.
  const int channels = cfg.arch == Arch::kPaper ? 3 : (cfg.grey ? 1 : data.channels);
  // Ranks that share a machine share its cores.
  const int threads = cfg.threads == 0 ? std::max(1, cfg.effective_threads() / std::max(1, parallel.local_world_size))
                                       : cfg.effective_threads();
  // Debian's LibTorch starts with one thread unless told otherwise.
  at::set_num_threads(threads);
  keep_freed_memory();
  // Denormal floats (weights and gradients decaying towards zero) cost many times a normal
  // float's arithmetic on x86; flushing them to zero changes no figure that matters.
  at::globalContext().setFlushDenormal(true);

  ModelInfo info;
  info.arch = cfg.arch;
  info.input_size = size;
  info.channels = channels;
  info.roi_margin = cfg.roi_margin;
  info.roi = data.roi;
  info.heads = data.heads;
  info.action_lookahead_s = cfg.action_lookahead_s;
  if (resume) {
    const ModelInfo stored = detail::checkpoint_model_info(state.dump(), checkpoint.string());
    if (stored.channels != channels) {
      throw std::runtime_error("'" + checkpoint.string() + "' was trained on " + std::to_string(stored.channels) +
                               "-channel input; this data set gives " + std::to_string(channels));
    }
    if (stored.heads != data.heads) {
      throw std::runtime_error("'" + checkpoint.string() + "' was trained on other heads or class names than this data set");
    }
    info.norm = stored.norm;
  }

  // Before decoding: a rendezvous that fails, fails at once.
  DataParallel dp(parallel);

  // ---- data ----
  const Split split = split_by_group(data, cfg.val_fraction, cfg.seed);
  if (split.train.empty()) throw std::runtime_error("no training samples after the split");
  if (!resume) {  // a checkpoint's configuration is resolved already
    cfg.epochs = cfg.effective_epochs(split.train.size());
    cfg.early_stop_patience = cfg.effective_patience(cfg.epochs);
  }
  auto decode_progress = [&](std::size_t done, std::size_t total) {
    if (progress) {
      TrainProgress p;
      p.stage = TrainProgress::Stage::kDecoding;
      p.done = done;
      p.total = total;
      progress(p);
    }
  };
  std::vector<std::size_t> all = split.train;
  all.insert(all.end(), split.val.begin(), split.val.end());
  std::vector<cv::Mat> decoded = load_inputs(data, all, size, cfg.roi_margin, threads, decode_progress, channels);
  const std::vector<cv::Mat> train_inputs(decoded.begin(), decoded.begin() + static_cast<long>(split.train.size()));
  const std::vector<cv::Mat> val_inputs(decoded.begin() + static_cast<long>(split.train.size()), decoded.end());
  decoded.clear();
  if (!resume) info.norm = compute_normalisation(train_inputs);
  const Labels train_labels = gather_labels(data, split.train);
  const Labels val_labels = gather_labels(data, split.val);
  const auto counts = class_counts(data, split.train);

  // Class weights n / (K * n_k): every class contributes equally to the loss.
  std::vector<torch::Tensor> weights, val_weights;
  for (std::size_t h = 0; h < data.heads.size(); ++h) {
    const std::size_t k = data.heads[h].classes.size();
    const std::vector<float> w = cfg.balance_classes ? balanced_class_weights(counts[h]) : std::vector<float>(k, 1.0F);
    weights.push_back(torch::tensor(w));
    // Validation loss is unweighted: the held-out split's own class mix, and defined even for
    // a class the training split lacks.
    val_weights.push_back(torch::ones({static_cast<std::int64_t>(k)}));
  }

  // ---- network, optimiser, state ----
  torch::manual_seed(cfg.seed);
  PolicyNet net(cfg.arch, size, data.heads, channels);
  auto optimizer = make_optimizer(net, cfg);
  TrainResult result;
  result.parameters = detail::count_parameters(net);
  result.train_samples = split.train.size();
  result.val_samples = split.val.size();
  int start = 0;
  double best_val = std::numeric_limits<double>::infinity();
  int bad_epochs = 0;
  bool nothing_left = false;  // a resumed run whose checkpoint holds every epoch
  if (resume) {
    detail::load_checkpoint(checkpoint, net, optimizer.get());
    start = state.at("epoch").get<int>();
    for (const auto& m : state.at("history")) result.history.push_back(epoch_from_json(m));
    best_val = state.at("best_val_loss").is_null() ? best_val : state.at("best_val_loss").get<double>();
    bad_epochs = state.at("bad_epochs").get<int>();
    // The same command, killed after its last epoch's checkpoint: only the model is left to write.
    const bool trained = state.at("early_stopped").get<bool>() || start >= cfg.epochs;
    if (same_command && trained) {
      result.early_stopped = state.at("early_stopped").get<bool>();
      nothing_left = true;
    } else if (state.at("early_stopped").get<bool>()) {
      throw std::runtime_error("'" + checkpoint.string() + "' stopped early at epoch " + std::to_string(start) +
                               "; there is nothing to resume");
    } else if (start >= cfg.epochs) {
      throw std::runtime_error("'" + checkpoint.string() + "' has " + std::to_string(start) +
                               " epochs already; ask for more with --epochs");
    }
  }
  // The same start on every rank, whatever their seeds or checkpoints.
  dp.broadcast(*net);
  if (dp.distributed()) {
    net->train_batch_norm = [&dp](const torch::Tensor& x, torch::nn::BatchNorm2dImpl& bn) {
      return dp.sync_batch_norm(x, bn);
    };
  }

  // Rank 0 alone writes files.
  std::error_code ec;
  if (dp.leader() && !(resume && checkpoint.parent_path() == work)) fs::remove_all(work, ec);
  if (dp.leader()) fs::create_directories(work);
  bool checkpoint_written = resume && checkpoint.parent_path() == work;

  try {
    PassResult val;
    for (int epoch = start + 1; !nothing_left && epoch <= cfg.epochs; ++epoch) {
      const auto t0 = std::chrono::steady_clock::now();
      const double lr = learning_rate(cfg, epoch - 1);
      for (auto& g : optimizer->param_groups()) g.options().set_lr(lr);
      net->train();
      // Every rank draws the same order and takes its share of each global batch.
      const std::vector<std::size_t> order = epoch_order(train_inputs.size(), cfg.seed, epoch);
      const std::size_t global_batch = static_cast<std::size_t>(cfg.batch);
      const std::size_t steps = (order.size() + global_batch - 1) / global_batch;
      BatchPrefetcher pf(train_inputs,
                         dp.distributed() ? rank_share(order, global_batch, dp.rank(), dp.world_size()) : order,
                         cfg.batch / dp.world_size(), info.norm, cfg.augment, cfg.seed, epoch);
      Batch b;
      double loss_sum = 0.0;
      std::size_t seen = 0;
      std::vector<std::size_t> correct(data.heads.size(), 0), labelled(data.heads.size(), 0);
      for (std::size_t step = 0; step < steps; ++step) {
        // Only a rank's share of a short last batch can be empty; it still joins the collectives.
        if (!pf.next(b)) b.rows.clear();
        const auto count = static_cast<std::int64_t>(b.rows.size());
        const auto x = count ? torch::from_blob(b.inputs.data(), {count, channels, size, size}, torch::kFloat32)
                             : torch::empty({0, channels, size, size});
        optimizer->zero_grad();
        const auto logits = net->forward(x);
        torch::Tensor loss = torch::zeros({});
        double l = 0.0;
        std::int64_t batch_count = count;
        if (!dp.distributed()) {
          for (std::size_t h = 0; h < data.heads.size(); ++h) {
            const auto target = batch_targets(train_labels, h, b.rows);
            loss = loss + head_loss(cfg.arch, logits[h], target, weights[h], cfg.label_smoothing);
            const auto pred = logits[h].argmax(1);
            labelled[h] += static_cast<std::size_t>(target.ge(0).sum().item<std::int64_t>());
            correct[h] += static_cast<std::size_t>(pred.eq(target).sum().item<std::int64_t>());
          }
          loss.backward();
          l = loss.item<double>();
        } else {
          // The global batch's loss is sum_h (sum over ranks of S_h) / (sum over ranks of W_h):
          // each rank back-propagates its S_h over the global W_h, and the summed gradients are
          // those of one process. The figures of the step travel in one collective.
          const std::size_t heads = data.heads.size();
          std::vector<LossParts> parts;
          torch::Tensor figures = torch::zeros({static_cast<std::int64_t>(4 * heads + 1)}, torch::kFloat64);
          auto* f = figures.data_ptr<double>();
          for (std::size_t h = 0; h < heads; ++h) {
            const auto target = batch_targets(train_labels, h, b.rows);
            parts.push_back(head_loss_parts(cfg.arch, logits[h], target, weights[h], cfg.label_smoothing));
            f[4 * h] = parts.back().sum.item<double>();
            f[4 * h + 1] = parts.back().weight.item<double>();
            f[4 * h + 2] = static_cast<double>(target.ge(0).sum().item<std::int64_t>());
            f[4 * h + 3] = static_cast<double>(logits[h].argmax(1).eq(target).sum().item<std::int64_t>());
          }
          f[4 * heads] = static_cast<double>(count);
          dp.sum(figures);
          for (std::size_t h = 0; h < heads; ++h) {
            const double weight = f[4 * h + 1];
            // A head without a labelled sample of a trained class in the whole batch adds 0.
            loss = loss + parts[h].sum * (weight > 0.0 ? 1.0 / weight : 0.0);
            if (weight > 0.0) l += f[4 * h] / weight;
            labelled[h] += static_cast<std::size_t>(f[4 * h + 2]);
            correct[h] += static_cast<std::size_t>(f[4 * h + 3]);
          }
          batch_count = static_cast<std::int64_t>(f[4 * heads]);
          loss.backward();
          dp.sum_gradients(*net);
        }
        optimizer->step();
        if (!std::isfinite(l)) {
          throw std::runtime_error("training diverged at epoch " + std::to_string(epoch) +
                                   " (loss " + std::to_string(l) + "); lower --lr");
        }
        loss_sum += l * static_cast<double>(batch_count);
        seen += static_cast<std::size_t>(batch_count);
        if (progress) {
          TrainProgress p;
          p.stage = TrainProgress::Stage::kTraining;
          p.epoch = epoch;
          p.epochs = cfg.epochs;
          p.done = seen;
          p.total = train_inputs.size();
          p.loss = loss_sum / static_cast<double>(seen);
          p.accuracy = labelled[0] ? static_cast<double>(correct[0]) / labelled[0] : 0.0;
          progress(p);
        }
      }
      EpochMetrics m;
      m.epoch = epoch;
      m.lr = lr;
      m.train_loss = loss_sum / static_cast<double>(seen);
      for (std::size_t h = 0; h < data.heads.size(); ++h) {
        m.train_accuracy.push_back(labelled[h] ? static_cast<double>(correct[h]) / labelled[h] : 0.0);
      }
      if (!val_inputs.empty()) {
        val = evaluate_pass(net, cfg.arch, val_inputs, val_labels, val_weights, info.norm, cfg.batch, dp);
        m.val_loss = val.loss;
        m.val_accuracy = val.accuracy;
        if (m.val_loss < best_val) {
          best_val = m.val_loss;
          bad_epochs = 0;
        } else {
          ++bad_epochs;
        }
        result.early_stopped = cfg.early_stop_patience > 0 && bad_epochs >= cfg.early_stop_patience;
      }
      m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      result.history.push_back(m);

      // Checkpoint, then report: a callback that aborts leaves a resumable checkpoint.
      info.epochs_trained = epoch;
      json s;
      s["config"] = config_to_json(cfg);
      s["model"] = json::parse(model_info_json(info));
      s["epoch"] = epoch;
      s["history"] = json::array();
      for (const auto& e : result.history) s["history"].push_back(epoch_to_json(e));
      s["best_val_loss"] = std::isfinite(best_val) ? json(best_val) : json(nullptr);
      s["bad_epochs"] = bad_epochs;
      s["early_stopped"] = result.early_stopped;
      s["request"] = request;
      if (dp.leader()) {
        detail::save_checkpoint(work / "checkpoint.pt", net, optimizer.get(), s.dump());
        checkpoint_written = true;
      }
      if (progress) {
        TrainProgress p;
        p.stage = TrainProgress::Stage::kEpochEnd;
        p.epoch = epoch;
        p.epochs = cfg.epochs;
        p.done = p.total = train_inputs.size();
        p.loss = m.train_loss;
        p.accuracy = m.train_accuracy[0];
        p.metrics = &result.history.back();
        progress(p);
      }
      if (result.early_stopped) break;
    }

    // ---- the model directory ----
    if (!val_inputs.empty()) {
      // A resumed run that had nothing left to train has no fresh validation pass.
      if (val.predicted.empty()) val = evaluate_pass(net, cfg.arch, val_inputs, val_labels, val_weights, info.norm, cfg.batch, dp);
      for (std::size_t h = 0; h < data.heads.size(); ++h) {
        std::vector<int> truth(val_labels.per_head[h].begin(), val_labels.per_head[h].end());
        result.val_reports.push_back(make_head_report(data.heads[h].name, data.heads[h].classes, truth, val.predicted[h]));
      }
      info.val_accuracy = result.history.back().val_accuracy;
    }
    info.epochs_trained = result.history.back().epoch;
    if (dp.leader()) {
      write_model_files(work, net, info);

      json metrics;
      metrics["arch"] = arch_name(cfg.arch);
      metrics["parameters"] = result.parameters;
      metrics["config"] = config_to_json(cfg);
      metrics["samples"] = {{"train", split.train.size()}, {"val", split.val.size()}};
      json cc = json::object();
      const auto val_counts = class_counts(data, split.val);
      for (std::size_t h = 0; h < data.heads.size(); ++h) {
        cc[data.heads[h].name] = {{"classes", data.heads[h].classes}, {"train", counts[h]}, {"val", val_counts[h]}};
      }
      metrics["class_counts"] = cc;
      metrics["heads"] = json::array();
      for (const auto& h : data.heads) metrics["heads"].push_back(h.name);
      metrics["epochs"] = json::array();
      for (const auto& e : result.history) metrics["epochs"].push_back(epoch_to_json(e));
      metrics["early_stopped"] = result.early_stopped;
      metrics["validation"] = json::array();
      for (const auto& r : result.val_reports) metrics["validation"].push_back(report_to_json(r));
      common::write_text_atomically(work / "metrics.json", metrics.dump(2) + "\n");

      std::vector<std::string> names;
      for (const auto& h : data.heads) names.push_back(h.name);
      if (!cv::imwrite((work / "learning_curves.png").string(), detail::plot_learning_curves(result.history, names))) {
        throw std::runtime_error("cannot write learning_curves.png");
      }
      for (const auto& r : result.val_reports) {
        if (!cv::imwrite((work / ("confusion_" + r.name + ".png")).string(), detail::plot_confusion(r))) {
          throw std::runtime_error("cannot write confusion_" + r.name + ".png");
        }
      }
      replace_directory(work, out);
    }
    // The others return once the model directory is there.
    dp.barrier();
  } catch (...) {
    // Keep a written checkpoint (the run can be resumed), never a model: model.onnx and
    // model.json only ever appear in `out` by the final rename.
    if (!dp.leader()) throw;
    if (checkpoint_written) {
      fs::remove(work / "model.onnx", ec);
      fs::remove(work / "model.json", ec);
    } else {
      fs::remove_all(work, ec);
    }
    throw;
  }
  result.model_dir = out;
  return result;
}

void export_checkpoint(const fs::path& checkpoint, const fs::path& out_dir) {
  const std::string state = detail::read_checkpoint_state(checkpoint);
  const ModelInfo info = detail::checkpoint_model_info(state, checkpoint.string());
  PolicyNet net(info.arch, info.input_size, info.heads, info.channels);
  detail::load_checkpoint(checkpoint, net, nullptr);
  net->eval();
  fs::create_directories(out_dir);
  write_model_files(out_dir, net, info);
}

}  // namespace torch_backend
}  // namespace vbc::policy
