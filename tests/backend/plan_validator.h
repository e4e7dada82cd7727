// An independent check of a compiled plan, written apart from the tiler and
// sharing none of its code: it reads only the verified flatbuffer and the
// kernel headers' definitions. For every tile of every node it checks that
// the L1 buffers lie inside the budget and do not overlap (within a tile and
// against the neighbouring tiles of the double-buffered pipeline), that the
// tiles cover each output element exactly once (and every input channel of
// it, in order, when partial sums are used), that each tile's input region is
// the receptive field of its output region with the clipped part as padding,
// that every DMA transfer stays in bounds, and, by replaying the transfers
// on address-tagged memories, that every buffer holds exactly the bytes the
// kernel expects when the tile runs, and every output byte lands where it
// belongs.
#pragma once

#include <string>
#include <vector>

#include "wren/schema/plan_generated.h"

namespace wren::testing {

// Empty when valid; otherwise one message per problem (capped).
std::vector<std::string> validate_plan(const fb::Plan& plan);

}  // namespace wren::testing
