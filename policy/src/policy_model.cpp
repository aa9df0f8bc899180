#include "vbc/policy/policy_model.hpp"

#include <stdexcept>

#include <opencv2/dnn.hpp>

#include "vbc/policy/preprocess.hpp"

namespace vbc::policy {

namespace fs = std::filesystem;

struct PolicyModel::Impl {
  ModelInfo info;
  cv::dnn::Net net;
  std::vector<std::string> outputs;  // ONNX output names, one per head, in info.heads order
};

PolicyModel::PolicyModel(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PolicyModel::PolicyModel(PolicyModel&&) noexcept = default;
PolicyModel& PolicyModel::operator=(PolicyModel&&) noexcept = default;
PolicyModel::~PolicyModel() = default;

PolicyModel PolicyModel::load(const fs::path& dir) {
  auto impl = std::make_unique<Impl>();
  impl->info = read_model_info(dir);
  const fs::path onnx = dir / "model.onnx";
  if (!fs::is_regular_file(onnx)) {
    throw std::runtime_error("model directory '" + dir.string() + "' has no model.onnx");
  }
  try {
    impl->net = cv::dnn::readNetFromONNX(onnx.string());
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot load '" + onnx.string() + "' with OpenCV DNN: " + e.what());
  }
  if (impl->net.empty()) throw std::runtime_error("OpenCV DNN read an empty network from '" + onnx.string() + "'");
  impl->net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  impl->net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  for (const auto& h : impl->info.heads) impl->outputs.push_back(h.name);
  return PolicyModel(std::move(impl));
}

const ModelInfo& PolicyModel::info() const { return impl_->info; }

cv::Mat PolicyModel::crop(const cv::Mat& frame, const cv::Rect& roi) const {
  return crop_to_input(frame, roi, impl_->info.roi_margin, impl_->info.input_size, impl_->info.channels,
                       square_crop(impl_->info.roi));
}

cv::Rect PolicyModel::crop_source(const cv::Size& frame_size, const cv::Rect& roi) const {
  return vbc::policy::crop_source(roi, impl_->info.roi_margin, frame_size, square_crop(impl_->info.roi));
}

std::vector<cv::Mat> PolicyModel::predict(const std::vector<cv::Mat>& crops) {
  const int s = impl_->info.input_size;
  const int channels = impl_->info.channels;
  const std::size_t per = static_cast<std::size_t>(channels) * s * s;
  std::vector<float> planar(crops.size() * per);
  for (std::size_t i = 0; i < crops.size(); ++i) {
    const cv::Mat& c = crops[i];
    if (c.empty() || c.depth() != CV_8U) {
      throw std::invalid_argument("PolicyModel::predict: crop " + std::to_string(i) +
                                  " is empty or not 8-bit");
    }
    const cv::Mat input = (c.type() == CV_8UC(channels) && c.rows == s && c.cols == s)
                              ? c : crop_to_input(c, cv::Rect(), 0.0, s, channels);
    to_planar(input, impl_->info.norm, planar.data() + i * per);
  }
  return predict_planar(planar, static_cast<int>(crops.size()));
}

std::vector<cv::Mat> PolicyModel::predict_planar(const std::vector<float>& planar, int count) {
  const int s = impl_->info.input_size;
  std::vector<cv::Mat> out;
  if (count == 0) {
    for (const auto& h : impl_->info.heads) out.emplace_back(0, static_cast<int>(h.classes.size()), CV_32F);
    return out;
  }
  const int channels = impl_->info.channels;
  if (planar.size() != static_cast<std::size_t>(count) * channels * s * s) {
    throw std::invalid_argument("PolicyModel::predict_planar: wrong input size");
  }
  const int dims[] = {count, channels, s, s};
  const cv::Mat blob(4, dims, CV_32F, const_cast<float*>(planar.data()));
  impl_->net.setInput(blob, "input");
  std::vector<cv::Mat> outs;
  impl_->net.forward(outs, impl_->outputs);
  for (std::size_t h = 0; h < outs.size(); ++h) {
    out.push_back(outs[h].reshape(1, count).clone());
  }
  return out;
}

}  // namespace vbc::policy
