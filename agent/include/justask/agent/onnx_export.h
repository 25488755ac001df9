#pragma once
// The project's ONNX exporter: a NetSpec (cnn.h) as an onnx::ModelProto built with the ONNX
// project's protobuf classes (Debian libonnx-dev), checked with onnx::checker::check_model
// before it is written. Opset 13, IR version 7; input "image" [N, C, S, S] (N symbolic),
// output "features" [N, D]. Nodes: Conv, Relu, MaxPool, Add, GlobalAveragePool, Flatten.

#include <string>

#include "justask/agent/cnn.h"

namespace justask::agent {

/// Writes `spec` as ONNX to `path` atomically. `docString` goes into the model's doc_string
/// (e.g. the training command). Throws InvalidArgument (an invalid spec), Error (the checker
/// refused the model; its message included), IoError.
void writeOnnx(const NetSpec& spec, const std::string& path, const std::string& docString = "");

/// Reads an ONNX file this exporter wrote (the node subset above; Conv weights as float
/// initializers) back into a NetSpec. Throws IoError, FormatError naming the file and the node.
NetSpec readOnnx(const std::string& path);

/// Runs onnx::checker::check_model on a file. Throws FormatError with the checker's message.
void checkOnnxFile(const std::string& path);

}  // namespace justask::agent
