// Builds small ONNX models in test code through the protobuf API.
#pragma once

#include <onnx/onnx_pb.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace wren::test {

class OnnxBuilder {
 public:
  explicit OnnxBuilder(int opset = 9) {
    model_.set_ir_version(6);
    model_.set_producer_name("wren-tests");
    auto* op = model_.add_opset_import();
    op->set_domain("");
    op->set_version(opset);
    model_.mutable_graph()->set_name("synthetic");
  }

  onnx::ModelProto& model() { return model_; }
  onnx::GraphProto& graph() { return *model_.mutable_graph(); }

  std::string input(const std::string& name, const std::vector<int64_t>& dims) {
    auto* in = graph().add_input();
    in->set_name(name);
    auto* tt = in->mutable_type()->mutable_tensor_type();
    tt->set_elem_type(onnx::TensorProto::FLOAT);
    for (int64_t d : dims) tt->mutable_shape()->add_dim()->set_dim_value(d);
    return name;
  }
  void output(const std::string& name) { graph().add_output()->set_name(name); }

  // Float initializer (raw_data when `raw`, float_data otherwise).
  std::string init_float(const std::vector<int64_t>& dims, const std::vector<float>& values,
                         bool raw = true) {
    auto* t = graph().add_initializer();
    t->set_name(fresh("w"));
    t->set_data_type(onnx::TensorProto::FLOAT);
    for (int64_t d : dims) t->add_dims(d);
    if (raw) {
      t->set_raw_data(std::string(reinterpret_cast<const char*>(values.data()), values.size() * 4));
    } else {
      for (float v : values) t->add_float_data(v);
    }
    return t->name();
  }

  // Constant node of int64 (dims may be empty for a scalar).
  std::string const_int64(const std::vector<int64_t>& dims, const std::vector<int64_t>& values) {
    onnx::TensorProto t;
    t.set_data_type(onnx::TensorProto::INT64);
    for (int64_t d : dims) t.add_dims(d);
    for (int64_t v : values) t.add_int64_data(v);
    return constant(t);
  }
  std::string const_float(const std::vector<int64_t>& dims, const std::vector<float>& values) {
    onnx::TensorProto t;
    t.set_data_type(onnx::TensorProto::FLOAT);
    for (int64_t d : dims) t.add_dims(d);
    t.set_raw_data(std::string(reinterpret_cast<const char*>(values.data()), values.size() * 4));
    return constant(t);
  }

  onnx::NodeProto& node(const std::string& op, const std::vector<std::string>& inputs) {
    auto* n = graph().add_node();
    n->set_op_type(op);
    n->set_name(op + "_" + std::to_string(graph().node_size() - 1));
    for (const auto& i : inputs) n->add_input(i);
    n->add_output(fresh("v"));
    return *n;
  }
  static std::string out(const onnx::NodeProto& n) { return n.output(0); }

  static void attr(onnx::NodeProto& n, const std::string& name, int64_t v) {
    auto* a = n.add_attribute();
    a->set_name(name);
    a->set_type(onnx::AttributeProto::INT);
    a->set_i(v);
  }
  static void attr(onnx::NodeProto& n, const std::string& name, const std::vector<int64_t>& v) {
    auto* a = n.add_attribute();
    a->set_name(name);
    a->set_type(onnx::AttributeProto::INTS);
    for (int64_t x : v) a->add_ints(x);
  }
  static void attr_f(onnx::NodeProto& n, const std::string& name, float v) {
    auto* a = n.add_attribute();
    a->set_name(name);
    a->set_type(onnx::AttributeProto::FLOAT);
    a->set_f(v);
  }

  void save(const std::filesystem::path& path) const {
    std::ofstream f(path, std::ios::binary);
    model_.SerializeToOstream(&f);
  }

 private:
  std::string constant(const onnx::TensorProto& t) {
    auto* n = graph().add_node();
    n->set_op_type("Constant");
    n->set_name("Constant_" + std::to_string(graph().node_size() - 1));
    n->add_output(fresh("c"));
    auto* a = n->add_attribute();
    a->set_name("value");
    a->set_type(onnx::AttributeProto::TENSOR);
    *a->mutable_t() = t;
    return n->output(0);
  }
  std::string fresh(const std::string& prefix) { return prefix + std::to_string(counter_++); }

  onnx::ModelProto model_;
  int counter_ = 0;
};

}  // namespace wren::test
