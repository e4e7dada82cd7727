// Read-only view of an ONNX model for the lowerings: the parsed protobuf,
// its constant tensors (initializers and Constant nodes) as numbers, and the
// producer / consumer relations of every value. Private to the front end.
#pragma once

#include <onnx/onnx_pb.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace wren::frontend {

// Opsets whose operator semantics the lowerings implement (ai.onnx domain).
constexpr int kMinOpset = 7;
constexpr int kMaxOpset = 13;

// A constant tensor's values. Integer ONNX types are kept exact in `ints`;
// float types in `floats`. `integer(i)` returns either kind as an integer or
// fails when the value is not integral.
struct ConstTensor {
  std::string name;
  std::vector<int64_t> dims;
  bool is_integer_type = false;
  std::vector<int64_t> ints;
  std::vector<double> floats;

  std::size_t size() const { return is_integer_type ? ints.size() : floats.size(); }
  double value(std::size_t i) const {
    return is_integer_type ? static_cast<double>(ints[i]) : floats[i];
  }
  // `what` names the use for the error message ("node Mul_1: kappa").
  int64_t integer(std::size_t i, const std::string& what) const;
};

class OnnxModel {
 public:
  // Parses `path`; throws Error(io) when unreadable, Error(invalid_model) for
  // anything that is not a usable ONNX model of a supported opset.
  explicit OnnxModel(const std::filesystem::path& path);

  const std::filesystem::path& path() const { return path_; }
  const onnx::GraphProto& graph() const { return model_.graph(); }
  int opset() const { return opset_; }
  int node_count() const { return graph().node_size(); }
  const onnx::NodeProto& node(int i) const { return graph().node(i); }
  std::string node_label(int i) const;  // "'Conv_0' (Conv)"

  // The model's single activation input (graph inputs that are not initializers).
  const onnx::ValueInfoProto& input() const;
  std::vector<std::string> output_names() const;
  bool is_graph_output(const std::string& value) const;

  const ConstTensor* constant(const std::string& value) const;
  bool is_constant(const std::string& value) const { return constant(value) != nullptr; }
  // Node index producing `value`, or -1 (graph input, initializer).
  int producer(const std::string& value) const;
  const std::vector<int>& consumers(const std::string& value) const;

  // Attribute accessors; `fallback` when absent.
  static const onnx::AttributeProto* attribute(const onnx::NodeProto& n, const std::string& name);
  static int64_t attr_int(const onnx::NodeProto& n, const std::string& name, int64_t fallback);
  static double attr_float(const onnx::NodeProto& n, const std::string& name, double fallback);
  static std::string attr_string(const onnx::NodeProto& n, const std::string& name,
                                 const std::string& fallback);
  static std::vector<int64_t> attr_ints(const onnx::NodeProto& n, const std::string& name,
                                        std::vector<int64_t> fallback);

 private:
  std::filesystem::path path_;
  onnx::ModelProto model_;
  int opset_ = 0;
  std::map<std::string, ConstTensor> constants_;
  std::map<std::string, int> producer_;
  std::map<std::string, std::vector<int>> consumers_;
  std::vector<std::string> outputs_;
};

// Decodes a TensorProto (raw_data or typed fields); `where` prefixes errors.
ConstTensor decode_tensor(const onnx::TensorProto& t, const std::string& where);

std::string dims_text(const std::vector<int64_t>& dims);

}  // namespace wren::frontend
