// The one description of the perception parameters (perception/parameters.h)
// drives the manifest reader, the plan writer and the plan reader. Walked
// field by field here: every field keeps a changed value through the plan
// and through a manifest, has its default inside its range, and an
// out-of-range value is refused naming the manifest key or the plan's node
// and field. A field added to the description is covered without editing
// this file.
#include "wren/perception/parameters.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "postproc_support.h"
#include "wren/formats/manifest.h"
#include "wren/runtime/post_process.h"

namespace wren::postproc_test {
namespace {

namespace p = perception;
namespace pp = perception::parameters;

// One leaf field of the description and how to reach it.
struct LeafInfo {
  std::string path;     // "control.staircase.react_mm"
  std::string section;  // manifest section
  std::string kind;     // post node
};

// Calls f(info, field, in_struct, in_table) for every leaf field; in_struct
// maps PerceptionParams to the field's enclosing struct, in_table a PostNodeT
// to the enclosing plan table (through groups).
template <typename Fields, typename S, typename T, typename F>
void visit(const LeafInfo& at, const Fields& fields, S in_struct, T in_table, F& f) {
  pp::for_each_field(fields, [&](const auto& field) {
    LeafInfo info = at;
    info.path += std::string(field.name);
    if constexpr (pp::is_group_v<decltype(field)>) {
      const auto s = [ in_struct, &field ](auto& params) -> auto& {
        return field.get(in_struct(params));
      };
      const auto t = [ in_table, &field ](auto& post) -> auto& {
        return *field.get(in_table(post));
      };
      info.path += ".";
      visit(info, field.fields, s, t, f);
    } else {
      f(info, field, in_struct, in_table);
    }
  });
}

template <typename F>
void for_each_leaf(F f) {
  pp::for_each_node([&](const auto& node) {
    const auto s = [&node](auto& params) -> auto& {
      return node.get(params);
    };
    const auto t = [&node](auto& post) -> auto& {
      return *node.plan_get(post);
    };
    const LeafInfo at{std::string(node.kind) + ".", std::string(node.section),
                      std::string(node.kind)};
    visit(at, node.fields, s, t, f);
  });
}

// Arrays follow the fields they derive from, as the manifest reader does.
void derive_arrays(p::PerceptionParams& params) {
  pp::for_each_node([&](const auto& node) {
    pp::for_each_field(node.fields, [&](const auto& field) {
      if constexpr (pp::is_array_v<decltype(field)>) {
        field.get(node.get(params)) = field.derive(node.get(params));
      }
    });
  });
}

bool valid(const p::PerceptionParams& params) {
  try {
    p::validate_perception(params);
    return true;
  } catch (const Error&) {
    return false;
  }
}

// The defaults with this field changed to a value validate_perception
// accepts (nullopt for derived arrays).
template <typename Field, typename S>
std::optional<p::PerceptionParams> changed(const Field& field, S in_struct) {
  if constexpr (pp::is_array_v<Field>) {
    return std::nullopt;
  } else {
    p::PerceptionParams params;
    auto& v = field.get(in_struct(params));
    using V = std::remove_cvref_t<decltype(v)>;
    const V d = v;
    std::vector<V> candidates;
    if constexpr (pp::is_cells_v<Field>) {
      V t = d;
      t.agreement[0] = static_cast<uint8_t>(1 - t.agreement[0]);
      candidates.push_back(t);
    } else if constexpr (pp::is_choice_v<Field>) {
      const auto i = static_cast<std::size_t>(d);
      candidates.push_back(field.values[(i + 1) % field.values.size()]);
    } else if constexpr (std::is_same_v<V, bool>) {
      candidates.push_back(!d);
    } else if constexpr (std::is_integral_v<V>) {
      candidates = {static_cast<V>(d + 1), static_cast<V>(d - 1), static_cast<V>(d + 2)};
    } else {
      candidates = {d + 0.0625f, d - 0.0625f};
    }
    for (const V& c : candidates) {
      if constexpr (!pp::is_cells_v<Field> && !pp::is_choice_v<Field> && !std::is_same_v<V, bool>) {
        if (!field.range.contains(static_cast<double>(c))) continue;
      }
      v = c;
      derive_arrays(params);
      if (valid(params)) return params;
    }
    ADD_FAILURE() << field.name << ": no changed value passes validate_perception";
    return std::nullopt;
  }
}

// The manifest text of one value.
template <typename V>
std::string toml_value(const V& v) {
  if constexpr (std::is_same_v<V, bool>) {
    return v ? "true" : "false";
  } else {
    return fmt::format("{}", v);
  }
}

constexpr const char* kManifestHead = "[model]\nfile = \"models/x.onnx\"\ndialect = \"float\"\n";

formats::ModelManifest manifest_with(const std::string& section, const std::string& key,
                                     const std::string& value) {
  return formats::parse_manifest(
      fmt::format("{}[{}]\n{} = {}\n", kManifestHead, section, key, value), "/tmp/param.toml");
}

p::PerceptionParams through_plan(const p::PerceptionParams& params) {
  const auto bytes = pack_plan(*plan_with_post_nodes(params));
  return runtime::read_post_nodes(*load_plan_bytes(bytes, "param.wplan").plan(), "param.wplan");
}

TEST(Parameters, EveryDefaultLiesInsideItsRange) {
  const p::PerceptionParams defaults;
  int leaves = 0;
  for_each_leaf([&](const LeafInfo& info, const auto& field, auto in_struct, auto) {
    SCOPED_TRACE(info.path);
    ++leaves;
    using Field = std::remove_cvref_t<decltype(field)>;
    p::PerceptionParams params = defaults;
    const auto& v = field.get(in_struct(params));
    if constexpr (pp::is_choice_v<Field>) {
      EXPECT_NE(std::find(field.values.begin(), field.values.end(), v), field.values.end());
      for (std::size_t i = 0; i < field.values.size(); ++i) {
        EXPECT_EQ(static_cast<std::size_t>(field.values[i]), i);  // the schema's numbering
        EXPECT_EQ(field.parse(field.value_name(field.values[i])), field.values[i]);
      }
    } else if constexpr (!pp::is_array_v<Field> && !pp::is_cells_v<Field>) {
      EXPECT_TRUE(field.range.contains(static_cast<double>(v))) << v << " " << field.range.text();
      EXPECT_FALSE(field.key.empty());
    }
    EXPECT_FALSE(field.doc.empty());
  });
  EXPECT_GE(leaves, 33);
  EXPECT_TRUE(valid(defaults));
  EXPECT_TRUE(pp::differing_fields(defaults, p::PerceptionParams{}).empty());
}

TEST(Parameters, ManifestKeysAreUniqueWithinTheirSection) {
  std::vector<std::string> keys;
  for_each_leaf([&](const LeafInfo& info, const auto& field, auto, auto) {
    if constexpr (!pp::is_array_v<decltype(field)>) {
      keys.push_back(info.section + "." + std::string(field.key));
    }
  });
  std::vector<std::string> sorted = keys;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());
}

// Each field changed alone: it is the field (with what derives from it)
// that differs, and the plan and the manifest both keep it.
TEST(Parameters, EveryFieldSurvivesThePlanAndTheManifest) {
  for_each_leaf([&](const LeafInfo& info, const auto& field, auto in_struct, auto) {
    SCOPED_TRACE(info.path);
    using Field = std::remove_cvref_t<decltype(field)>;
    const std::optional<p::PerceptionParams> params = changed(field, in_struct);
    if (!params) return;
    const std::vector<std::string> differs = pp::differing_fields(*params, p::PerceptionParams{});
    ASSERT_FALSE(differs.empty());
    EXPECT_EQ(differs.front(), info.path);

    EXPECT_EQ(pp::differing_fields(through_plan(*params), *params), std::vector<std::string>{});

    if constexpr (!pp::is_cells_v<Field> && !pp::is_array_v<Field>) {  // cells: round_trip_test
      p::PerceptionParams copy = *params;
      const auto& v = field.get(in_struct(copy));
      std::string text;
      if constexpr (pp::is_choice_v<Field>) {
        text = fmt::format("\"{}\"", field.value_name(v));
      } else {
        text = toml_value(v);
      }
      const formats::ModelManifest m = manifest_with(info.section, std::string(field.key), text);
      EXPECT_EQ(pp::differing_fields(m.perception, *params), std::vector<std::string>{}) << text;
    }
  });
}

// The value just outside a range's lower bound (every bounded field has one).
std::optional<double> outside(const pp::Range& r) {
  if (r.lo > -pp::kUnbounded) return r.lo_open ? r.lo : r.lo - 1.0;
  if (r.hi < pp::kUnbounded) return r.hi_open ? r.hi : r.hi + 1.0;
  return std::nullopt;
}

TEST(Parameters, AnOutOfRangeValueIsRefusedNamingTheKeyOrTheNodeAndField) {
  int checked = 0;
  for_each_leaf([&](const LeafInfo& info, const auto& field, auto in_struct, auto in_table) {
    using Field = std::remove_cvref_t<decltype(field)>;
    if constexpr (!pp::is_choice_v<Field> && !pp::is_array_v<Field> && !pp::is_cells_v<Field>) {
      p::PerceptionParams params;
      using V = std::remove_cvref_t<decltype(field.get(in_struct(params)))>;
      if constexpr (!std::is_same_v<V, bool>) {
        SCOPED_TRACE(info.path);
        const std::optional<double> bad = outside(field.range);
        ASSERT_TRUE(bad.has_value());
        ++checked;
        const V value = static_cast<V>(*bad);
        const std::string key = fmt::format("'{}.{}'", info.section, field.key);
        expect_error(
            [&] { manifest_with(info.section, std::string(field.key), toml_value(value)); },
            ErrorCode::invalid_config, {"/tmp/param.toml", key, field.range.text(), "got"});

        auto plan = plan_with_post_nodes(params);
        for (auto& node : plan->post_nodes) {
          if (node->kind == info.kind) field.get(in_table(*node)) = value;
        }
        const auto bytes = pack_plan(*plan);
        const LoadedPlan loaded = load_plan_bytes(bytes, "bad.wplan");
        expect_error(
            [&] { runtime::read_post_nodes(*loaded.plan(), "bad.wplan"); }, ErrorCode::invalid_plan,
            {"bad.wplan", fmt::format("post node '{}': {} must be", info.kind, field.name)});

        // The API names the node (the crop's window check speaks first).
        field.get(in_struct(params)) = value;
        expect_error([&] { p::validate_perception(params); }, ErrorCode::invalid_config,
                     {fmt::format("{}: ", info.kind)});
      }
    }
  });
  EXPECT_GE(checked, 25);
}

TEST(Parameters, RangesReadAsText) {
  EXPECT_EQ(pp::half_open(0, 1).text(), "in [0, 1)");
  EXPECT_EQ(pp::open_closed(0, 1000).text(), "in (0, 1000]");
  EXPECT_EQ(pp::positive().text(), "> 0");
  EXPECT_EQ(pp::at_least(1).text(), ">= 1");
  EXPECT_FALSE(pp::positive().contains(std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(pp::at_least(0).contains(std::nan("")));
}

}  // namespace
}  // namespace wren::postproc_test
