#include "vbc/policy/evaluation.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace vbc::policy {

HeadReport make_head_report(const std::string& name, const std::vector<std::string>& classes,
                            const std::vector<int>& truth, const std::vector<int>& predicted) {
  if (truth.size() != predicted.size()) throw std::invalid_argument("make_head_report: length mismatch");
  const std::size_t k = classes.size();
  HeadReport r;
  r.name = name;
  r.classes = classes;
  r.confusion.assign(k, std::vector<std::size_t>(k, 0));
  std::size_t correct = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] < 0) continue;
    if (static_cast<std::size_t>(truth[i]) >= k || predicted[i] < 0 || static_cast<std::size_t>(predicted[i]) >= k) {
      throw std::invalid_argument("make_head_report: label out of range");
    }
    ++r.confusion[truth[i]][predicted[i]];
    ++r.samples;
    if (truth[i] == predicted[i]) ++correct;
  }
  r.accuracy = r.samples ? static_cast<double>(correct) / r.samples : 0.0;
  for (std::size_t c = 0; c < k; ++c) {
    std::size_t row = 0, col = 0;
    for (std::size_t j = 0; j < k; ++j) {
      row += r.confusion[c][j];
      col += r.confusion[j][c];
    }
    r.recall.push_back(row ? static_cast<double>(r.confusion[c][c]) / row : 0.0);
    r.precision.push_back(col ? static_cast<double>(r.confusion[c][c]) / col : 0.0);
  }
  return r;
}

std::vector<HeadReport> evaluate(PolicyModel& model, const Dataset& data, int threads, int batch,
                                 const LoadProgress& progress) {
  const ModelInfo& info = model.info();
  std::vector<int> data_head;  // per model head: the data set's head index, or -1
  bool any = false;
  for (const auto& h : info.heads) {
    const int d = data.head_index(h.name);
    if (d >= 0 && data.heads[d].classes != h.classes) {
      throw std::runtime_error("head '" + h.name + "': the data set's class names differ from the model's");
    }
    data_head.push_back(d);
    any = any || d >= 0;
  }
  if (!any) throw std::runtime_error("the data set has none of the model's heads");

  std::vector<std::size_t> all(data.samples.size());
  std::iota(all.begin(), all.end(), 0);
  // Grey data for a colour model (or the reverse) is converted once, here, at decoding.
  const auto inputs = load_inputs(data, all, info.input_size, info.roi_margin, threads, progress, info.channels);
  std::vector<std::vector<int>> truth(info.heads.size()), pred(info.heads.size());
  for (std::size_t b = 0; b < inputs.size(); b += static_cast<std::size_t>(batch)) {
    const std::size_t e = std::min(inputs.size(), b + static_cast<std::size_t>(batch));
    const std::vector<cv::Mat> crops(inputs.begin() + static_cast<long>(b), inputs.begin() + static_cast<long>(e));
    const auto probs = model.predict(crops);
    for (std::size_t h = 0; h < info.heads.size(); ++h) {
      if (data_head[h] < 0) continue;
      for (std::size_t i = b; i < e; ++i) {
        cv::Point arg;
        cv::minMaxLoc(probs[h].row(static_cast<int>(i - b)), nullptr, nullptr, nullptr, &arg);
        truth[h].push_back(data.samples[i].labels[static_cast<std::size_t>(data_head[h])]);
        pred[h].push_back(arg.x);
      }
    }
  }
  std::vector<HeadReport> reports;
  for (std::size_t h = 0; h < info.heads.size(); ++h) {
    if (data_head[h] >= 0) reports.push_back(make_head_report(info.heads[h].name, info.heads[h].classes, truth[h], pred[h]));
  }
  return reports;
}

}  // namespace vbc::policy
