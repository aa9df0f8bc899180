// vbc eval: accuracy, per-class recall and confusion matrix of a model directory on a data set,
// through the deployment path (OpenCV DNN on model.onnx).
#include <cstdio>
#include <iostream>
#include <memory>
#include <thread>

#include <nlohmann/json.hpp>

#include "policy_cli.hpp"
#include "vbc/app/cli/commands.hpp"
#include "vbc/app/cli/progress.hpp"
#include "vbc/common/atomic_file.hpp"
#include "vbc/policy/evaluation.hpp"

namespace vbc::app {

namespace {

struct EvalOptions {
  std::string model, data, format, json;
  int threads = 0;
};

nlohmann::json report_json(const policy::HeadReport& r) {
  return {{"name", r.name},         {"classes", r.classes},     {"samples", r.samples},
          {"accuracy", r.accuracy}, {"recall", r.recall},       {"precision", r.precision},
          {"confusion", r.confusion}};
}

int run_eval(const EvalOptions& o) {
  policy::PolicyModel model = policy::PolicyModel::load(o.model);
  const auto format = resolve_data_format(o.data, o.format);
  // CIFAR-10: the official test batch; other formats: every sample of the folder.
  const policy::Dataset data = policy::read_dataset(o.data, format, /*cifar_test=*/true);
  const int threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
  std::unique_ptr<ProgressBar> bar = std::make_unique<ProgressBar>("decode", data.samples.size());
  std::size_t shown = 0;
  const auto reports = policy::evaluate(model, data, threads, 64, [&](std::size_t done, std::size_t) {
    if (done <= shown) return;
    bar->advance(done - shown);
    shown = done;
  });
  bar.reset();

  nlohmann::json j;
  j["model"] = o.model;
  j["data"] = o.data;
  j["format"] = data.format;
  j["samples"] = data.samples.size();
  j["accuracy"] = reports.front().accuracy;
  j["heads"] = nlohmann::json::array();
  for (const auto& r : reports) j["heads"].push_back(report_json(r));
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
    }
  }
  return kExitOk;
}

}  // namespace

void add_eval_command(CLI::App& root, CommandBody& body) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* cmd = root.add_subcommand("eval", "Evaluate a trained model directory on a data set (OpenCV DNN)");
  cmd->add_option("--model", o->model, "model directory (model.onnx + model.json)")->required();
  cmd->add_option("--data", o->data, "data set folder")->required();
  add_format_option(*cmd, o->format);
  cmd->add_option("--json", o->json, "write the report as JSON to FILE ('-' = stdout)");
  cmd->add_option("--threads", o->threads, "decoding threads (0 = all)")->capture_default_str();
  cmd->callback([o, &body] { body = [o] { return run_eval(*o); }; });
}

}  // namespace vbc::app
