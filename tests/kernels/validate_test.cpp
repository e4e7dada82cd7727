// validate_*: accepted geometries and one rejection per rule.
#include <gtest/gtest.h>

#include "wren/kernels/add.h"
#include "wren/kernels/conv2d.h"
#include "wren/kernels/linear.h"
#include "wren/kernels/pool.h"

namespace wren::kernels {
namespace {

Conv2dParams dronet_first() {
  Conv2dParams p;
  p.in_h = p.in_w = 200, p.in_c = 1;
  p.out_h = p.out_w = 100, p.out_c = 32;
  p.k_h = p.k_w = 5, p.stride_h = p.stride_w = 2;
  p.pad_top = p.pad_left = 2, p.pad_bottom = p.pad_right = 1;
  return p;
}

TEST(ValidateConv2d, AcceptsDronetShapes) {
  EXPECT_EQ(validate_conv2d(dronet_first()), "");
  Conv2dParams p = dronet_first();
  p.pad_bottom = p.pad_right = 2;  // (200 + 4 - 5) / 2 + 1 = 100 as well
  EXPECT_EQ(validate_conv2d(p), "");
}

TEST(ValidateConv2d, RejectsEachRule) {
  auto bad = [](auto edit) {
    Conv2dParams p = dronet_first();
    edit(p);
    return validate_conv2d(p);
  };
  EXPECT_NE(bad([](Conv2dParams& p) { p.in_c = 0; }), "");
  EXPECT_NE(bad([](Conv2dParams& p) { p.out_w = -1; }), "");
  EXPECT_NE(bad([](Conv2dParams& p) { p.k_h = 0; }), "");
  EXPECT_NE(bad([](Conv2dParams& p) { p.stride_w = 0; }), "");
  EXPECT_NE(bad([](Conv2dParams& p) { p.pad_left = -1; }), "");
  EXPECT_NE(bad([](Conv2dParams& p) { p.out_h = 101; }),
            "");  // last window leaves the padded input
  EXPECT_NE(bad([](Conv2dParams& p) { p.pad_right = 0; }), "");  // 2 + 200 < 99 * 2 + 5
  EXPECT_NE(bad([](Conv2dParams& p) {
              p.groups = 3;
              p.in_c = 3;
            }),
            "");  // 3 does not divide 32
  EXPECT_NE(bad([](Conv2dParams& p) { p.groups = 0; }), "");
  EXPECT_NE(bad([](Conv2dParams& p) { p.in_type = DType::i32; }), "");
}

TEST(ValidateConv2d, RejectsWindowsThatCanOverflowInt32) {
  Conv2dParams p;
  p.in_h = p.in_w = p.out_h = p.out_w = 1;
  p.out_c = 1;
  p.in_c = 65793;  // 65793 * 255 * 128 < 2^31
  EXPECT_EQ(validate_conv2d(p), "");
  p.in_c = 65794;
  EXPECT_NE(validate_conv2d(p), "");
  p.in_type = DType::i8;  // |x * w| <= 128 * 128
  p.in_c = 131071;
  EXPECT_EQ(validate_conv2d(p), "");
  p.in_c = 131072;
  EXPECT_NE(validate_conv2d(p), "");
}

TEST(ValidatePool2d, RulesIncludingPaddingSmallerThanKernel) {
  Pool2dParams p;
  p.in_h = p.in_w = 8, p.c = 4, p.out_h = p.out_w = 4;
  EXPECT_EQ(validate_pool2d(p), "");
  Pool2dParams q = p;
  q.pad_top = 2, q.out_h = 5;
  EXPECT_NE(validate_pool2d(q), "");  // a window made only of padding
  q = p;
  q.out_w = 5;
  EXPECT_NE(validate_pool2d(q), "");
  q = p;
  q.c = 0;
  EXPECT_NE(validate_pool2d(q), "");
  q = p;
  q.in_type = DType::i32;
  EXPECT_NE(validate_pool2d(q), "");
}

TEST(ValidateMaxpool, OutputTypeMustEqualInputType) {
  Pool2dParams p;
  p.in_h = p.in_w = 8, p.c = 4, p.out_h = p.out_w = 4;
  p.in_type = p.out_type = DType::i8;
  EXPECT_EQ(validate_maxpool(p), "");
  p.out_type = DType::u8;
  EXPECT_NE(validate_maxpool(p), "");
  EXPECT_EQ(validate_pool2d(p), "");  // fine for an average pool
  p.out_h = 9;
  EXPECT_NE(validate_maxpool(p), "");
}

TEST(ValidateAdd, ChecksShiftsAndInt64Headroom) {
  AddParams p;
  p.pixels = 4, p.c = 3;
  p.in1 = {true, 32, 0, 0};
  p.in2 = {true, 32, 0, 0};
  p.out = {true, 1, 0, 5};
  EXPECT_EQ(validate_add(p), "");
  AddParams q = p;
  q.out.shift = 63;
  EXPECT_NE(validate_add(q), "");
  q = p;
  q.in1.shift = -1;
  EXPECT_NE(validate_add(q), "");
  q = p;
  q.in1 = {true, int64_t{1} << 40, 0, 0};
  q.out = {true, int64_t{1} << 40, 0, 0};  // 255 * 2^40 * 2^40 leaves int64
  EXPECT_NE(validate_add(q), "");
  q.out = {true, int64_t{1} << 10, 0, 0};  // 2^8 * 2^40 * 2^10 fits
  EXPECT_EQ(validate_add(q), "");
  q = p;
  q.lo = 10, q.hi = 9;
  EXPECT_NE(validate_add(q), "");
  q = p;
  q.out_type = DType::i32;
  EXPECT_NE(validate_add(q), "");
  q = p;
  q.pixels = 0;
  EXPECT_NE(validate_add(q), "");
}

TEST(ValidateLinear, Rules) {
  LinearParams p;
  p.in_features = 128 * 7 * 7, p.out_features = 2;
  EXPECT_EQ(validate_linear(p), "");
  LinearParams q = p;
  q.out_features = 0;
  EXPECT_NE(validate_linear(q), "");
  q = p;
  q.in_features = 65794;
  EXPECT_NE(validate_linear(q), "");
  q = p;
  q.in_type = DType::i32;
  EXPECT_NE(validate_linear(q), "");
}

}  // namespace
}  // namespace wren::kernels
