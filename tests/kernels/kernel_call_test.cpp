// The uniform kernel entries (kernel_call.h): every KernelId has one, it
// runs its own op, and through it a kernel gives the reference's bits.
#include "wren/kernels/kernel_call.h"

#include <gtest/gtest.h>

#include <random>
#include <set>
#include <vector>

namespace wren::kernels {
namespace {

TEST(KernelCall, EveryKernelIdHasADistinctEntry) {
  std::set<KernelFn> seen;
  for (const KernelInfo& info : kKernelTable) {
    const KernelFn fn = kernel_fn(info.id);
    EXPECT_NE(fn, nullptr) << info.name;
    EXPECT_TRUE(seen.insert(fn).second) << info.name << " shares its entry";
  }
  EXPECT_EQ(kernel_fn(KernelId::count), nullptr);
}

TEST(KernelCall, MacsOfEveryParamsType) {
  Conv2dParams c;
  c.in_h = c.in_w = 4, c.in_c = 6, c.out_h = c.out_w = 2, c.out_c = 8, c.k_h = c.k_w = 3;
  c.groups = 2;
  EXPECT_EQ(params_macs(c), 2LL * 2 * 8 * 3 * 3 * 3);
  Conv2dMaxpoolParams f;
  f.conv = c;
  EXPECT_EQ(params_macs(f), c.macs());
  EXPECT_EQ(params_macs(LinearParams{.in_features = 300, .out_features = 7}), 2100);
  EXPECT_EQ(params_macs(Pool2dParams{}), 0);
  EXPECT_EQ(params_macs(AddParams{}), 0);
}

// Each core's share through the entry == the reference, for a few ops.
template <class Run>
void on_cores(int cores, Run run) {
  for (int core = 0; core < cores; ++core) run(KernelCtx{core, cores, {}, {}});
}

TEST(KernelCall, EntriesGiveTheReferenceBits) {
  std::mt19937 rng(5);
  std::vector<uint8_t> in(6 * 6 * 8), in2(in.size());
  for (auto& v : in) v = static_cast<uint8_t>(rng());
  for (auto& v : in2) v = static_cast<uint8_t>(rng());

  Pool2dParams pool;
  pool.in_h = pool.in_w = 6, pool.c = 8, pool.out_h = pool.out_w = 3;
  std::vector<uint8_t> want(3 * 3 * 8), got(want.size());
  maxpool_ref(pool, in.data(), want.data());
  on_cores(3, [&](const KernelCtx& ctx) {
    kernel_fn(KernelId::maxpool_ho)(ctx, pool, KernelBuffers{.in = in.data(), .out = got.data()});
  });
  EXPECT_EQ(got, want);

  AddParams add;
  add.pixels = 36, add.c = 8, add.lo = 0, add.hi = 255;
  want.assign(in.size(), 0), got.assign(in.size(), 1);
  add_ref(add, in.data(), in2.data(), want.data());
  on_cores(4, [&](const KernelCtx& ctx) {
    kernel_fn(KernelId::add_howo)(
        ctx, add, KernelBuffers{.in = in.data(), .in2 = in2.data(), .out = got.data()});
  });
  EXPECT_EQ(got, want);

  LinearParams lin{.in_features = static_cast<int>(in.size()), .out_features = 5};
  std::vector<int8_t> w(in.size() * 5);
  for (auto& v : w) v = static_cast<int8_t>(rng());
  std::vector<int32_t> bias{1, -2, 3, -4, 5}, lw(5), lg(5, 7);
  linear_ref(lin, LinearData{in.data(), w.data(), bias.data(), {}, lw.data()});
  on_cores(2, [&](const KernelCtx& ctx) {
    kernel_fn(KernelId::linear_co)(
        ctx, lin,
        KernelBuffers{.in = in.data(), .weights = w.data(), .bias = bias.data(), .out = lg.data()});
  });
  EXPECT_EQ(lg, lw);

  Conv2dParams conv;
  conv.in_h = conv.in_w = 6, conv.in_c = 8, conv.out_h = conv.out_w = 6, conv.out_c = 4;
  conv.k_h = conv.k_w = 3, conv.pad_top = conv.pad_left = conv.pad_bottom = conv.pad_right = 1;
  conv.out_type = DType::i32;
  std::vector<int8_t> cw(4 * 3 * 3 * 8);
  for (auto& v : cw) v = static_cast<int8_t>(rng());
  std::vector<int32_t> cwant(6 * 6 * 4), cgot(cwant.size(), 9);
  conv2d_ref(conv, Conv2dData{in.data(), cw.data(), nullptr, {}, cwant.data()});
  for (KernelId id : {KernelId::conv2d_im2col_ho, KernelId::conv2d_im2col_co}) {
    std::vector<std::byte> scratch(conv2d_scratch_bytes(id, conv));
    on_cores(1, [&](KernelCtx ctx) {
      ctx.scratch = scratch;
      kernel_fn(id)(ctx, conv,
                    KernelBuffers{.in = in.data(), .weights = cw.data(), .out = cgot.data()});
    });
    EXPECT_EQ(cgot, cwant) << kernel_name(id);
  }
}

}  // namespace
}  // namespace wren::kernels
