// Stable text form of the IR, for --print-after and golden text tests. One
// line per tensor and per op; numbers in decimal; large arrays (weights,
// requant parameters) as their length, a 64-bit FNV-1a digest and at most
// four leading values, so that the text is short yet changes when they do.
//
//   graph "net" dialect nemo
//   input %0
//   tensor %0 "x" u8 [8, 8, 3]
//   op 0 conv2d "Conv_0" (%0) -> %1 k=3x3 s=1x1 pad=1,1,1,1 groups=1 u8->u8 weights=...
//   output %1
#pragma once

#include <string>

#include "wren/ir/ir.h"

namespace wren::ir {

std::string to_text(const Graph& graph);
std::string to_text(const Shape& shape);  // "[h, w, c]"

}  // namespace wren::ir
