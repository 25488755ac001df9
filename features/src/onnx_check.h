#pragma once
// Checks an ONNX file's tensors before OpenCV DNN reads it (OpenCV's importer trusts the
// declared shapes: a tensor whose data is shorter than its dims overflows a buffer).

#include <string>

namespace justask::features {

/// Parses `path` as an ONNX model and checks every tensor (initializers and Constant / tensor
/// attributes, subgraphs included): dims in [0, 2^31), at most 2^31 elements, a known element
/// type, stored data exactly as long as the dims say, no external data; then the ONNX
/// project's checker (onnx::checker::check_model). Throws FormatError naming the file and the
/// tensor, or with the checker's message.
void checkOnnxTensors(const std::string& path);

}  // namespace justask::features
