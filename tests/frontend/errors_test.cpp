// Bad input to the front end: each a wren::Error with the right code and a
// one-line message naming what is wrong, never a crash.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "expect_error.h"
#include "onnx_builder.h"
#include "synthetic_net.h"
#include "wren/base/data_path.h"
#include "wren/base/error.h"
#include "wren/evaluation/golden.h"
#include "wren/formats/dory_golden.h"
#include "wren/frontend/import.h"

namespace wren::test {
namespace {

namespace fs = std::filesystem;

frontend::ImportOptions with_dialect(ir::Dialect d) {
  frontend::ImportOptions o;
  o.dialect = d;
  return o;
}

fs::path temp_file(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "wren-frontend-tests";
  fs::create_directories(dir);
  return dir / (std::to_string(::getpid()) + "-" + name);
}

void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

std::string model_bytes() {
  std::ifstream f(find_data("models/nemo-dronet/model_int.onnx"), std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

TEST(FrontendErrors, TruncatedModel) {
  const std::string bytes = model_bytes();
  for (std::size_t cut : {bytes.size() / 2, bytes.size() - 3, std::size_t{17}}) {
    const fs::path p = temp_file("truncated.onnx");
    write_bytes(p, bytes.substr(0, cut));
    expect_error([&] { frontend::import_onnx(p); }, ErrorCode::invalid_model, {p.string()});
    fs::remove(p);
  }
}

TEST(FrontendErrors, GarbageAndEmptyFiles) {
  const fs::path p = temp_file("garbage.onnx");
  std::string junk(4096, '\0');
  for (std::size_t i = 0; i < junk.size(); ++i)
    junk[i] = static_cast<char>((i * 2654435761u) >> 13);
  write_bytes(p, junk);
  expect_error([&] { frontend::import_onnx(p); }, ErrorCode::invalid_model, {"not an ONNX model"});
  write_bytes(p, "");
  expect_error([&] { frontend::import_onnx(p); }, ErrorCode::invalid_model, {"empty"});
  write_bytes(p, "# relu1 (shape [2]),\n1,\n2,\n");
  expect_error([&] { frontend::import_onnx(p); }, ErrorCode::invalid_model, {"ONNX"});
  fs::remove(p);
  expect_error([&] { frontend::import_onnx(temp_file("does-not-exist.onnx")); }, ErrorCode::io,
               {"cannot open"});
}

TEST(FrontendErrors, CorruptedBytesNeverCrash) {
  const std::string bytes = model_bytes();
  const fs::path p = temp_file("flipped.onnx");
  for (unsigned k = 1; k <= 8; ++k) {
    std::string b = bytes;
    for (std::size_t i = k * 97; i < b.size(); i += b.size() / 7 + k)
      b[i] = static_cast<char>(b[i] ^ 0x5a);
    write_bytes(p, b);
    try {
      frontend::import_onnx(p);  // a flip inside weight data may still lower
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::invalid_model) << e.what();
    }
  }
  fs::remove(p);
}

TEST(FrontendErrors, UnsupportedOpset) {
  for (int opset : {3, 18}) {
    OnnxBuilder b(opset);
    b.input("x", {1, 1, 4, 4});
    b.output(OnnxBuilder::out(b.node("Relu", {"x"})));
    const fs::path p = temp_file("opset.onnx");
    b.save(p);
    expect_error([&] { frontend::import_onnx(p); }, ErrorCode::invalid_model,
                 {"opset " + std::to_string(opset), "supported: 7 to 13"});
    fs::remove(p);
  }
}

TEST(FrontendErrors, UnsupportedOperatorNamesNodeAndOperator) {
  OnnxBuilder b;
  b.input("x", {1, 1, 6, 6});
  auto& n = b.node("Conv", {"x", b.init_float({2, 1, 3, 3}, std::vector<float>(18, 1.0f))});
  auto& r = b.node("Relu", {OnnxBuilder::out(n)});
  b.output(OnnxBuilder::out(r));
  const fs::path p = temp_file("relu.onnx");
  b.save(p);
  expect_error([&] { frontend::import_onnx(p, with_dialect(ir::Dialect::nemo)); },
               ErrorCode::invalid_model, {"Relu_1", "Relu", "nemo pattern"});
  // Detection fails too, naming the chain it saw.
  expect_error([&] { frontend::import_onnx(p); }, ErrorCode::invalid_model,
               {"cannot detect the dialect", "Conv -> Relu"});
  // `check` reports it per node instead of throwing.
  const auto report = frontend::check_onnx(p, with_dialect(ir::Dialect::nemo));
  EXPECT_FALSE(report.ok());
  ASSERT_EQ(report.nodes.size(), 2u);
  EXPECT_EQ(report.nodes[1].kind, frontend::NodeStatus::Kind::unsupported);
  fs::remove(p);

  OnnxBuilder lstm;
  lstm.input("x", {1, 1, 6, 6});
  lstm.output(OnnxBuilder::out(lstm.node("LSTM", {"x"})));
  lstm.save(p);
  expect_error([&] { frontend::import_onnx(p, with_dialect(ir::Dialect::quantlab)); },
               ErrorCode::invalid_model, {"LSTM_0", "unsupported operator LSTM"});
  const auto r2 = frontend::check_onnx(p);
  EXPECT_EQ(r2.nodes.at(0).kind, frontend::NodeStatus::Kind::unsupported);
  fs::remove(p);
}

TEST(FrontendErrors, MissingInitializer) {
  OnnxBuilder b;
  b.input("x", {1, 1, 6, 6});
  b.output(OnnxBuilder::out(b.node("Conv", {"x", "no_such_weight"})));
  const fs::path p = temp_file("missing.onnx");
  b.save(p);
  expect_error([&] { frontend::import_onnx(p); }, ErrorCode::invalid_model,
               {"no_such_weight", "missing initializer"});
  fs::remove(p);
}

// A NEMO conv chain with one step altered: the error names that node.
fs::path nemo_chain(const std::string& variant) {
  OnnxBuilder b;
  b.input("x", {1, 2, 5, 5});
  auto& conv = b.node("Conv", {"x", b.init_float({3, 2, 3, 3}, std::vector<float>(54, 1.0f))});
  OnnxBuilder::attr(conv, "pads", std::vector<int64_t>{1, 1, 1, 1});
  const float kappa = variant == "fractional_kappa" ? 1.5f : 3.0f;
  auto& mk =
      b.node("Mul", {b.init_float({1, 3, 1, 1}, {kappa, kappa, kappa}), OnnxBuilder::out(conv)});
  auto& al = b.node("Add", {OnnxBuilder::out(mk), b.init_float({1, 3, 1, 1}, {5, 6, 7})});
  auto& c1 = b.node("Cast", {OnnxBuilder::out(al)});
  OnnxBuilder::attr(c1, "to", int64_t{onnx::TensorProto::INT64});
  auto& mm = b.node("Mul", {OnnxBuilder::out(c1), b.const_int64({1}, {3})});
  auto& dv = b.node("Div", {OnnxBuilder::out(mm), b.const_int64({}, {variant == "div3" ? 3 : 16})});
  std::string last = OnnxBuilder::out(dv);
  if (variant != "no_clip") {
    auto& cl = b.node(variant == "relu_instead_of_clip" ? "Relu" : "Clip", {last});
    OnnxBuilder::attr_f(cl, "min", 0.0f);
    OnnxBuilder::attr_f(cl, "max", 255.0f);
    last = OnnxBuilder::out(cl);
  }
  b.output(last);
  const fs::path p = temp_file(variant + ".onnx");
  b.save(p);
  return p;
}

TEST(FrontendErrors, AlmostMatchingPatternsNameTheNode) {
  const fs::path ok = nemo_chain("ok");
  EXPECT_EQ(frontend::import_onnx(ok).graph.ops.size(), 1u);
  fs::remove(ok);
  struct Expect {
    std::string variant;
    std::vector<std::string> parts;
  };
  for (const Expect& e :
       {Expect{"div3", {"Div_", "not a positive power of two"}},
        Expect{"fractional_kappa", {"Mul_", "kappa", "1.5", "not an integer"}},
        Expect{"relu_instead_of_clip", {"Relu_", "unexpected Relu", "nemo pattern"}},
        Expect{"no_clip", {"Div_", "exactly one node"}}}) {
    const fs::path p = nemo_chain(e.variant);
    expect_error([&] { frontend::import_onnx(p); }, ErrorCode::invalid_model, e.parts);
    fs::remove(p);
  }
}

TEST(FrontendErrors, WrongInputSize) {
  const fs::path model = find_data("models/nemo-dronet/model_int.onnx");
  const ir::Graph g = frontend::import_onnx(model).graph;
  formats::GoldenTensor in;
  in.file = "small-input.txt";
  in.shape = {1, 100, 100};
  in.values.assign(10000, 3.0);
  expect_error([&] { evaluation::input_from_golden(in, g.tensor(g.input)); },
               ErrorCode::invalid_data, {"small-input.txt", "[1, 100, 100]", "[1, 1, 200, 200]"});
  in.shape = {1, 200, 200};
  in.values.assign(40000, 300.0);
  expect_error([&] { evaluation::input_from_golden(in, g.tensor(g.input)); },
               ErrorCode::invalid_data, {"small-input.txt", "300", "outside u8"});
  in.values.assign(40000, 1.0);
  EXPECT_NO_THROW(evaluation::input_from_golden(in, g.tensor(g.input)));
  // The executor refuses a tensor of another shape as well.
  expect_error(
      [&] {
        ir::run_reference(g, ir::TensorData::zeros({100, 100, 1}, ir::DType::u8));
      },
      ErrorCode::invalid_data, {"[100, 100, 1]", "[200, 200, 1]"});
}

TEST(FrontendErrors, GoldenFileOfWrongLength) {
  const fs::path p = temp_file("out_layer0.txt");
  // Consistent with its own header but not with the layer's output.
  write_bytes(
      p,
      "# relu1 (shape [2, 2, "
      "2]),\\\n1.000,\\\n2.000,\\\n3.000,\\\n4.000,\\\n5.000,\\\n6.000,\\\n7.000,\\\n8.000,\\\n");
  const auto golden = formats::read_dory_golden(p);
  const auto actual = ir::TensorData::zeros({3, 3, 2}, ir::DType::u8);
  expect_error([&] { evaluation::compare_with_golden(actual, golden); }, ErrorCode::invalid_data,
               {p.string(), "8 values", "[3, 3, 2]"});
  // Inconsistent with its header.
  write_bytes(p, "# relu1 (shape [2, 2, 2]),\n1,\n2,\n3,\n");
  expect_error([&] { formats::read_dory_golden(p); }, ErrorCode::invalid_data,
               {p.string(), "3 values"});
  fs::remove(p);
}

}  // namespace
}  // namespace wren::test
