// wren.verify and wren.read_golden: a model on the untiled reference
// executor compared layer by layer with DORY's golden files, as `wren
// verify` compares them, returned as data instead of a table.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "bindings.h"
#include "wren/base/error.h"
#include "wren/evaluation/golden.h"
#include "wren/evaluation/layer_checks.h"
#include "wren/formats/dory_golden.h"
#include "wren/frontend/import.h"
#include "wren/ir/reference_executor.h"

namespace wren::python {
namespace {

namespace py = pybind11;
namespace fs = std::filesystem;

std::vector<evaluation::LayerCheck> check_layers(const fs::path& model, const fs::path& input,
                                                 const fs::path& golden_dir,
                                                 const std::optional<std::string>& dialect) {
  frontend::ImportOptions options;
  if (dialect) {
    options.dialect = ir::dialect_from_name(*dialect);
    if (!options.dialect) {
      fail(ErrorCode::usage, "dialect '{}': expected nemo, quantlab or float", *dialect);
    }
  }
  const formats::GoldenTensor input_file = formats::read_dory_golden(input);
  options.input_type = evaluation::golden_input_type(input_file);
  const ir::Graph g = frontend::import_onnx(model, options).graph;
  const ir::TensorData in = evaluation::input_from_golden(input_file, g.tensor(g.input));
  return evaluation::check_layers(g, in, ir::run_reference(g, in), golden_dir, input);
}

py::dict layer_dict(const evaluation::LayerCheck& l) {
  const evaluation::LayerComparison& c = l.comparison;
  py::dict d;
  d["layer"] = l.layer;
  d["stage"] = l.stage;
  d["name"] = l.name;
  d["op"] = l.op;
  d["shape"] = py::make_tuple(l.actual.shape.h, l.actual.shape.w, l.actual.shape.c);
  d["elements"] = c.elements;
  d["mismatches"] = c.mismatches;
  if (c.ok()) {
    d["first_mismatch"] = py::none();
  } else {
    py::dict first;
    first["index"] = c.first_mismatch;
    first["hwc"] = py::make_tuple(c.first_h, c.first_w, c.first_c);
    first["expected"] = c.expected;
    first["actual"] = c.actual;
    d["first_mismatch"] = first;
  }
  return d;
}

py::list verify(const fs::path& model, const fs::path& input, const fs::path& golden_dir,
                const std::optional<std::string>& dialect, bool strict) {
  std::vector<evaluation::LayerCheck> checks;
  {
    const py::gil_scoped_release release;
    checks = check_layers(model, input, golden_dir, dialect);
    std::set<std::size_t> differing;  // layers, a stage counting for its layer
    for (const evaluation::LayerCheck& l : checks)
      if (!l.comparison.ok()) differing.insert(l.layer);
    const std::size_t layers = checks.empty() ? 0 : checks.back().layer + 1;
    if (strict && !differing.empty()) {
      fail(ErrorCode::mismatch, "{}: {} of {} layers differ from {}", model.string(),
           differing.size(), layers, golden_dir.string());
    }
  }
  py::list rows;
  for (const evaluation::LayerCheck& l : checks) rows.append(layer_dict(l));
  return rows;
}

bool all_int32(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) {
    return std::trunc(v) == v && v >= std::numeric_limits<int32_t>::min() &&
           v <= std::numeric_limits<int32_t>::max();
  });
}

template <typename T>
py::array array_of(const std::vector<py::ssize_t>& shape, const std::vector<double>& values) {
  py::array_t<T> a(shape);
  T* out = a.mutable_data();
  for (std::size_t i = 0; i < values.size(); ++i) out[i] = static_cast<T>(values[i]);
  return a;
}

py::array read_golden(const fs::path& path) {
  formats::GoldenTensor g;
  {
    const py::gil_scoped_release release;
    g = formats::read_dory_golden(path);
  }
  std::vector<py::ssize_t> shape(g.shape.begin(), g.shape.end());
  if (shape.empty()) shape.push_back(static_cast<py::ssize_t>(g.values.size()));
  return all_int32(g.values) ? array_of<int32_t>(shape, g.values)
                             : array_of<double>(shape, g.values);
}

}  // namespace

void register_verify(py::module_& m) {
  m.def("verify", &verify, py::arg("model_path"), py::arg("input_path"), py::arg("golden_dir"),
        py::kw_only(), py::arg("dialect") = py::none(), py::arg("strict") = false);
  m.def("read_golden", &read_golden, py::arg("path"));
}

}  // namespace wren::python
