// vbc eval: accuracy, per-class recall and confusion matrix of a model directory on a data set,
// through the deployment path (OpenCV DNN on model.onnx).
#include <cstdio>
#include <iostream>
#include <memory>
#include <thread>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "policy_cli.hpp"
#include "vbc/app/cli/commands.hpp"
#include "vbc/app/cli/progress.hpp"
#include "vbc/common/atomic_file.hpp"
#include "vbc/policy/baselines.hpp"
#include "vbc/policy/evaluation.hpp"

namespace vbc::app {

namespace {

namespace fs = std::filesystem;

struct EvalOptions {
  std::string model, data, format, json, train_data;
  int threads = 0;
  bool baseline = false;
  policy::BaselineConfig baseline_cfg;
};

nlohmann::json report_json(const policy::HeadReport& r) {
  return {{"name", r.name},         {"classes", r.classes},     {"samples", r.samples},
          {"accuracy", r.accuracy}, {"recall", r.recall},       {"precision", r.precision},
          {"confusion", r.confusion}};
}

// The samples the model was trained on: its training data's split by the seed and validation
// fraction recorded in metrics.json (all samples when the model directory has none).
std::vector<std::size_t> training_split(const policy::Dataset& train, const fs::path& model_dir) {
  double val_fraction = 0.0;
  std::uint64_t seed = 1;
  std::size_t max_per_class = 0;
  const fs::path metrics = model_dir / "metrics.json";
  if (fs::is_regular_file(metrics)) {
    try {
      const auto j = nlohmann::json::parse(common::read_text(metrics)).at("config");
      val_fraction = j.at("val_fraction").get<double>();
      seed = j.at("seed").get<std::uint64_t>();
      max_per_class = j.value("max_per_class", std::size_t{0});
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error("'" + metrics.string() + "': no training split recorded (" + e.what() + ")");
    }
  } else {
    spdlog::warn("eval --baseline: '{}' has no metrics.json; the baselines fit every sample of the training data",
                 model_dir.string());
  }
  // Split the same subset as training did, then name its samples by their place in `train`.
  const std::vector<std::size_t> kept = policy::first_per_class(train, max_per_class);
  std::vector<std::size_t> out;
  for (std::size_t k : policy::split_by_group(policy::subset(train, kept), val_fraction, seed).train) {
    out.push_back(kept[k]);
  }
  return out;
}

std::vector<policy::BaselineResult> run_baselines(const EvalOptions& o, policy::DataFormat test_format,
                                                  const policy::Dataset& test, double roi_margin) {
  const std::string train_root = o.train_data.empty() ? o.data : o.train_data;
  const auto train_format = o.train_data.empty() ? test_format : resolve_data_format(train_root, o.format);
  const policy::Dataset train = policy::read_dataset(train_root, train_format, policy::DataPart::kTrain);
  const auto indices = training_split(train, o.model);
  spdlog::info("eval --baseline: fitting on {} training samples of '{}'", indices.size(), train_root);
  std::unique_ptr<ProgressBar> bar;
  std::string stage;
  std::size_t shown = 0;
  policy::BaselineConfig cfg = o.baseline_cfg;
  cfg.threads = o.threads;
  cfg.roi_margin = roi_margin;  // episode crops: the model's own
  const auto results = policy::run_baselines(train, indices, test, cfg,
                                             [&](const std::string& s, std::size_t done, std::size_t total) {
    if (s != stage) {
      bar = std::make_unique<ProgressBar>(s, total);
      stage = s;
      shown = 0;
    }
    if (done > shown) bar->advance(done - shown);
    shown = done;
  });
  bar.reset();
  return results;
}

int run_eval(const EvalOptions& o) {
  policy::PolicyModel model = policy::PolicyModel::load(o.model);
  const auto format = resolve_data_format(o.data, o.format);
  const bool two_part = format == policy::DataFormat::kCifar10 || format == policy::DataFormat::kIdx;
  if (o.baseline && o.train_data.empty() && !two_part) {
    throw std::runtime_error("eval --baseline: name the model's training data with --train-data (only CIFAR-10 "
                             "and IDX folders hold their training part beside the test part)");
  }
  // CIFAR-10 and IDX: their test files; other formats: every sample of the folder.
  const policy::Dataset data = policy::read_dataset(o.data, format, policy::DataPart::kTest);
  if (data.channels != model.info().channels) {
    spdlog::warn("eval: the model takes {} input, the data set is {}: each image is converted once, at decoding",
                 model.info().channels == 1 ? "grey" : "colour", data.channels == 1 ? "grey" : "colour");
  }
  const int threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  std::unique_ptr<ProgressBar> bar = std::make_unique<ProgressBar>("decode", data.samples.size());
  std::size_t shown = 0;
  const auto reports = policy::evaluate(model, data, threads, 64, [&](std::size_t done, std::size_t) {
    if (done <= shown) return;
    bar->advance(done - shown);
    shown = done;
  });
  bar.reset();
  std::vector<policy::BaselineResult> baselines;
  if (o.baseline) baselines = run_baselines(o, format, data, model.info().roi_margin);

  nlohmann::json j;
  j["model"] = o.model;
  j["data"] = o.data;
  j["format"] = data.format;
  j["samples"] = data.samples.size();
  j["accuracy"] = reports.front().accuracy;
  j["heads"] = nlohmann::json::array();
  for (const auto& r : reports) j["heads"].push_back(report_json(r));
  if (o.baseline) {
    j["baselines"] = nlohmann::json::array();
    for (const auto& b : baselines) {
      nlohmann::json e = {{"classifier", b.classifier}, {"head", b.report.name}, {"accuracy", b.report.accuracy},
                          {"train_samples", b.train_samples}, {"fit_seconds", b.fit_seconds},
                          {"predict_seconds", b.predict_seconds}, {"report", report_json(b.report)}};
      if (b.classifier == "svm_rbf") e["svm"] = {{"c", o.baseline_cfg.svm_c}, {"gamma", b.gamma}};
      j["baselines"].push_back(e);
    }
  }
  if (o.json == "-") {
    std::cout << j.dump(2) << '\n';
  } else {
    if (!o.json.empty()) {
      common::AtomicFile out(o.json);
      out.stream() << j.dump(2) << '\n';
      out.commit();
    }
    for (const auto& r : reports) {
      std::printf("head %s: accuracy %.4f over %zu samples\n", r.name.c_str(), r.accuracy, r.samples);
      for (std::size_t c = 0; c < r.classes.size(); ++c) {
        std::printf("  %-16s recall %.4f  precision %.4f\n", r.classes[c].c_str(), r.recall[c], r.precision[c]);
      }
      for (const auto& b : baselines) {
        if (b.report.name != r.name) continue;
        std::printf("  baseline %-18s accuracy %.4f (%+.2f points for the CNN; fit on %zu samples in %.1f s)\n",
                    b.classifier.c_str(), b.report.accuracy, 100.0 * (r.accuracy - b.report.accuracy),
                    b.train_samples, b.fit_seconds);
      }
    }
  }
  return kExitOk;
}

}  // namespace

void add_eval_command(CLI::App& root, CommandBody& body) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* cmd = root.add_subcommand("eval", "Evaluate a trained model directory on a data set (OpenCV DNN), optionally beside raw-pixel baselines");
  cmd->add_option("--model", o->model, "model directory (model.onnx + model.json)")->required();
  cmd->add_option("--data", o->data, "data set folder")->required();
  add_format_option(*cmd, o->format);
  cmd->add_option("--json", o->json, "write the report as JSON to FILE ('-' = stdout)");
  cmd->add_option("--threads", o->threads, "decoding threads (0 = all)")->capture_default_str();
  cmd->add_flag("--baseline", o->baseline,
                "also fit raw-pixel reference classifiers (nearest class mean, RBF SVM) on the model's "
                "training split and score them on the same data");
  cmd->add_option("--train-data", o->train_data,
                  "--baseline: the model's training data (default: --data's training part, CIFAR-10 and IDX)");
  cmd->add_option("--svm-c", o->baseline_cfg.svm_c, "--baseline: the SVM's C")->capture_default_str();
  cmd->add_option("--svm-gamma", o->baseline_cfg.svm_gamma,
                  "--baseline: the RBF width (0 = 1 / (features * pixel variance))")->capture_default_str();
  cmd->add_option("--svm-max-train", o->baseline_cfg.svm_max_train,
                  "--baseline: fit the SVM on at most this many training samples, class-stratified (0 = all)")
      ->capture_default_str();
  cmd->callback([o, &body] { body = [o] { return run_eval(*o); }; });
}

}  // namespace vbc::app
