// The NEMO ops of DORY's example suite beyond PULP-Dronet: Pad folded into
// the next Conv / pool, AveragePool with its integer requantization, 1-D
// networks ([1, C, L]) with dilated causal convolutions, and Softmax /
// LogSoftmax after the last layer. Synthetic ONNX models of each pattern are
// built here, imported, run on the reference executor and compared layer by
// layer with a direct evaluation of the ONNX graph (onnx_eval.h); then
// compiled at two L1 budgets and run in emulate (1 and 8 cores) and fast
// mode, every layer equal to the reference. The shared TCN_T and dscnn_test
// networks are checked against DORY's golden files the same way.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "../frontend/onnx_builder.h"
#include "../frontend/onnx_eval.h"
#include "exec_support.h"
#include "expect_error.h"
#include "onnx_values.h"
#include "wren/base/data_path.h"
#include "wren/frontend/import.h"
#include "wren/ir/text.h"

namespace wren::exec_test {
namespace {

namespace fs = std::filesystem;
using runtime::ExecMode;
using runtime::ExecOptions;
using test::OnnxBuilder;
using test::OnnxEval;
using test::Value;

fs::path temp_model(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "wren-nemo-ops-tests";
  fs::create_directories(dir);
  return dir / (name + "-" + std::to_string(::getpid()) + ".onnx");
}

// Builds NEMO-dialect layers on NCHW (or NCL) activations.
class NemoNet {
 public:
  explicit NemoNet(unsigned seed) : rng_(seed) {}
  OnnxBuilder& b() { return b_; }

  int uniform(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }

  std::string pad(const std::string& x, const std::vector<int64_t>& pads) {
    auto& n = b_.node("Pad", {x});
    OnnxBuilder::attr(n, "pads", pads);
    return OnnxBuilder::out(n);
  }

  // Conv (1-D when `one_d`) + NEMO requant: Mul(kappa) Add(lambda) Cast Mul(m) Div(2^d) Cast Clip.
  std::string conv(const std::string& x, int in_c, int out_c, std::vector<int64_t> k,
                   std::vector<int64_t> dil, std::vector<int64_t> pads, int group, bool one_d) {
    const int icg = in_c / group;
    std::vector<int64_t> wdims{out_c, icg};
    int window = icg;
    for (int64_t v : k) wdims.push_back(v), window *= static_cast<int>(v);
    std::vector<float> w(static_cast<std::size_t>(out_c) * window);
    for (float& v : w) v = static_cast<float>(uniform(-20, 20));
    auto& c = b_.node("Conv", {x, b_.init_float(wdims, w)});
    OnnxBuilder::attr(c, "kernel_shape", k);
    OnnxBuilder::attr(c, "dilations", dil);
    OnnxBuilder::attr(c, "pads", pads);
    OnnxBuilder::attr(c, "strides", std::vector<int64_t>(k.size(), 1));
    OnnxBuilder::attr(c, "group", int64_t{group});
    const double acc_typ = 100.0 * 12.0 * std::sqrt(static_cast<double>(window));
    const int m = uniform(2, 9);
    const int d = static_cast<int>(std::lround(std::log2(acc_typ * 1500.0 * m / 100.0)));
    std::vector<float> kappa(static_cast<std::size_t>(out_c)), lambda(kappa.size());
    for (int o = 0; o < out_c; ++o) {
      kappa[o] = static_cast<float>(uniform(1000, 2000));
      lambda[o] = std::floor(static_cast<float>(std::ldexp(uniform(-80, 120), d) / m));
    }
    const std::vector<int64_t> cdims =
        one_d ? std::vector<int64_t>{1, out_c, 1} : std::vector<int64_t>{1, out_c, 1, 1};
    auto& mk = b_.node("Mul", {b_.init_float(cdims, kappa), OnnxBuilder::out(c)});
    auto& al = b_.node("Add", {OnnxBuilder::out(mk), b_.init_float(cdims, lambda)});
    auto& c1 = b_.node("Cast", {OnnxBuilder::out(al)});
    OnnxBuilder::attr(c1, "to", int64_t{onnx::TensorProto::INT64});
    auto& mm = b_.node("Mul", {OnnxBuilder::out(c1), b_.const_int64({1}, {m})});
    auto& dv = b_.node("Div", {OnnxBuilder::out(mm), b_.const_int64({}, {int64_t{1} << d})});
    auto& c2 = b_.node("Cast", {OnnxBuilder::out(dv)});
    OnnxBuilder::attr(c2, "to", int64_t{onnx::TensorProto::FLOAT});
    auto& cl = b_.node("Clip", {OnnxBuilder::out(c2)});
    OnnxBuilder::attr_f(cl, "min", 0.0f);
    OnnxBuilder::attr_f(cl, "max", 255.0f);
    return OnnxBuilder::out(cl);
  }

  // AveragePool -> Mul(K) -> Mul(m) -> Div(2^d) -> Floor [-> Clip]; m odd and
  // 2^d > K * 255 * m / 64 so that the float evaluation is exact.
  std::string avgpool(const std::string& x, const std::vector<int64_t>& k,
                      const std::vector<int64_t>& strides, const std::vector<int64_t>& pads,
                      bool global, bool clip) {
    auto& p = b_.node(global ? "GlobalAveragePool" : "AveragePool", {x});
    int64_t window = 1;
    for (int64_t v : k) window *= v;
    if (!global) {
      OnnxBuilder::attr(p, "kernel_shape", k);
      OnnxBuilder::attr(p, "strides", strides);
      OnnxBuilder::attr(p, "pads", pads);
      bool any = false;
      for (int64_t v : pads) any |= v != 0;
      if (any) OnnxBuilder::attr(p, "count_include_pad", int64_t{1});
    }
    const int m = 2 * uniform(8, 30) + 1;
    const int d = static_cast<int>(std::ceil(std::log2(static_cast<double>(window) * 255 * m)));
    auto& mk = b_.node("Mul", {OnnxBuilder::out(p), b_.const_float({1}, {float(window)})});
    auto& mm = b_.node("Mul", {OnnxBuilder::out(mk), b_.const_float({1}, {float(m)})});
    // The result spans about 0..63: every layer stays non-degenerate.
    auto& dv =
        b_.node("Div", {OnnxBuilder::out(mm), b_.const_float({1}, {std::ldexp(1.0f, d - 6)})});
    auto& fl = b_.node("Floor", {OnnxBuilder::out(dv)});
    if (!clip) return OnnxBuilder::out(fl);
    auto& cl = b_.node("Clip", {OnnxBuilder::out(fl)});
    OnnxBuilder::attr_f(cl, "min", 0.0f);
    OnnxBuilder::attr_f(cl, "max", 40.0f);
    return OnnxBuilder::out(cl);
  }

  // Flatten -> MatMul (int32 logits) -> `post` (LogSoftmax or Softmax).
  std::string classifier(const std::string& x, int features, int classes, const char* post) {
    auto& f = b_.node("Flatten", {x});
    OnnxBuilder::attr(f, "axis", int64_t{1});
    std::vector<float> w(static_cast<std::size_t>(features) * classes);
    for (float& v : w) v = static_cast<float>(uniform(-30, 30));
    auto& mm = b_.node("MatMul", {OnnxBuilder::out(f), b_.init_float({features, classes}, w)});
    auto& s = b_.node(post, {OnnxBuilder::out(mm)});
    OnnxBuilder::attr(s, "axis", int64_t{1});
    logits_ = OnnxBuilder::out(mm);
    return OnnxBuilder::out(s);
  }
  const std::string& logits() const { return logits_; }

 private:
  OnnxBuilder b_;
  std::mt19937 rng_;
  std::string logits_;
};

// A TCN block structure: causal dilated 1-D convs (Pad on the left), a
// pointwise conv, a causal average pool, the classifier and LogSoftmax.
NemoNet tcn_like(unsigned seed, int c, int l) {
  NemoNet n(seed);
  std::string x = n.b().input("x", {1, c, l});
  x = n.pad(x, {0, 0, 4, 0, 0, 0});
  x = n.conv(x, c, 6, {3}, {2}, {0, 0}, 1, true);
  x = n.pad(x, {0, 0, 6, 0, 0, 0});
  x = n.conv(x, 6, 7, {3}, {4}, {0, 2}, 1, true);  // causal Pad plus the conv's own pads
  x = n.conv(x, 7, 7, {5}, {3}, {6, 6}, 7, true);  // depthwise, dilated, symmetric
  x = n.pad(x, {0, 0, 0, 0, 0, 0});                // a no-op Pad
  x = n.conv(x, 7, 5, {1}, {1}, {0, 0}, 1, true);
  x = n.pad(x, {0, 0, 3, 0, 0, 0});
  x = n.avgpool(x, {4}, {2}, {0, 0}, false, true);
  const int pooled = (l + 3 - 4) / 2 + 1;
  n.b().output(n.classifier(x, 5 * pooled, 4, "LogSoftmax"));
  return n;
}

// DS-CNN-like 2-D: asymmetric Pad + a no-op Pad before a strided conv,
// Pad + depthwise, pointwise, a padded average pool with
// count_include_pad, a global average pool and Softmax.
NemoNet dscnn_like(unsigned seed, int h, int w, bool global_op) {
  NemoNet n(seed);
  std::string x = n.b().input("x", {1, 1, h, w});
  x = n.pad(x, {0, 0, 2, 1, 0, 0, 3, 1});
  x = n.pad(x, {0, 0, 0, 0, 0, 0, 0, 0});
  x = n.conv(x, 1, 8, {4, 3}, {1, 1}, {0, 0, 0, 0}, 1, false);
  x = n.pad(x, {0, 0, 1, 1, 0, 0, 1, 1});
  x = n.conv(x, 8, 8, {3, 3}, {2, 1}, {1, 0, 1, 0}, 8, false);  // dilated depthwise
  x = n.conv(x, 8, 12, {1, 1}, {1, 1}, {0, 0, 0, 0}, 1, false);
  x = n.avgpool(x, {3, 3}, {2, 2}, {1, 1, 1, 1}, false, false);
  // The same pool spelled as a window over the whole map, or as GlobalAveragePool.
  const int64_t ph = (h + 2 + 2 - 3) / 2 + 1, pw = (w + 2 - 3) / 2 + 1;
  x = global_op ? n.avgpool(x, {ph, pw}, {}, {}, true, true)
                : n.avgpool(x, {ph, pw}, {1, 1}, {0, 0, 0, 0}, false, true);
  n.b().output(n.classifier(x, 12, 5, "Softmax"));
  return n;
}

// Imports `net`, checks the reference executor against the ONNX evaluation
// layer by layer, then the plans at two budgets in every mode against it.
void check_net(NemoNet& net, const std::string& name, const std::vector<int64_t>& in_dims,
               std::size_t expected_ops) {
  const fs::path path = temp_model(name);
  net.b().save(path);
  const frontend::ImportedModel imported = frontend::import_onnx(path);
  const ir::Graph& g = imported.graph;
  ASSERT_EQ(g.ops.size(), expected_ops) << ir::to_text(g);
  const frontend::CheckReport report = frontend::check_onnx(path);
  EXPECT_TRUE(report.ok()) << report.error;
  for (const auto& s : report.nodes) {
    EXPECT_NE(s.kind, frontend::NodeStatus::Kind::unsupported) << s.node;
    EXPECT_NE(s.kind, frontend::NodeStatus::Kind::not_reached) << s.node;
  }

  std::mt19937 rng(static_cast<unsigned>(expected_ops * 131 + in_dims.back()));
  const Value x = random_value(rng, in_dims, 0, 255);
  const ir::TensorData input = to_hwc(x, g.tensor(g.input));
  const auto outputs = ir::run_reference(g, input);
  OnnxEval eval(net.b().model());
  eval.run("x", x);
  for (std::size_t i = 0; i < g.ops.size(); ++i) {
    const ir::Tensor& t = g.tensor(g.ops[i].output);
    const Value& expected = eval.at(t.name);
    ASSERT_EQ(static_cast<long long>(expected.size()), t.shape.elements()) << g.ops[i].name;
    const int H = t.shape.h, W = t.shape.w, C = t.shape.c;
    long long mismatches = 0;
    std::set<int32_t> distinct;
    for (int c = 0; c < C; ++c)
      for (int y = 0; y < H; ++y)
        for (int w = 0; w < W; ++w) {
          const double e = expected.v[(static_cast<std::size_t>(c) * H + y) * W + w];
          const int32_t a = outputs[i].at((static_cast<std::size_t>(y) * W + w) * C + c);
          distinct.insert(a);
          if (static_cast<double>(a) != e && mismatches++ == 0) {
            ADD_FAILURE() << name << " op " << i << " '" << g.ops[i].name << "' (h,w,c)=(" << y
                          << "," << w << "," << c << "): expected " << e << ", wren " << a;
          }
        }
    EXPECT_EQ(mismatches, 0) << name << " op " << i << " '" << g.ops[i].name << "'";
    if (t.dtype != ir::DType::i32) {
      const auto wanted =
          std::min<std::size_t>(6, static_cast<std::size_t>(t.shape.elements()) / 3);
      EXPECT_GE(distinct.size(), wanted) << name << " op " << i << " is degenerate";
    }
  }
  // The graph output is the logits (Softmax is a reported post node).
  ASSERT_EQ(g.outputs.size(), 1u);
  EXPECT_EQ(g.tensor(g.outputs[0]).name, net.logits());

  expect_every_run_matches(g, {36700u, 16000u}, input, outputs, name);
  fs::remove(path);
}

TEST(NemoOps, OneDimensionalDilatedCausalNetwork) {
  for (unsigned seed : {1u, 2u}) {
    NemoNet net = tcn_like(seed, 2, 37 + static_cast<int>(seed) * 11);
    // 4 convs, the pool, the linear
    check_net(net, "tcn_like_" + std::to_string(seed), {1, 2, 37 + seed * 11}, 6);
  }
}

TEST(NemoOps, PadAveragePoolAndSoftmax2D) {
  NemoNet a = dscnn_like(3, 23, 11, true);
  check_net(a, "dscnn_like_global", {1, 1, 23, 11}, 6);
  NemoNet b = dscnn_like(4, 30, 9, false);
  check_net(b, "dscnn_like_window", {1, 1, 30, 9}, 6);
}

// A requantization divisor 2^d - 1 carried through plan, binder and every
// kernel path: y = floor(17 * x / 255) for x = 0..255 in emulate (1 and 8
// cores) and fast mode, at two budgets; the shift by 8 would differ on more
// than 10 of these pixels.
TEST(NemoOps, DivisorTwoToTheDMinusOneDividesExactlyInEveryMode) {
  OnnxBuilder b;
  b.input("x", {1, 1, 16, 16});
  auto& conv = b.node("Conv", {"x", b.init_float({4, 1, 1, 1}, {1.0f, 1.0f, 1.0f, 1.0f})});
  OnnxBuilder::attr(conv, "kernel_shape", std::vector<int64_t>{1, 1});
  auto& mk =
      b.node("Mul", {b.init_float({1, 4, 1, 1}, {1.0f, 2.0f, 3.0f, 5.0f}), OnnxBuilder::out(conv)});
  auto& al = b.node("Add", {OnnxBuilder::out(mk), b.init_float({1, 4, 1, 1}, {0, 0, 0, 0})});
  auto& c1 = b.node("Cast", {OnnxBuilder::out(al)});
  OnnxBuilder::attr(c1, "to", int64_t{onnx::TensorProto::INT64});
  auto& mm = b.node("Mul", {OnnxBuilder::out(c1), b.const_int64({}, {17})});
  auto& dv = b.node("Div", {OnnxBuilder::out(mm), b.const_int64({}, {255})});
  auto& c2 = b.node("Cast", {OnnxBuilder::out(dv)});
  OnnxBuilder::attr(c2, "to", int64_t{onnx::TensorProto::FLOAT});
  auto& cl = b.node("Clip", {OnnxBuilder::out(c2)});
  OnnxBuilder::attr_f(cl, "min", 0.0f);
  OnnxBuilder::attr_f(cl, "max", 255.0f);
  b.output(OnnxBuilder::out(cl));
  const fs::path path = temp_model("minus_one");
  b.save(path);
  const ir::Graph g = frontend::import_onnx(path).graph;
  fs::remove(path);
  ASSERT_EQ(g.ops.size(), 1u);
  std::vector<int32_t> x(256);
  for (int i = 0; i < 256; ++i) x[static_cast<std::size_t>(i)] = i;
  const ir::TensorData input =
      ir::TensorData::from_values(g.tensor(g.input).shape, ir::DType::u8, x);
  const int kappa[4] = {1, 2, 3, 5};
  int differ = 0;
  for (int i = 0; i < 256; ++i)
    for (int k : kappa) differ += (i * k * 17) / 255 != (i * k * 17) >> 8;
  EXPECT_GT(differ, 10);
  for_every_run(g, {36700u, 1000u}, input, "2^d - 1", [&](const runtime::RunResult& r) {
    ASSERT_EQ(r.layers.size(), 1u);
    ASSERT_EQ(r.layers[0].values.size(), 1024u);
    for (int i = 0; i < 256; ++i)
      for (int c = 0; c < 4; ++c)
        ASSERT_EQ(r.layers[0].values[static_cast<std::size_t>(i) * 4 + c],
                  std::min(255, i * kappa[c] * 17 / 255))
            << "x " << i << " channel " << c;
  });
}

TEST(NemoOps, ConvsKeepTheirDilationAndFoldedPadding) {
  NemoNet net = tcn_like(5, 2, 40);
  const fs::path path = temp_model("tcn_params");
  net.b().save(path);
  const ir::Graph g = frontend::import_onnx(path).graph;
  ASSERT_GE(g.ops.size(), 3u);
  EXPECT_EQ(g.tensor(g.input).shape, (ir::Shape{1, 40, 2}));  // [1, C, L] -> H = 1
  const auto& c0 = g.ops[0].conv();
  EXPECT_EQ(c0.dilation_w, 2);
  EXPECT_EQ(c0.pad_left, 4);
  EXPECT_EQ(c0.pad_right, 0);
  EXPECT_EQ(c0.out_w, 40);
  const auto& c1 = g.ops[1].conv();
  EXPECT_EQ(c1.dilation_w, 4);
  EXPECT_EQ(c1.pad_left, 6);   // the Pad's 6 and the conv's own 0
  EXPECT_EQ(c1.pad_right, 2);  // the conv's own
  EXPECT_EQ(g.ops[4].type, ir::OpType::avgpool);
  EXPECT_EQ(g.ops[4].pool().pad_left, 3);
  fs::remove(path);
}

// ---- unsupported patterns: one-line errors naming the node ---------------------------------

void expect_import_error(OnnxBuilder& b, const std::string& name,
                         std::initializer_list<std::string> parts) {
  const fs::path path = temp_model(name);
  b.save(path);
  test::expect_error([&] { frontend::import_onnx(path); }, ErrorCode::invalid_model, parts);
  fs::remove(path);
}

TEST(NemoOps, AveragePoolWithExcludedPaddingIsRefused) {
  NemoNet n(7);
  std::string x = n.b().input("x", {1, 1, 12, 12});
  x = n.conv(x, 1, 4, {3, 3}, {1, 1}, {1, 1, 1, 1}, 1, false);
  auto& p = n.b().node("AveragePool", {x});
  OnnxBuilder::attr(p, "kernel_shape", std::vector<int64_t>{3, 3});
  OnnxBuilder::attr(p, "pads", std::vector<int64_t>{1, 1, 1, 1});
  n.b().output(OnnxBuilder::out(p));
  expect_import_error(n.b(), "avg_exclude_pad", {"AveragePool", "count_include_pad"});
}

TEST(NemoOps, AverageWithoutAnIntegerRequantIsRefused) {
  NemoNet n(8);
  std::string x = n.b().input("x", {1, 1, 12, 12});
  x = n.conv(x, 1, 4, {3, 3}, {1, 1}, {1, 1, 1, 1}, 1, false);
  auto& p = n.b().node("AveragePool", {x});
  OnnxBuilder::attr(p, "kernel_shape", std::vector<int64_t>{3, 3});
  auto& f = n.b().node("Floor", {OnnxBuilder::out(p)});  // floor(S / 9): not a shift
  n.b().output(OnnxBuilder::out(f));
  expect_import_error(n.b(), "avg_no_rq", {"AveragePool", "not an integer multiplier and shift"});
}

TEST(NemoOps, ReflectPadAndPadIntoAddAreRefused) {
  NemoNet n(9);
  std::string x = n.b().input("x", {1, 1, 12, 12});
  auto& p = n.b().node("Pad", {x});
  OnnxBuilder::attr(p, "pads", std::vector<int64_t>{0, 0, 1, 1, 0, 0, 1, 1});
  auto* a = p.add_attribute();
  a->set_name("mode");
  a->set_type(onnx::AttributeProto::STRING);
  a->set_s("reflect");
  n.b().output(n.conv(OnnxBuilder::out(p), 1, 4, {3, 3}, {1, 1}, {0, 0, 0, 0}, 1, false));
  expect_import_error(n.b(), "pad_reflect", {"Pad", "reflect"});

  NemoNet m(10);
  std::string y = m.b().input("x", {1, 1, 12, 12});
  y = m.conv(y, 1, 4, {3, 3}, {1, 1}, {1, 1, 1, 1}, 1, false);
  const std::string padded = m.pad(y, {0, 0, 1, 0, 0, 0, 0, 0});
  m.b().output(m.classifier(padded, 4 * 13 * 12, 3, "Softmax"));
  expect_import_error(m.b(), "pad_add", {"zero-padded by a Pad"});
}

// ---- DORY's TCN_T and dscnn_test against their golden files --------------------------------

// DORY golden values in file order (HWC), the header line skipped whatever
// its form (dscnn_test's lacks the '#' and repeats one layer's name).
std::vector<int64_t> golden_values(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<int64_t> v;
  while (std::getline(in, line)) {
    const std::size_t end = line.find_first_of(",\\");
    const std::string num = line.substr(0, end);
    if (num.empty()) continue;
    v.push_back(static_cast<int64_t>(std::stod(num)));
  }
  return v;
}

// Golden files without the leading '#' (dscnn_test) hold their values in CHW
// order; the others in HWC (the value at HWC index `i` is looked up here).
std::size_t golden_index(std::size_t i, const ir::Shape& s, bool chw) {
  if (!chw) return i;
  const std::size_t c = i % s.c, x = i / s.c % s.w, y = i / s.c / s.w;
  return (c * s.h + y) * s.w + x;
}

void check_dory_net(const fs::path& model, const fs::path& dir, std::size_t layers, bool chw) {
  const ir::Graph g = frontend::import_onnx(model).graph;
  ASSERT_EQ(g.ops.size(), layers);
  const ir::Tensor& in_t = g.tensor(g.input);
  std::vector<int32_t> in_values;
  for (int64_t v : golden_values(dir / "input.txt")) in_values.push_back(static_cast<int32_t>(v));
  const ir::TensorData input = ir::TensorData::from_values(in_t.shape, in_t.dtype, in_values);
  const auto outputs = ir::run_reference(g, input);
  for (std::size_t i = 0; i < layers; ++i) {
    const std::vector<int64_t> golden =
        golden_values(dir / ("out_layer" + std::to_string(i) + ".txt"));
    ASSERT_EQ(static_cast<long long>(golden.size()), outputs[i].elements()) << g.ops[i].name;
    long long mismatches = 0;
    for (std::size_t e = 0; e < golden.size(); ++e) {
      mismatches += outputs[i].at(e) != golden[golden_index(e, outputs[i].shape, chw)];
    }
    EXPECT_EQ(mismatches, 0) << model << " layer " << i << " " << g.ops[i].name;
  }
  // 1500 B: the dilated convs split into column tiles with their halos.
  for (uint32_t budget : {backend::load_default_target().l1_budget_bytes, 16000u, 1500u}) {
    const std::vector<uint8_t> plan = compile(g, budget);
    for (auto [mode, cores] : {std::pair{ExecMode::emulate, 1}, std::pair{ExecMode::emulate, 8},
                               std::pair{ExecMode::fast, 8}}) {
      ExecOptions o;
      o.mode = mode, o.cores = cores, o.keep_layer_outputs = true;
      SCOPED_TRACE(fmt::format("{} budget {} {}", model.string(), budget, describe(o)));
      runtime::Executor ex = make_executor(plan, o);
      const runtime::RunResult& r = ex.run(as_bytes(input));
      ASSERT_EQ(r.layers.size(), outputs.size());
      for (std::size_t i = 0; i < outputs.size(); ++i) {
        EXPECT_TRUE(same_layer(r.layers[i], outputs[i]));
      }
    }
  }
}

fs::path dory_dir(const std::string& folder, const std::string& onnx) {
  return find_data(fs::path("models") / "dory-suite" / folder / onnx).parent_path();
}

// TCN_T's second residual Add is followed by a rescale (x 54 / 64) of a
// non-exact division, the residual part of issue 17 that is not lowered
// here: the network is cut after conv4 (value '143'), which keeps its two
// causal convs of dilation 2 and its first residual block.
TEST(NemoOpsDorySuite, TcnUpToItsSecondResidualMatchesGoldenInEveryMode) {
  const fs::path dir = dory_dir("TCN_T", "TCN.onnx");
  onnx::ModelProto m;
  {
    std::ifstream in(dir / "TCN.onnx", std::ios::binary);
    ASSERT_TRUE(m.ParseFromIstream(&in));
  }
  auto* nodes = m.mutable_graph()->mutable_node();
  int keep = 0;
  while (keep < nodes->size() && nodes->Get(keep).output(0) != "143") ++keep;
  ASSERT_LT(keep, nodes->size());
  nodes->DeleteSubrange(keep + 1, nodes->size() - keep - 1);
  m.mutable_graph()->clear_output();
  m.mutable_graph()->add_output()->set_name("143");
  const fs::path cut = temp_model("tcn_cut");
  {
    std::ofstream out(cut, std::ios::binary);
    ASSERT_TRUE(m.SerializeToOstream(&out));
  }
  check_dory_net(cut, dir, 7, false);
  fs::remove(cut);
}

TEST(NemoOpsDorySuite, DscnnMatchesGoldenLayerByLayerInEveryMode) {
  const fs::path dir = dory_dir("dscnn_test", "model_int.onnx");
  check_dory_net(dir / "model_int.onnx", dir, 11, true);
}

}  // namespace
}  // namespace wren::exec_test
