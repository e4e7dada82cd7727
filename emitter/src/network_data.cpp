// network_data.c and net_config.h: the plan's schedule as C tables, one
// commented block per plan node.
#include "network_data.h"

#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <variant>

#include "c_text.h"
#include "wren/base/error.h"

namespace wren::emitter {
namespace {

using kernels::KernelId;
using runtime::KernelCall;
using runtime::Operand;
using runtime::OperandRef;
using runtime::Space;

constexpr std::array kSupported{
    KernelId::conv2d_im2col_ho,
    KernelId::conv2d_im2col_co,
    KernelId::conv2d_pointwise_howo,
    KernelId::conv2d_depthwise_co,
    KernelId::maxpool_ho,
    KernelId::avgpool_ho,
    KernelId::add_howo,
    KernelId::linear_co,
    KernelId::conv2d_maxpool_co,
    KernelId::conv1d_im2col_wo,
};

std::string conv_text(const kernels::Conv2dParams& p) {
  return fmt::format(
      "{{{}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}}}", p.in_h,
      p.in_w, p.in_c, p.out_h, p.out_w, p.out_c, p.k_h, p.k_w, p.stride_h, p.stride_w, p.pad_top,
      p.pad_left, p.pad_bottom, p.pad_right, p.groups, c_dtype(p.in_type), c_dtype(p.out_type),
      p.dilation_h, p.dilation_w);
}

std::string pool_text(const kernels::Pool2dParams& p) {
  return fmt::format("{{{}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}}}", p.in_h,
                     p.in_w, p.c, p.out_h, p.out_w, p.k_h, p.k_w, p.stride_h, p.stride_w, p.pad_top,
                     p.pad_left, p.pad_bottom, p.pad_right, c_dtype(p.in_type),
                     c_dtype(p.out_type));
}

std::string add_rq_text(const kernels::AddRequant& r) {
  return fmt::format("{{{}, INT64_C({}), INT64_C({}), {}}}", r.enabled ? 1 : 0, r.mul, r.add,
                     r.shift);
}

// The params union's initializer, with a legend comment of the fields.
std::string params_text(const kernels::KernelParams& params) {
  if (const auto* c = std::get_if<kernels::Conv2dParams>(&params))
    return ".p = {.conv = " + conv_text(*c) + "}";
  if (const auto* p = std::get_if<kernels::Pool2dParams>(&params))
    return ".p = {.pool = " + pool_text(*p) + "}";
  if (const auto* a = std::get_if<kernels::AddParams>(&params)) {
    return fmt::format(".p = {{.add = {{{}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}}}}}",
                       a->pixels, a->c, c_dtype(a->in1_type), c_dtype(a->in2_type),
                       c_dtype(a->out_type), add_rq_text(a->in1), add_rq_text(a->in2),
                       add_rq_text(a->out), a->lo, a->hi, a->sum_shift, a->out_copies);
  }
  if (const auto* l = std::get_if<kernels::LinearParams>(&params)) {
    return fmt::format(".p = {{.linear = {{{}, {}, {}, {}}}}}", l->in_features, l->out_features,
                       c_dtype(l->in_type), c_dtype(l->out_type));
  }
  const auto& f = std::get<kernels::Conv2dMaxpoolParams>(params);
  return fmt::format(".p = {{.conv_pool = {{{}, {}, {}}}}}", conv_text(f.conv), pool_text(f.pool),
                     f.copies);
}

const char* params_legend(const kernels::KernelParams& params) {
  if (std::holds_alternative<kernels::Conv2dParams>(params))
    return "conv {in h, w, c, out h, w, c, kernel h, w, stride h, w, pad top, left, bottom, "
           "right, groups, in type, out type, dilation h, w}";
  if (std::holds_alternative<kernels::Pool2dParams>(params))
    return "pool {in h, w, c, out h, w, kernel h, w, stride h, w, pad top, left, bottom, right, "
           "in type, out type}";
  if (std::holds_alternative<kernels::AddParams>(params))
    return "add {pixels, c, in1, in2, out types, in1 rq, in2 rq, out rq {enabled, mul, add, "
           "shift}, lo, hi, sum shift, out copies}";
  if (std::holds_alternative<kernels::LinearParams>(params))
    return "linear {in features, out features, in type, out type}";
  return "conv_pool {conv {...}, pool {...}, copies}";
}

std::string offset_text(const KernelCall& call, Operand o) {
  const OperandRef& r = call.operand(o);
  return r.present() ? fmt::format("{}", r.offset) : "WREN_NONE";
}

std::string transfer_text(const runtime::DmaTransfer& t, std::string_view what) {
  return fmt::format("  {{{}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}}}, /* {} */\n",
                     c_level(t.src_level), c_level(t.dst_level), t.src_offset, t.dst_offset,
                     t.inner_bytes, t.count_1, t.src_stride_1, t.dst_stride_1, t.count_2,
                     t.src_stride_2, t.dst_stride_2, what);
}

[[noreturn]] void unsupported(const runtime::BoundNode& node, std::string_view what) {
  fail(ErrorCode::invalid_model, "node '{}': not yet supported by emit: {}", node.name, what);
}

// Every operand of a tile call must be in L1 and known to the C engine.
void check_call(const runtime::BoundNode& node, const KernelCall& call) {
  if (!kernel_supported(call.id)) unsupported(node, kernels::kernel_name(call.id));
  for (int i = 0; i < runtime::kNumOperands; ++i) {
    const auto o = static_cast<Operand>(i);
    const OperandRef& r = call.operand(o);
    if (r.present() && r.space != Space::l1) {
      unsupported(node, fmt::format("operand {} outside L1", runtime::operand_name(o)));
    }
  }
}

void append_tile(std::string& out, const runtime::BoundNode& node, std::size_t ti,
                 const KernelCall& call, uint32_t transfer_base) {
  const runtime::BoundTile& tile = node.tiles[ti];
  out += fmt::format("  /* \"{}\" tile {}: {} MACs */\n", c_comment(node.name), ti, tile.macs);
  out += fmt::format("  {{{},\n", params_text(*call.params));
  out += fmt::format(
      "   .in = {}, .in2 = {}, .weights = {}, .bias = {}, .acc_in = {}, .out = {},\n"
      "   .rq_mul = {}, .rq_add = {}, .scratch = {}, .scratch_per_core = {},\n",
      offset_text(call, Operand::in), offset_text(call, Operand::in2),
      offset_text(call, Operand::weights), offset_text(call, Operand::bias),
      offset_text(call, Operand::acc_in), offset_text(call, Operand::out),
      offset_text(call, Operand::rq_mul), offset_text(call, Operand::rq_add),
      offset_text(call, Operand::scratch), call.scratch_per_core);
  out += fmt::format(
      "   .dma_in_begin = {}, .dma_in_count = {}, .dma_out_begin = {}, .dma_out_count = {},\n"
      "   .dma_in_early = {}, .wait_previous_out = {}}},\n",
      transfer_base + tile.dma_in_begin, tile.dma_in_count, transfer_base + tile.dma_out_begin,
      tile.dma_out_count, tile.dma_in_early ? 1 : 0, tile.wait_previous_out ? 1 : 0);
}

// Which tile transfer is which, for the comments.
std::vector<std::string> transfer_roles(const runtime::BoundNode& node) {
  std::vector<std::string> roles(node.tile_transfers.size());
  for (std::size_t ti = 0; ti < node.tiles.size(); ++ti) {
    const runtime::BoundTile& t = node.tiles[ti];
    for (uint32_t i = 0; i < t.dma_in_count; ++i)
      roles.at(t.dma_in_begin + i) = fmt::format("tile {} dma-in", ti);
    for (uint32_t i = 0; i < t.dma_out_count; ++i)
      roles.at(t.dma_out_begin + i) = fmt::format("tile {} dma-out", ti);
  }
  return roles;
}

// The node's row bands as wren_band_t rows, their loads and stores appended
// to the node's transfer rows (docs/l3-activations.md).
void append_bands(std::string& band_rows, std::string& transfers, const runtime::BoundNode& node,
                  uint32_t tile_base, uint32_t& transfer_count, uint32_t& band_count) {
  for (std::size_t bi = 0; bi < node.bands.size(); ++bi) {
    const runtime::BoundBand& b = node.bands[bi];
    const uint32_t load_begin = transfer_count;
    for (std::size_t i = 0; i < b.load.size(); ++i)
      transfers += transfer_text(b.load[i], fmt::format("band {} L3 -> L2 load {}", bi, i));
    const uint32_t store_begin = load_begin + static_cast<uint32_t>(b.load.size());
    for (std::size_t i = 0; i < b.store.size(); ++i)
      transfers += transfer_text(b.store[i], fmt::format("band {} L2 -> L3 store {}", bi, i));
    transfer_count = store_begin + static_cast<uint32_t>(b.store.size());
    band_rows += fmt::format("  {{{}, {}, {}, {}, {}, {}}}, /* \"{}\" band {} */\n",
                             tile_base + b.first_tile, b.tiles, load_begin, b.load.size(),
                             store_begin, b.store.size(), c_comment(node.name), bi);
    ++band_count;
  }
}

// GVSoC's HyperRAM driver serves cluster reads only (shim/gvsoc/hyper_gvsoc.c).
std::string gvsoc_refusal(const std::string& node) {
  if (node.empty()) return "";
  return "#ifdef WREN_GVSOC\n#error " +
         c_string(fmt::format("node '{}': activations in L3 (row bands) need L2 -> L3 writes "
                              "from the cluster, which the GVSoC HyperRAM driver does not serve",
                              node)) +
         "\n#endif\n\n";
}

uint64_t transfer_src_end(const runtime::DmaTransfer& t) {
  return t.src_offset + uint64_t{t.count_2 - 1} * t.src_stride_2 +
         uint64_t{t.count_1 - 1} * t.src_stride_1 + t.inner_bytes;
}

}  // namespace

bool kernel_supported(kernels::KernelId id) {
  return std::find(kSupported.begin(), kSupported.end(), id) != kSupported.end();
}

uint32_t l3_image_bytes(const runtime::BoundPlan& plan) {
  uint64_t end = 0;
  for (const runtime::BoundNode& node : plan.nodes) {
    const runtime::BoundSegment& s = node.segment;
    if (s.present && s.level == runtime::MemLevel::l3)
      end = std::max<uint64_t>(end, uint64_t{s.level_offset} + s.bytes);
    for (const runtime::DmaTransfer& t : node.l3_prefetch) end = std::max(end, transfer_src_end(t));
  }
  for (const runtime::BoundTensor& t : plan.tensors) {
    if (t.level == runtime::MemLevel::l3)
      end = std::max<uint64_t>(end, uint64_t{t.offset} + t.bytes);
  }
  return static_cast<uint32_t>(end);
}

NetworkSources network_sources(const runtime::BoundPlan& plan, const runtime::KernelTable& table,
                               const EmitOptions& options) {
  std::string layers, tiles, transfers, row_bases, segments, outputs, band_rows;
  std::string first_band_node;
  uint32_t tile_count = 0, transfer_count = 0, segment_count = 0, band_count = 0;
  for (std::size_t ni = 0; ni < plan.nodes.size(); ++ni) {
    const runtime::BoundNode& node = plan.nodes[ni];
    const std::span<const KernelCall> calls = table.node(ni);
    if (node.tiles.empty()) unsupported(node, "a node without tiles");
    for (const KernelCall& call : calls) check_call(node, call);
    const KernelCall& first = calls.front();
    const runtime::BoundTensor& out = plan.tensors.at(static_cast<std::size_t>(node.output));
    const std::string kernel = c_kernel(node.kernel);

    const uint32_t prefetch_begin = transfer_count;
    row_bases += fmt::format("  {{{}, {}}}, /* layer {} */\n", tile_count, transfer_count, ni);
    transfers += fmt::format("#if WREN_KEEP_ROWS({})\n  /* layer {} \"{}\" */\n", ni, ni,
                             c_comment(node.name));
    for (std::size_t i = 0; i < node.l3_prefetch.size(); ++i)
      transfers += transfer_text(node.l3_prefetch[i], fmt::format("L3 -> L2 weight staging {}", i));
    transfer_count += static_cast<uint32_t>(node.l3_prefetch.size());
    const uint32_t tile_transfer_base = transfer_count;
    const std::vector<std::string> roles = transfer_roles(node);
    for (std::size_t i = 0; i < node.tile_transfers.size(); ++i)
      transfers += transfer_text(node.tile_transfers[i], roles[i]);
    transfer_count += static_cast<uint32_t>(node.tile_transfers.size());
    const uint32_t band_begin = band_count;
    append_bands(band_rows, transfers, node, tile_count, transfer_count, band_count);
    transfers += "#endif\n";
    if (!node.bands.empty() && first_band_node.empty()) first_band_node = node.name;

    tiles += fmt::format(
        "#if WREN_KEEP_ROWS({})\n  /* ---- layer {}: plan node \"{}\", {}, {} tiles; {} */\n", ni,
        ni, c_comment(node.name), kernels::kernel_name(node.kernel), node.tiles.size(),
        params_legend(*first.params));
    for (std::size_t ti = 0; ti < node.tiles.size(); ++ti)
      append_tile(tiles, node, ti, calls[ti], tile_transfer_base);
    tiles += "#endif\n";

    // The requant scalars are the node's (every tile call carries the same).
    int32_t shift = 0, lo = 0, hi = 255, per_channel = 1, minus_one = 0;
    for (const KernelCall& call : calls) {
      if (!call.operand(Operand::rq_mul).present()) continue;
      shift = call.rq_shift, lo = call.rq_lo, hi = call.rq_hi, per_channel = call.rq_per_channel;
      minus_one = call.rq_minus_one ? 1 : 0;
    }
    layers += fmt::format(
        "  /* layer {}: plan node \"{}\" ({} -> {}x{}x{} {}), {} MACs */\n"
        "  {{{}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}}},\n",
        ni, c_comment(node.name), kernels::kernel_name(node.kernel), out.h, out.w, out.c,
        kernels::dtype_name(out.dtype), node.macs, c_string(node.name), kernel, shift, lo, hi,
        per_channel, minus_one, tile_count, node.tiles.size(), prefetch_begin,
        node.l3_prefetch.size(), out.offset, static_cast<uint64_t>(out.h) * out.w * out.c,
        c_dtype(out.dtype), c_level(out.level), band_begin, node.bands.size());
    tile_count += static_cast<uint32_t>(node.tiles.size());

    const runtime::BoundSegment& s = node.segment;
    if (s.present) {
      segments += fmt::format(
          "  {{{}, {}, {}, {}}}, /* layer {} \"{}\": weights and params in {} */\n", s.blob_offset,
          s.bytes, c_level(s.level), s.level_offset, ni, c_comment(node.name),
          s.level == runtime::MemLevel::l3 ? "L3, staged to L2" : "L2");
      ++segment_count;
    }
  }
  uint64_t output_elements = 0;
  for (int id : plan.outputs) {
    const runtime::BoundTensor& t = plan.tensors.at(static_cast<std::size_t>(id));
    const uint64_t n = static_cast<uint64_t>(t.h) * t.w * t.c;
    outputs += fmt::format("  {{{}, {}, {}, {}}}, /* \"{}\" {}x{}x{} */\n", t.offset, n,
                           c_dtype(t.dtype), c_level(t.level), c_comment(t.name), t.h, t.w, t.c);
    output_elements += n;
  }
  if (segment_count == 0) segments = "  {0, 0, WREN_L2, 0}, /* none */\n";

  const runtime::BoundTensor& input = plan.tensors.at(static_cast<std::size_t>(plan.input));
  NetworkSources s;
  s.output_elements = output_elements;
  s.config_h = fmt::format(
      "/* Generated by wren emit from {}: the sizes of model \"{}\" ({}). */\n"
      "#ifndef WREN_NET_CONFIG_H\n#define WREN_NET_CONFIG_H\n\n"
      "#define WREN_CORES {}              /* the plan's target cores */\n"
      "#define WREN_L1_BYTES {}u       /* the L1 tile budget: every tile buffer lies below */\n"
      "#define WREN_L2_BYTES {}u      /* L2 data area (L2 minus its reserved part) */\n"
      "#define WREN_L3_BYTES {}u      /* the L3 image (weights staged to L2) */\n"
      "#define WREN_NUM_LAYERS {}\n"
      "#define WREN_NUM_OUTPUTS {}\n"
      "#define WREN_OUTPUT_ELEMENTS {}\n"
      "#define WREN_NUM_BANDS {}           /* row bands of layers with L3 activations */\n"
      "#define WREN_INPUT_IN_L3 {}         /* 1: the input tensor lives in the L3 image */\n"
      "#define WREN_INPUT_OFFSET {}u     /* input tensor \"{}\" {}x{}x{} {} in {} */\n"
      "#define WREN_INPUT_BYTES {}u\n"
      "#define WREN_INPUT_EMBEDDED {}     /* 0: input.c holds zeros */\n\n#endif\n",
      c_comment(options.plan_label), c_comment(plan.model_name), c_comment(plan.dialect),
      plan.target_cores, plan.l1_budget_bytes, plan.l2_data_bytes, l3_image_bytes(plan),
      plan.nodes.size(), plan.outputs.size(), output_elements, band_count,
      input.level == runtime::MemLevel::l3 ? 1 : 0, input.offset, c_comment(input.name), input.h,
      input.w, input.c, kernels::dtype_name(input.dtype),
      input.level == runtime::MemLevel::l3 ? "L3" : "L2", input.bytes,
      options.input.empty() ? 0 : 1);
  s.data_c = fmt::format(
      "/* Generated by wren emit from {}: the plan of model \"{}\" as tables that\n"
      " * network.c runs. Offsets are bytes in the L1 tile area, the L2 data area\n"
      " * or the L3 image; transfers are {{src level, dst level, src, dst, inner\n"
      " * bytes, count_1, src stride_1, dst stride_1, count_2, src stride_2, dst\n"
      " * stride_2}}. Layers are {{name, kernel, requant shift, lo, hi, per channel,\n"
      " * first tile, tiles, first staging transfer, staging transfers, output\n"
      " * offset in its level, output elements, output type, output level, first\n"
      " * band, bands}}. A per-layer build (WREN_LAYER_ONLY) keeps only its layer's\n"
      " * tile and transfer rows. */\n"
      "#include \"wren_net.h\"\n\n{}"
      "const wren_layer_t wren_layers[WREN_NUM_LAYERS] = {{\n{}}};\n\n"
      "/* {{first tile, first transfer}} of each layer */\n"
      "const wren_row_base_t wren_row_bases[WREN_NUM_LAYERS] = {{\n{}}};\n\n"
      "const wren_tile_t wren_tiles[] = {{\n{}}};\n\n"
      "/* Row bands {{first tile, tiles, first load, loads, first store, stores}}:\n"
      " * the loads stage the band's input rows L3 -> L2, the stores write its\n"
      " * output rows L2 -> L3 after its tiles. */\n"
      "const wren_band_t wren_bands[] = {{\n{}}};\n\n"
      "const wren_transfer_t wren_transfers[] = {{\n{}#ifdef WREN_LAYER_ONLY\n"
      "  {{0}}, /* never read: keeps the array non-empty */\n#endif\n}};\n\n"
      "/* {{blob offset, bytes, level, offset in that level}} */\n"
      "const wren_segment_t wren_segments[{}] = {{\n{}}};\n"
      "const uint32_t wren_num_segments = {};\n\n"
      "/* The network's outputs {{offset, elements, type, level}}, printed in this order. */\n"
      "const wren_tensor_ref_t wren_outputs[WREN_NUM_OUTPUTS] = {{\n{}}};\n",
      c_comment(options.plan_label), c_comment(plan.model_name), gvsoc_refusal(first_band_node),
      layers, row_bases, tiles, band_count == 0 ? "  {0}, /* none */\n" : band_rows,
      transfer_count == 0 ? "  {0}\n" : transfers, std::max<uint32_t>(segment_count, 1), segments,
      segment_count, outputs);
  return s;
}

}  // namespace wren::emitter
