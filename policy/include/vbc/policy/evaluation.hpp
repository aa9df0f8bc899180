#pragma once
/// @file
/// Classification metrics per head (accuracy, per-class precision and recall, confusion
/// matrix) and the evaluation of a deployed model on a data set.

#include <cstddef>
#include <string>
#include <vector>

#include "vbc/policy/dataset.hpp"
#include "vbc/policy/loader.hpp"
#include "vbc/policy/policy_model.hpp"

namespace vbc::policy {

/// Metrics of one head over the labelled samples.
struct HeadReport {
  std::string name;
  std::vector<std::string> classes;
  std::size_t samples = 0;           ///< labelled samples counted
  double accuracy = 0.0;             ///< 0 when no sample
  std::vector<double> precision;     ///< per class; 0 for a class never predicted
  std::vector<double> recall;        ///< per class; 0 for a class absent from the truth
  /// confusion[t][p]: samples of true class t predicted as p.
  std::vector<std::vector<std::size_t>> confusion;
};

/// Builds the report from true and predicted labels (a true label of -1 is skipped).
/// @throws std::invalid_argument for vectors of different lengths or labels out of range.
HeadReport make_head_report(const std::string& name, const std::vector<std::string>& classes,
                            const std::vector<int>& truth, const std::vector<int>& predicted);

/// Runs `model` over every sample of `data` (decoded with load_inputs on `threads` threads,
/// in batches of `batch`) and reports each head the two share.
/// @throws std::runtime_error when no head of the model is in the data set, or a shared
/// head's class names differ.
std::vector<HeadReport> evaluate(PolicyModel& model, const Dataset& data, int threads,
                                 int batch = 64, const LoadProgress& progress = {});

}  // namespace vbc::policy
