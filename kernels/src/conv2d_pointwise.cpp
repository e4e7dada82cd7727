// 1x1 convolution without padding: the input pixel under an output pixel
// already is its column, so the 4x2 block reads the activations in place.
#include <cstddef>

#include "conv2d_blocked.h"
#include "wren/kernels/conv2d.h"

namespace wren::kernels {
namespace {

template <class T>
struct InputPixelColumns {
  const Conv2dParams& p;
  const T* in;

  const T* operator()(int pixel, int /*group*/, int /*slot*/) const {
    const int oy = pixel / p.out_w;
    const int ox = pixel % p.out_w;
    return in + (static_cast<std::size_t>(oy) * p.stride_h * p.in_w +
                 static_cast<std::size_t>(ox) * p.stride_w) *
                    p.in_c;
  }
};

}  // namespace

void conv2d_pointwise_howo(const KernelCtx& ctx, const Conv2dParams& p, const Conv2dData& d) {
  const Range pixels = split_range(p.out_h * p.out_w, ctx.core_id, ctx.num_cores);
  detail::with_input_type(p.in_type, [&]<class T>() {
    InputPixelColumns<T> columns{p, static_cast<const T*>(d.in)};
    detail::conv2d_blocked<T>(p, d, pixels, {0, p.out_c}, columns, effective_isa(ctx));
  });
}

}  // namespace wren::kernels
