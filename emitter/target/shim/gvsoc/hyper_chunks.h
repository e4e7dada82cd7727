/* How one L3 read (pi_cl_ram_read / _2d) becomes uDMA HyperBus transfers:
 * rows of `length` bytes, `stride` apart in the HyperRAM, dense in L2, each
 * row cut into transfers of at most WREN_HYPER_MAX_BYTES. Pure logic (no
 * registers), so the host tests it. */
#ifndef WREN_HYPER_CHUNKS_H
#define WREN_HYPER_CHUNKS_H

#include <stdint.h>

/* One transfer stays well inside the uDMA's 20-bit SIZE field. */
#define WREN_HYPER_MAX_BYTES 0x10000u

typedef struct {
  uint32_t ext, loc, size, stride, length; /* the read: size bytes in rows */
  uint32_t done_bytes;                     /* how much of it was issued */
} wren_hyper_read_t;

typedef struct {
  uint32_t ext, loc, bytes;
} wren_hyper_chunk_t;

/* The next transfer of `r` (advancing it); 0 when the read is complete. A
 * length of 0 or not above size means one dense row. */
static inline int wren_hyper_next_chunk(wren_hyper_read_t* r, wren_hyper_chunk_t* c) {
  const uint32_t row_bytes = r->length == 0 || r->length > r->size ? r->size : r->length;
  uint32_t row, in_row, left;
  if (r->done_bytes >= r->size || row_bytes == 0) return 0;
  row = r->done_bytes / row_bytes;
  in_row = r->done_bytes % row_bytes;
  left = row_bytes - in_row;
  if (left > r->size - r->done_bytes) left = r->size - r->done_bytes;
  c->bytes = left < WREN_HYPER_MAX_BYTES ? left : WREN_HYPER_MAX_BYTES;
  c->ext = r->ext + row * (row_bytes == r->size ? 0u : r->stride) + in_row;
  c->loc = r->loc + r->done_bytes;
  r->done_bytes += c->bytes;
  return 1;
}

#endif
