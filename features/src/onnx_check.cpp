#include "onnx_check.h"

#include <onnx/checker.h>
#include <onnx/onnx_pb.h>

#include <cstdint>

#include "justask/core/error.h"
#include "justask/core/file_util.h"

namespace justask::features {

namespace {

// Bytes of one element stored in raw_data, 0 for a type OpenCV cannot hold.
size_t elementBytes(int type) {
  switch (type) {
    case onnx::TensorProto::FLOAT: case onnx::TensorProto::INT32: case onnx::TensorProto::UINT32: return 4;
    case onnx::TensorProto::DOUBLE: case onnx::TensorProto::INT64: case onnx::TensorProto::UINT64: return 8;
    case onnx::TensorProto::INT16: case onnx::TensorProto::UINT16: case onnx::TensorProto::FLOAT16:
    case onnx::TensorProto::BFLOAT16: return 2;
    case onnx::TensorProto::INT8: case onnx::TensorProto::UINT8: case onnx::TensorProto::BOOL: return 1;
    default: return 0;
  }
}

// Elements in the tensor's typed (not raw) field.
int64_t typedCount(const onnx::TensorProto& t) {
  switch (t.data_type()) {
    case onnx::TensorProto::FLOAT: return t.float_data_size();
    case onnx::TensorProto::DOUBLE: return t.double_data_size();
    case onnx::TensorProto::INT64: return t.int64_data_size();
    case onnx::TensorProto::UINT32: case onnx::TensorProto::UINT64: return t.uint64_data_size();
    default: return t.int32_data_size();  // INT32, INT16, INT8, UINT16, UINT8, BOOL, FLOAT16, BFLOAT16
  }
}

void checkTensor(const std::string& path, const onnx::TensorProto& t, const std::string& where) {
  const std::string at = where + " tensor '" + t.name().substr(0, 80) + "'";
  if (t.data_location() == onnx::TensorProto::EXTERNAL || t.external_data_size() > 0) {
    throw FormatError(path, at, "external tensor data is not read (keep the weights inside the file)");
  }
  const size_t bytes = elementBytes(t.data_type());
  if (bytes == 0) throw FormatError(path, at, "element type " + std::to_string(t.data_type()) + " is not supported");
  constexpr int64_t kMax = int64_t(1) << 31;
  int64_t count = 1;
  for (const int64_t d : t.dims()) {
    if (d < 0 || d >= kMax) throw FormatError(path, at, "dimension " + std::to_string(d) + " outside [0, 2^31)");
    if (d != 0 && count > kMax / d) throw FormatError(path, at, "more than 2^31 elements");
    count *= d;
  }
  const int64_t stored = t.has_raw_data() ? int64_t(t.raw_data().size()) : typedCount(t) * int64_t(bytes);
  if (stored != count * int64_t(bytes)) {
    throw FormatError(path, at, "holds " + std::to_string(stored) + " bytes, its dims say " + std::to_string(count * int64_t(bytes)));
  }
}

void checkGraph(const std::string& path, const onnx::GraphProto& g, int depth) {
  if (depth > 16) throw FormatError(path, "graph '" + g.name().substr(0, 80) + "'", "subgraphs nested deeper than 16");
  for (const auto& t : g.initializer()) checkTensor(path, t, "initializer");
  for (const auto& n : g.node()) {
    const std::string where = "node '" + n.name().substr(0, 80) + "' (" + n.op_type().substr(0, 40) + ")";
    for (const auto& a : n.attribute()) {
      if (a.has_t()) checkTensor(path, a.t(), where + " attribute '" + a.name() + "'");
      for (const auto& t : a.tensors()) checkTensor(path, t, where + " attribute '" + a.name() + "'");
      if (a.has_g()) checkGraph(path, a.g(), depth + 1);
      for (const auto& sub : a.graphs()) checkGraph(path, sub, depth + 1);
    }
  }
}

}  // namespace

void checkOnnxTensors(const std::string& path) {
  const std::string bytes = readFile(path);
  onnx::ModelProto model;
  if (!model.ParseFromString(bytes)) throw FormatError(path, "file", "not an ONNX model (protobuf parse failed)");
  checkGraph(path, model.graph(), 0);
  // The ONNX project's own checker: every node's inputs defined, attributes of the right types,
  // known operators of the declared opset (OpenCV's importer assumes all of it).
  try {
    onnx::checker::check_model(model);
  } catch (const std::exception& e) {
    throw FormatError(path, "model", std::string("ONNX checker: ") + e.what());
  }
}

}  // namespace justask::features
