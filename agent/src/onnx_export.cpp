#include "justask/agent/onnx_export.h"

#include <onnx/checker.h>
#include <onnx/onnx_pb.h>

#include <cstring>
#include <map>

#include "justask/core/error.h"
#include "justask/core/file_util.h"

namespace justask::agent {

namespace {

void intsAttr(onnx::NodeProto* node, const char* name, std::initializer_list<int64_t> values) {
  onnx::AttributeProto* a = node->add_attribute();
  a->set_name(name);
  a->set_type(onnx::AttributeProto::INTS);
  for (int64_t v : values) a->add_ints(v);
}

void floatInitializer(onnx::GraphProto* g, const std::string& name, const std::vector<float>& values,
                      std::initializer_list<int64_t> dims) {
  onnx::TensorProto* t = g->add_initializer();
  t->set_name(name);
  t->set_data_type(onnx::TensorProto::FLOAT);
  for (int64_t d : dims) t->add_dims(d);
  t->set_raw_data(values.data(), values.size() * sizeof(float));
}

void tensorType(onnx::ValueInfoProto* v, const std::string& name, std::initializer_list<int64_t> dims) {
  v->set_name(name);
  onnx::TypeProto_Tensor* t = v->mutable_type()->mutable_tensor_type();
  t->set_elem_type(onnx::TensorProto::FLOAT);
  onnx::TensorShapeProto* shape = t->mutable_shape();
  shape->add_dim()->set_dim_param("N");
  for (int64_t d : dims) shape->add_dim()->set_dim_value(d);
}

std::string tensorName(int node) { return node < 0 ? "image" : "n" + std::to_string(node); }

onnx::ModelProto buildModel(const NetSpec& spec, const std::string& docString) {
  spec.validate();
  onnx::ModelProto model;
  model.set_ir_version(7);
  model.set_producer_name("justask");
  model.set_producer_version("0.1.0");
  model.set_doc_string(docString);
  onnx::OperatorSetIdProto* opset = model.add_opset_import();
  opset->set_domain("");
  opset->set_version(13);
  onnx::GraphProto* g = model.mutable_graph();
  g->set_name(spec.name.empty() ? "net" : spec.name);
  tensorType(g->add_input(), "image", {spec.inputChannels, spec.inputSize, spec.inputSize});
  for (size_t i = 0; i < spec.nodes.size(); ++i) {
    const NetNode& n = spec.nodes[i];
    const std::string out = tensorName(int(i));
    const std::string pre = n.relu ? out + "_pre" : out;
    onnx::NodeProto* node = g->add_node();
    node->set_name("node" + std::to_string(i));
    for (int in : n.inputs) node->add_input(tensorName(in));
    node->add_output(pre);
    switch (n.op) {
      case NetOp::Conv:
        node->set_op_type("Conv");
        node->add_input("w" + std::to_string(i));
        node->add_input("b" + std::to_string(i));
        intsAttr(node, "kernel_shape", {n.kernel, n.kernel});
        intsAttr(node, "strides", {n.stride, n.stride});
        intsAttr(node, "pads", {n.pad, n.pad, n.pad, n.pad});
        floatInitializer(g, "w" + std::to_string(i), n.weight, {n.outChannels, n.inChannels, n.kernel, n.kernel});
        floatInitializer(g, "b" + std::to_string(i), n.bias, {n.outChannels});
        break;
      case NetOp::MaxPool:
        node->set_op_type("MaxPool");
        intsAttr(node, "kernel_shape", {n.kernel, n.kernel});
        intsAttr(node, "strides", {n.stride, n.stride});
        intsAttr(node, "pads", {n.pad, n.pad, n.pad, n.pad});
        break;
      case NetOp::Add: node->set_op_type("Add"); break;
      case NetOp::GlobalAveragePool: node->set_op_type("GlobalAveragePool"); break;
    }
    if (n.relu) {
      onnx::NodeProto* relu = g->add_node();
      relu->set_name("relu" + std::to_string(i));
      relu->set_op_type("Relu");
      relu->add_input(pre);
      relu->add_output(out);
    }
  }
  onnx::NodeProto* flat = g->add_node();
  flat->set_name("flatten");
  flat->set_op_type("Flatten");
  flat->add_input(tensorName(int(spec.nodes.size()) - 1));
  flat->add_output("features");
  onnx::AttributeProto* axis = flat->add_attribute();
  axis->set_name("axis");
  axis->set_type(onnx::AttributeProto::INT);
  axis->set_i(1);
  tensorType(g->add_output(), "features", {spec.featureDim()});
  return model;
}

std::vector<int64_t> intsOf(const onnx::NodeProto& n, const char* name) {
  for (const auto& a : n.attribute())
    if (a.name() == name) return std::vector<int64_t>(a.ints().begin(), a.ints().end());
  return {};
}

}  // namespace

void writeOnnx(const NetSpec& spec, const std::string& path, const std::string& docString) {
  const onnx::ModelProto model = buildModel(spec, docString);
  try {
    onnx::checker::check_model(model);
  } catch (const std::exception& e) {
    throw Error("ONNX checker refused the model '" + spec.name + "': " + e.what());
  }
  std::string bytes;
  if (!model.SerializeToString(&bytes)) throw Error("cannot serialize the ONNX model '" + spec.name + "'");
  writeFileAtomic(path, bytes);
}

void checkOnnxFile(const std::string& path) {
  const std::string bytes = readFile(path);
  onnx::ModelProto model;
  if (!model.ParseFromString(bytes)) throw FormatError(path, "file", "not an ONNX model (protobuf parse failed)");
  try {
    onnx::checker::check_model(model);
  } catch (const std::exception& e) {
    throw FormatError(path, "model", std::string("ONNX checker: ") + e.what());
  }
}

NetSpec readOnnx(const std::string& path) {
  const std::string bytes = readFile(path);
  onnx::ModelProto model;
  if (!model.ParseFromString(bytes)) throw FormatError(path, "file", "not an ONNX model (protobuf parse failed)");
  const onnx::GraphProto& g = model.graph();
  NetSpec s;
  s.name = g.name();
  if (g.input_size() < 1) throw FormatError(path, "graph", "no input");
  // Every number is range-checked in 64 bits before it becomes an int of the spec.
  auto small = [&](int64_t v, int64_t lo, int64_t hi, const std::string& where, const char* what) {
    if (v < lo || v > hi) {
      throw FormatError(path, where, std::string(what) + " " + std::to_string(v) + " outside [" + std::to_string(lo) +
                                         ", " + std::to_string(hi) + "]");
    }
    return int(v);
  };
  const auto& dims = g.input(0).type().tensor_type().shape().dim();
  const std::string inWhere = "input " + g.input(0).name();
  if (dims.size() != 4) throw FormatError(path, inWhere, "expected a 4-D input");
  s.inputChannels = small(dims[1].dim_value(), 1, 4096, inWhere, "channels");
  s.inputSize = small(dims[2].dim_value(), 1, 8192, inWhere, "size");
  std::map<std::string, const onnx::TensorProto*> init;
  for (const auto& t : g.initializer()) init[t.name()] = &t;
  auto floats = [&](const std::string& name, const std::string& where) {
    auto it = init.find(name);
    if (it == init.end() || it->second->data_type() != onnx::TensorProto::FLOAT)
      throw FormatError(path, where, "missing float initializer '" + name + "'");
    const onnx::TensorProto& t = *it->second;
    std::vector<float> v;
    if (!t.raw_data().empty()) {
      if (t.raw_data().size() % sizeof(float) != 0) throw FormatError(path, where, "initializer '" + name + "': torn float data");
      v.resize(t.raw_data().size() / sizeof(float));
      std::memcpy(v.data(), t.raw_data().data(), v.size() * sizeof(float));
    } else {
      v.assign(t.float_data().begin(), t.float_data().end());
    }
    return v;
  };
  std::map<std::string, int> producer{{g.input(0).name(), -1}};
  auto inputOf = [&](const onnx::NodeProto& n, int k, const std::string& where) {
    if (k >= n.input_size()) throw FormatError(path, where, "expected at least " + std::to_string(k + 1) + " input(s)");
    auto it = producer.find(n.input(k));
    if (it == producer.end()) throw FormatError(path, where, "unknown input tensor '" + n.input(k) + "'");
    return it->second;
  };
  for (const auto& n : g.node()) {
    const std::string where = "node '" + n.name() + "' (" + n.op_type() + ")";
    if (n.output_size() < 1) throw FormatError(path, where, "no output");
    if (n.op_type() == "Relu") {
      const int p = inputOf(n, 0, where);
      if (p < 0 || s.nodes[size_t(p)].relu) throw FormatError(path, where, "unsupported ReLU placement");
      s.nodes[size_t(p)].relu = true;
      producer[n.output(0)] = p;
      continue;
    }
    if (n.op_type() == "Flatten") {
      producer[n.output(0)] = inputOf(n, 0, where);
      continue;
    }
    NetNode nd;
    nd.inputs = {inputOf(n, 0, where)};
    if (n.op_type() == "Conv") {
      nd.op = NetOp::Conv;
      const auto k = intsOf(n, "kernel_shape"), st = intsOf(n, "strides"), pads = intsOf(n, "pads");
      if (k.size() != 2 || k[0] != k[1] || n.input_size() != 3) throw FormatError(path, where, "unsupported conv");
      nd.kernel = small(k[0], 1, 64, where, "kernel");
      nd.stride = st.empty() ? 1 : small(st[0], 1, 64, where, "stride");
      nd.pad = pads.empty() ? 0 : small(pads[0], 0, 64, where, "pad");
      nd.weight = floats(n.input(1), where);
      nd.bias = floats(n.input(2), where);
      nd.outChannels = int(nd.bias.size());
      nd.inChannels = nd.outChannels > 0 ? int(nd.weight.size() / (size_t(nd.outChannels) * size_t(nd.kernel * nd.kernel))) : 0;
    } else if (n.op_type() == "MaxPool") {
      nd.op = NetOp::MaxPool;
      const auto k = intsOf(n, "kernel_shape"), st = intsOf(n, "strides"), pads = intsOf(n, "pads");
      if (k.size() != 2) throw FormatError(path, where, "unsupported pool");
      nd.kernel = small(k[0], 1, 64, where, "kernel");
      nd.stride = st.empty() ? 1 : small(st[0], 1, 64, where, "stride");
      nd.pad = pads.empty() ? 0 : small(pads[0], 0, 64, where, "pad");
    } else if (n.op_type() == "Add") {
      nd.op = NetOp::Add;
      nd.inputs.push_back(inputOf(n, 1, where));
    } else if (n.op_type() == "GlobalAveragePool") {
      nd.op = NetOp::GlobalAveragePool;
    } else {
      throw FormatError(path, where, "operator not supported by the justask reader");
    }
    s.nodes.push_back(std::move(nd));
    producer[n.output(0)] = int(s.nodes.size()) - 1;
  }
  try {
    s.validate();
  } catch (const InvalidArgument& e) {
    throw FormatError(path, "graph", e.what());
  }
  return s;
}

}  // namespace justask::agent
