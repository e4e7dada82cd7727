// SIMD levels: detection is consistent (a level implies the lower ones) and
// KernelCtx::isa resolves to a level the CPU runs.
#include "wren/kernels/isa.h"

#include <gtest/gtest.h>

#include "wren/kernels/host/conv2d_host.h"
#include "wren/kernels/types.h"

namespace wren::kernels {
namespace {

TEST(Isa, LevelsAreOrderedAndTheBestIsSupported) {
  EXPECT_TRUE(isa_supported(Isa::portable));
  EXPECT_TRUE(isa_supported(best_isa()));
  for (Isa isa : kAllIsas) {
    EXPECT_EQ(isa_supported(isa), isa <= best_isa()) << isa_name(isa);
  }
  EXPECT_STREQ(isa_name(Isa::avx512_vnni), "avx512_vnni");
  EXPECT_EQ(host::best_isa(), best_isa());  // the host API's names are the same functions
}

TEST(Isa, KernelCtxResolvesToASupportedLevel) {
  EXPECT_EQ(effective_isa(KernelCtx{}), best_isa());
  for (Isa isa : kAllIsas) {
    const Isa got = effective_isa(KernelCtx{0, 1, {}, isa});
    EXPECT_TRUE(isa_supported(got)) << isa_name(isa);
    // A supported request is honoured; one above the CPU falls back to the best.
    EXPECT_EQ(got, isa_supported(isa) ? isa : best_isa()) << isa_name(isa);
  }
}

}  // namespace
}  // namespace wren::kernels
