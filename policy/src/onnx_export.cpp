#include "onnx_export.hpp"

#include <stdexcept>

#include <onnx/checker.h>
#include <onnx/onnx_pb.h>

namespace vbc::policy::detail {

namespace {

constexpr int kOpset = 11;
constexpr int kIrVersion = 6;  // the IR version that introduced opset 11

class GraphBuilder {
 public:
  GraphBuilder(onnx::GraphProto* graph, const Weights& weights) : g_(graph), w_(weights) {}

  // Adds weight `name` as an initializer, checking its shape.
  std::string init(const std::string& name, const std::vector<std::int64_t>& shape) {
    const auto it = w_.find(name);
    if (it == w_.end()) throw std::runtime_error("ONNX export: weight '" + name + "' is missing");
    if (it->second.shape != shape) {
      throw std::runtime_error("ONNX export: weight '" + name + "' has another shape than the architecture needs");
    }
    onnx::TensorProto* t = g_->add_initializer();
    t->set_name(name);
    t->set_data_type(onnx::TensorProto::FLOAT);
    for (auto d : shape) t->add_dims(d);
    for (float v : it->second.data) t->add_float_data(v);
    return name;
  }

  std::string node(const std::string& op, const std::vector<std::string>& inputs,
                   const std::string& output) {
    onnx::NodeProto* n = g_->add_node();
    n->set_op_type(op);
    n->set_name(output + "_" + op);
    for (const auto& i : inputs) n->add_input(i);
    n->add_output(output);
    last_ = n;
    return output;
  }

  void ints(const std::string& name, const std::vector<std::int64_t>& v) {
    onnx::AttributeProto* a = last_->add_attribute();
    a->set_name(name);
    a->set_type(onnx::AttributeProto::INTS);
    for (auto x : v) a->add_ints(x);
  }
  void integer(const std::string& name, std::int64_t v) {
    onnx::AttributeProto* a = last_->add_attribute();
    a->set_name(name);
    a->set_type(onnx::AttributeProto::INT);
    a->set_i(v);
  }
  void real(const std::string& name, float v) {
    onnx::AttributeProto* a = last_->add_attribute();
    a->set_name(name);
    a->set_type(onnx::AttributeProto::FLOAT);
    a->set_f(v);
  }

  std::string conv3x3(const std::string& x, const std::string& layer, std::int64_t in,
                      std::int64_t out, bool bias) {
    std::vector<std::string> inputs = {x, init(layer + ".weight", {out, in, 3, 3})};
    if (bias) inputs.push_back(init(layer + ".bias", {out}));
    const std::string y = node("Conv", inputs, layer);
    ints("kernel_shape", {3, 3});
    ints("pads", {1, 1, 1, 1});
    ints("strides", {1, 1});
    return y;
  }
  std::string batch_norm(const std::string& x, const std::string& layer, std::int64_t c) {
    const std::string y = node("BatchNormalization",
                               {x, init(layer + ".weight", {c}), init(layer + ".bias", {c}),
                                init(layer + ".running_mean", {c}), init(layer + ".running_var", {c})},
                               layer);
    real("epsilon", kBatchNormEpsilon);
    return y;
  }
  std::string relu(const std::string& x) { return node("Relu", {x}, x + "_relu"); }
  std::string max_pool(const std::string& x) {
    const std::string y = node("MaxPool", {x}, x + "_pool");
    ints("kernel_shape", {2, 2});
    ints("strides", {2, 2});
    return y;
  }
  std::string gemm(const std::string& x, const std::string& layer, std::int64_t in, std::int64_t out,
                   const std::string& output) {
    const std::string y = node("Gemm", {x, init(layer + ".weight", {out, in}), init(layer + ".bias", {out})}, output);
    integer("transB", 1);
    return y;
  }

 private:
  onnx::GraphProto* g_;
  const Weights& w_;
  onnx::NodeProto* last_ = nullptr;
};

void tensor_value(onnx::ValueInfoProto* v, const std::string& name, const std::vector<std::int64_t>& dims) {
  v->set_name(name);
  auto* t = v->mutable_type()->mutable_tensor_type();
  t->set_elem_type(onnx::TensorProto::FLOAT);
  auto* s = t->mutable_shape();
  s->add_dim()->set_dim_param("batch");
  for (auto d : dims) s->add_dim()->set_dim_value(d);
}

}  // namespace

std::string build_onnx(const ModelInfo& info, const Weights& weights) {
  onnx::ModelProto model;
  model.set_ir_version(kIrVersion);
  model.set_producer_name("vbc");
  model.set_producer_version("0.1");
  model.set_doc_string("vbc behaviour-cloning policy, preset " + arch_name(info.arch));
  auto* opset = model.add_opset_import();
  opset->set_domain("");
  opset->set_version(kOpset);
  onnx::GraphProto* g = model.mutable_graph();
  g->set_name("vbc_policy_" + arch_name(info.arch));
  const std::int64_t s = info.input_size;
  const std::int64_t c = info.channels;
  tensor_value(g->add_input(), "input", {c, s, s});

  GraphBuilder b(g, weights);
  std::string x = "input";
  std::int64_t features = 0;
  if (info.arch == Arch::kPaper) {
    x = b.max_pool(b.relu(b.conv3x3(x, "conv1", c, 32, true)));
    x = b.max_pool(b.relu(b.conv3x3(x, "conv2", 32, 64, true)));
    x = b.node("Flatten", {x}, "flatten");
    b.integer("axis", 1);
    const std::int64_t flat = (s / 4) * (s / 4) * 64;
    x = b.relu(b.gemm(x, "fc", flat, 128, "fc"));
    features = 128;
  } else {
    const std::int64_t ch[] = {c, 16, 32, 64, 128};
    for (int i = 0; i < 4; ++i) {
      const std::string layer = std::to_string(i + 1);
      x = b.relu(b.batch_norm(b.conv3x3(x, "conv" + layer, ch[i], ch[i + 1], false), "bn" + layer, ch[i + 1]));
      if (i < 3) x = b.max_pool(x);
    }
    x = b.node("GlobalAveragePool", {x}, "gap");
    x = b.node("Flatten", {x}, "features");
    b.integer("axis", 1);
    features = 128;
  }
  for (const auto& h : info.heads) {
    const auto k = static_cast<std::int64_t>(h.classes.size());
    const std::string logits = b.gemm(x, "head_" + h.name, features, k, "logits_" + h.name);
    b.node("Softmax", {logits}, h.name);
    b.integer("axis", 1);
    tensor_value(g->add_output(), h.name, {k});
  }
  try {
    onnx::checker::check_model(model);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("ONNX export: onnx::checker rejected the graph: ") + e.what());
  }
  std::string bytes;
  if (!model.SerializeToString(&bytes)) throw std::runtime_error("ONNX export: serialisation failed");
  return bytes;
}

}  // namespace vbc::policy::detail
