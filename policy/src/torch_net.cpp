#include "torch_net.hpp"

#include <stdexcept>

#include <nlohmann/json.hpp>

#include "vbc/common/atomic_file.hpp"
#include "model_json.hpp"
#include "vbc/policy/torch_reference.hpp"

namespace vbc::policy::detail {

namespace fs = std::filesystem;
namespace nn = torch::nn;

PolicyNetImpl::PolicyNetImpl(Arch a, int size, const std::vector<HeadSpec>& hs, int channels)
    : arch(a), input_size(size), head_specs(hs) {
  if (head_specs.empty()) throw std::invalid_argument("PolicyNet: no heads");
  if (channels != 1 && channels != 3) throw std::invalid_argument("PolicyNet: 1 or 3 input channels");
  int features = 0;
  if (arch == Arch::kPaper) {
    convs.push_back(register_module("conv1", nn::Conv2d(nn::Conv2dOptions(channels, 32, 3).padding(1))));
    convs.push_back(register_module("conv2", nn::Conv2d(nn::Conv2dOptions(32, 64, 3).padding(1))));
    const int s = size / 4;
    fc = register_module("fc", nn::Linear(s * s * 64, 128));
    features = 128;
  } else {
    const int ch[] = {channels, 16, 32, 64, 128};
    for (int i = 0; i < 4; ++i) {
      const std::string n = std::to_string(i + 1);
      convs.push_back(register_module(
          "conv" + n, nn::Conv2d(nn::Conv2dOptions(ch[i], ch[i + 1], 3).padding(1).bias(false))));
      bns.push_back(register_module(
          "bn" + n, nn::BatchNorm2d(nn::BatchNorm2dOptions(ch[i + 1]).eps(kBatchNormEpsilon))));
    }
    features = 128;
  }
  for (const auto& h : head_specs) {
    heads.push_back(register_module("head_" + h.name,
                                    nn::Linear(features, static_cast<std::int64_t>(h.classes.size()))));
  }
  // oneDNN's convolutions work on channels-last (NHWC) data: on NCHW tensors every layer
  // reorders its input, output and gradients, which cost the paper preset at 480x480 more than
  // half its training time (BENCHMARKS.md, issue 13). The layout changes no value.
  for (auto& c : convs) c->weight.set_data(c->weight.contiguous(at::MemoryFormat::ChannelsLast));
}

namespace {

// LibTorch 1.13 cannot convolve an empty batch (a rank's empty share of a short last batch in
// data-parallel training) with channels-last weights: that batch takes them contiguous.
torch::Tensor convolve(nn::Conv2d& conv, const torch::Tensor& x) {
  if (x.size(0) > 0) return conv->forward(x);
  return torch::conv2d(x, conv->weight.contiguous(), conv->bias, conv->options.stride(), 1);
}

}  // namespace

std::vector<torch::Tensor> PolicyNetImpl::forward(torch::Tensor x) {
  x = x.contiguous(at::MemoryFormat::ChannelsLast);
  if (arch == Arch::kPaper) {
    x = torch::max_pool2d(torch::relu(convolve(convs[0], x)), 2);
    x = torch::max_pool2d(torch::relu(convolve(convs[1], x)), 2);
    x = torch::relu(fc->forward(x.flatten(1)));
  } else {
    for (std::size_t i = 0; i < 4; ++i) {
      x = convolve(convs[i], x);
      x = torch::relu(is_training() && train_batch_norm ? train_batch_norm(x, *bns[i]) : bns[i]->forward(x));
      if (i < 3) x = torch::max_pool2d(x, 2);
    }
    x = x.mean({2, 3});
  }
  std::vector<torch::Tensor> out;
  for (auto& h : heads) out.push_back(h->forward(x));
  return out;
}

Weights extract_weights(PolicyNet& net) {
  Weights w;
  auto add = [&w](const std::string& name, const torch::Tensor& t) {
    if (name.find("num_batches_tracked") != std::string::npos) return;
    const torch::Tensor c = t.detach().to(torch::kFloat32).contiguous();
    WeightArray a;
    a.shape.assign(c.sizes().begin(), c.sizes().end());
    a.data.assign(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
    w[name] = std::move(a);
  };
  for (const auto& p : net->named_parameters()) add(p.key(), p.value());
  for (const auto& b : net->named_buffers()) add(b.key(), b.value());
  return w;
}

std::size_t count_parameters(PolicyNet& net) {
  std::size_t n = 0;
  for (const auto& p : net->parameters()) n += static_cast<std::size_t>(p.numel());
  return n;
}

void save_checkpoint(const fs::path& file, PolicyNet& net, torch::optim::Optimizer* optimizer,
                     const std::string& state_json) {
  torch::serialize::OutputArchive root, model, optim;
  net->save(model);
  root.write("model", model);
  if (optimizer) {
    optimizer->save(optim);
    root.write("optimizer", optim);
  }
  root.write("state", c10::IValue(state_json));
  const fs::path temp = common::temporary_sibling(file);
  try {
    root.save_to(temp.string());
  } catch (const std::exception& e) {
    std::error_code ec;
    fs::remove(temp, ec);
    throw std::runtime_error("cannot write checkpoint '" + file.string() + "': " + e.what());
  }
  common::commit_file(temp, file);  // synced: a power loss leaves the previous checkpoint or this one
}

std::string read_checkpoint_state(const fs::path& file) {
  if (!fs::is_regular_file(file)) throw std::runtime_error("no checkpoint '" + file.string() + "'");
  try {
    torch::serialize::InputArchive root;
    root.load_from(file.string());
    c10::IValue state;
    root.read("state", state);
    return state.toStringRef();
  } catch (const c10::Error& e) {  // LibTorch's what() carries its C++ stack trace: not for users
    throw std::runtime_error("'" + file.string() + "' is not a readable vbc checkpoint: " +
                             e.what_without_backtrace());
  } catch (const std::exception& e) {
    throw std::runtime_error("'" + file.string() + "' is not a readable vbc checkpoint: " +
                             std::string(e.what()).substr(0, 200));
  }
}

void load_checkpoint(const fs::path& file, PolicyNet& net, torch::optim::Optimizer* optimizer) {
  try {
    torch::serialize::InputArchive root, model, optim;
    root.load_from(file.string());
    root.read("model", model);
    net->load(model);
    if (optimizer) {
      root.read("optimizer", optim);
      optimizer->load(optim);
    }
  } catch (const std::exception& e) {
    throw std::runtime_error("'" + file.string() + "' does not match its network: " +
                             std::string(e.what()).substr(0, 200));
  }
}

ModelInfo checkpoint_model_info(const std::string& state_json, const std::string& where) {
  try {
    const auto j = nlohmann::json::parse(state_json);
    return parse_model_info(j.at("model").dump(), where);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error("'" + where + "': malformed checkpoint state: " + e.what());
  }
}

std::string export_onnx(PolicyNet& net, const ModelInfo& info) {
  return build_onnx(info, extract_weights(net));
}

}  // namespace vbc::policy::detail

namespace vbc::policy::internal {

using detail::PolicyNet;

struct TorchReference::Impl {
  PolicyNet net{nullptr};
  ModelInfo info;
  std::unique_ptr<torch::optim::Adam> adam;
};

TorchReference::TorchReference(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TorchReference::TorchReference(TorchReference&&) noexcept = default;
TorchReference::~TorchReference() = default;

TorchReference TorchReference::load(const std::filesystem::path& dir) {
  auto impl = std::make_unique<Impl>();
  const auto file = dir / "checkpoint.pt";
  impl->info = detail::checkpoint_model_info(detail::read_checkpoint_state(file), file.string());
  impl->net = PolicyNet(impl->info.arch, impl->info.input_size, impl->info.heads, impl->info.channels);
  detail::load_checkpoint(file, impl->net, nullptr);
  impl->net->eval();
  return TorchReference(std::move(impl));
}

TorchReference::TorchReference(Arch arch, int input_size, const std::vector<HeadSpec>& heads,
                               std::uint64_t seed, int threads)
    : impl_(std::make_unique<Impl>()) {
  if (threads > 0) at::set_num_threads(threads);
  torch::manual_seed(seed);
  impl_->info.arch = arch;
  impl_->info.input_size = input_size;
  impl_->info.heads = heads;
  impl_->info.roi_margin = 0.0;
  impl_->net = PolicyNet(arch, input_size, heads);
  impl_->net->eval();
}

std::vector<cv::Mat> TorchReference::predict_planar(const std::vector<float>& planar, int count) {
  torch::NoGradGuard no_grad;
  impl_->net->eval();
  const int s = impl_->info.input_size;
  const auto x = torch::from_blob(const_cast<float*>(planar.data()), {count, impl_->info.channels, s, s}, torch::kFloat32);
  std::vector<cv::Mat> out;
  for (auto& logits : impl_->net->forward(x)) {
    const torch::Tensor p = torch::softmax(logits, 1).contiguous();
    out.push_back(cv::Mat(count, static_cast<int>(p.size(1)), CV_32F, p.data_ptr<float>()).clone());
  }
  return out;
}

double TorchReference::train_step(const std::vector<float>& planar, int count,
                                  const std::vector<std::vector<int>>& labels) {
  if (!impl_->adam) {
    impl_->adam = std::make_unique<torch::optim::Adam>(impl_->net->parameters(), torch::optim::AdamOptions(1e-3));
  }
  impl_->net->train();
  const int s = impl_->info.input_size;
  const auto x = torch::from_blob(const_cast<float*>(planar.data()), {count, impl_->info.channels, s, s}, torch::kFloat32);
  impl_->adam->zero_grad();
  const auto logits = impl_->net->forward(x);
  torch::Tensor loss = torch::zeros({});
  for (std::size_t h = 0; h < logits.size(); ++h) {
    std::vector<std::int64_t> l(labels[h].begin(), labels[h].end());
    const auto target = torch::tensor(l, torch::kLong);
    if (impl_->info.arch == Arch::kPaper) {
      const auto onehot = torch::one_hot(target, logits[h].size(1)).to(torch::kFloat32);
      loss = loss + torch::mse_loss(torch::softmax(logits[h], 1), onehot);
    } else {
      loss = loss + torch::nn::functional::cross_entropy(logits[h], target);
    }
  }
  loss.backward();
  impl_->adam->step();
  impl_->net->eval();
  return loss.item<double>();
}

std::size_t TorchReference::parameter_count() const { return detail::count_parameters(impl_->net); }

void TorchReference::export_model(const std::filesystem::path& dir, const Normalisation& norm) {
  impl_->info.norm = norm;
  std::filesystem::create_directories(dir);
  common::write_text_atomically(dir / "model.onnx", detail::export_onnx(impl_->net, impl_->info));
  common::write_text_atomically(dir / "model.json", model_info_json(impl_->info));
}

}  // namespace vbc::policy::internal
