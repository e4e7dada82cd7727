/* The network engine: the plan's layer schedule through the PMSIS API, as
 * wren's emulator runs it (runtime/executor.h in the wren repository).
 *
 * Per layer: the next layer's L3 -> L2 weight staging is issued and the
 * layer's first dma_in; per tile: wait for its dma_in, issue the next
 * tile's dma_in when it writes none of this tile's buffers (double
 * buffering), fork the cluster on the tile's kernel, issue its dma_out; a
 * tile whose output buffer the previous dma_out still reads waits for that
 * copy, and the dma_out of the tile two before (the same half of a double
 * buffer) is complete before a tile computes. The layer ends when all its
 * transfers and the staging have completed. Cluster core 0 drives the DMA,
 * as in DORY. */
#include <stddef.h>

#include "kernels.h"
#include "pmsis.h"
#include "wren_net.h"
#include "wren_port.h"

/* Outstanding DMA commands, completed in issue order (the cluster DMA is a
 * FIFO). An id is the count of commands issued up to and including it; 0
 * means none. */
#define WREN_DMA_SLOTS 64
typedef struct {
  pi_cl_dma_cmd_t cmd[WREN_DMA_SLOTS];
  uint32_t issued, completed;
} dma_queue_t;

static void dma_wait(dma_queue_t* q, uint32_t id) {
  while (q->completed < id) {
    pi_cl_dma_cmd_wait(&q->cmd[q->completed % WREN_DMA_SLOTS]);
    ++q->completed;
  }
}

static pi_cl_dma_cmd_t* dma_slot(dma_queue_t* q) {
  if (q->issued - q->completed == WREN_DMA_SLOTS) dma_wait(q, q->completed + 1);
  return &q->cmd[q->issued++ % WREN_DMA_SLOTS];
}

/* One plan transfer between L1 (loc) and L2 (ext) as 1-D and 2-D commands:
 * PMSIS strides only the external side. */
static void dma_transfer(dma_queue_t* q, uint8_t* l1, uint8_t* l2, const wren_transfer_t* t) {
  const int to_l1 = t->dst_level == WREN_L1;
  const pi_cl_dma_dir_e dir = to_l1 ? PI_CL_DMA_DIR_EXT2LOC : PI_CL_DMA_DIR_LOC2EXT;
  const uint32_t loc0 = to_l1 ? t->dst : t->src, ext0 = to_l1 ? t->src : t->dst;
  const uint32_t loc_s1 = to_l1 ? t->dst_stride_1 : t->src_stride_1;
  const uint32_t ext_s1 = to_l1 ? t->src_stride_1 : t->dst_stride_1;
  const uint32_t loc_s2 = to_l1 ? t->dst_stride_2 : t->src_stride_2;
  const uint32_t ext_s2 = to_l1 ? t->src_stride_2 : t->dst_stride_2;
  const int loc_dense = t->count_1 == 1 || loc_s1 == t->inner_bytes;
  const int ext_dense = t->count_1 == 1 || ext_s1 == t->inner_bytes;
  uint32_t i2, i1;
  for (i2 = 0; i2 < t->count_2; ++i2) {
    const uint32_t loc = (uint32_t)(uintptr_t)(l1 + loc0 + i2 * loc_s2);
    const uint32_t ext = (uint32_t)(uintptr_t)(l2 + ext0 + i2 * ext_s2);
    if (loc_dense && ext_dense) {
      pi_cl_dma_cmd(ext, loc, t->count_1 * t->inner_bytes, dir, dma_slot(q));
    } else if (loc_dense) {
      pi_cl_dma_cmd_2d(ext, loc, t->count_1 * t->inner_bytes, ext_s1, t->inner_bytes, dir,
                       dma_slot(q));
    } else {
      for (i1 = 0; i1 < t->count_1; ++i1)
        pi_cl_dma_cmd(ext + i1 * ext_s1, loc + i1 * loc_s1, t->inner_bytes, dir, dma_slot(q));
    }
  }
}

/* Issues transfers [begin, begin + count); returns the id of the last
 * command (0 when there is none). */
static uint32_t dma_issue(dma_queue_t* q, uint8_t* l1, uint8_t* l2, uint32_t begin,
                          uint32_t count) {
  uint32_t i;
  if (count == 0) return 0;
  for (i = begin; i < begin + count; ++i) dma_transfer(q, l1, l2, WREN_TRANSFER(i));
  return q->issued;
}

/* L3 <-> L2 copies through the external RAM's cluster requests: the weight
 * staging (reads) and the row bands' loads (reads) and stores (writes). */
#define WREN_RAM_SLOTS 16
typedef struct {
  struct pi_device* ram;
  uint32_t l3_base;
  pi_cl_ram_req_t req[WREN_RAM_SLOTS];
  uint8_t is_write[WREN_RAM_SLOTS];
  uint32_t issued, completed;
} ram_queue_t;

static void ram_wait_oldest(ram_queue_t* q) {
  const uint32_t slot = q->completed++ % WREN_RAM_SLOTS;
#if WREN_NUM_BANDS > 0
  if (q->is_write[slot]) {
    pi_cl_ram_write_wait(&q->req[slot]);
    return;
  }
#endif
  pi_cl_ram_read_wait(&q->req[slot]);
}

static void ram_wait_all(ram_queue_t* q) {
  while (q->completed < q->issued) ram_wait_oldest(q);
}

static pi_cl_ram_req_t* ram_slot(ram_queue_t* q, int is_write) {
  if (q->issued - q->completed == WREN_RAM_SLOTS) ram_wait_oldest(q);
  q->is_write[q->issued % WREN_RAM_SLOTS] = (uint8_t)is_write;
  return &q->req[q->issued++ % WREN_RAM_SLOTS];
}

/* One request: `size` bytes in rows of `length`, `stride` apart in L3 and
 * dense in L2 (PMSIS strides only the L3 side). */
static void ram_copy(ram_queue_t* q, int is_write, uint32_t l3, uint8_t* l2, uint32_t size,
                     uint32_t stride, uint32_t length) {
  pi_cl_ram_req_t* req = ram_slot(q, is_write);
#if WREN_NUM_BANDS > 0
  if (is_write) {
    if (length == size)
      pi_cl_ram_write(q->ram, l3, l2, size, req);
    else
      pi_cl_ram_write_2d(q->ram, l3, l2, size, stride, length, req);
    return;
  }
#endif
  if (length == size)
    pi_cl_ram_read(q->ram, l3, l2, size, req);
  else
    pi_cl_ram_read_2d(q->ram, l3, l2, size, stride, length, req);
}

/* One plan transfer between L3 and L2 (either direction). */
static void ram_transfer(ram_queue_t* q, uint8_t* l2, const wren_transfer_t* t) {
  const int to_l3 = t->dst_level == WREN_L3;
  const uint32_t l2_0 = to_l3 ? t->src : t->dst, l3_0 = to_l3 ? t->dst : t->src;
  const uint32_t l2_s1 = to_l3 ? t->src_stride_1 : t->dst_stride_1;
  const uint32_t l3_s1 = to_l3 ? t->dst_stride_1 : t->src_stride_1;
  const uint32_t l2_s2 = to_l3 ? t->src_stride_2 : t->dst_stride_2;
  const uint32_t l3_s2 = to_l3 ? t->dst_stride_2 : t->src_stride_2;
  const int l2_dense = t->count_1 == 1 || l2_s1 == t->inner_bytes;
  const int l3_dense = t->count_1 == 1 || l3_s1 == t->inner_bytes;
  const uint32_t bytes = t->count_1 * t->inner_bytes;
  uint32_t i2, i1;
  for (i2 = 0; i2 < t->count_2; ++i2) {
    const uint32_t l3 = q->l3_base + l3_0 + i2 * l3_s2;
    uint8_t* loc = l2 + l2_0 + i2 * l2_s2;
    if (l2_dense && l3_dense) {
      ram_copy(q, to_l3, l3, loc, bytes, bytes, bytes);
    } else if (l2_dense) {
      ram_copy(q, to_l3, l3, loc, bytes, l3_s1, t->inner_bytes);
    } else {
      for (i1 = 0; i1 < t->count_1; ++i1)
        ram_copy(q, to_l3, l3 + i1 * l3_s1, loc + i1 * l2_s1, t->inner_bytes, t->inner_bytes,
                 t->inner_bytes);
    }
  }
}

static void ram_issue(ram_queue_t* q, uint8_t* l2, uint32_t begin, uint32_t count) {
  uint32_t i;
  for (i = begin; i < begin + count; ++i) ram_transfer(q, l2, WREN_TRANSFER(i));
}

static void ram_stage(ram_queue_t* q, uint8_t* l2, const wren_layer_t* layer) {
  ram_issue(q, l2, layer->prefetch_begin, layer->prefetch_count);
}

/* ---- one tile's kernel on the cluster ---------------------------------- */

typedef struct {
  int kernel;
  const wren_params_t* params;
  wren_operands_t ops;
} tile_call_t;

static void tile_entry(void* arg) {
  const tile_call_t* call = (const tile_call_t*)arg;
  wren_kernel(call->kernel, call->params, &call->ops, pi_core_id(), pi_cl_team_nb_cores());
}

static const void* at(uint8_t* l1, uint32_t offset) {
  return offset == WREN_NONE ? NULL : l1 + offset;
}

static void run_tile(uint8_t* l1, const wren_layer_t* layer, const wren_tile_t* tile) {
  tile_call_t call;
  call.kernel = layer->kernel;
  call.params = &tile->p;
  call.ops.in = at(l1, tile->in);
  call.ops.in2 = at(l1, tile->in2);
  call.ops.weights = (const int8_t*)at(l1, tile->weights);
  call.ops.bias = (const int32_t*)at(l1, tile->bias);
  call.ops.acc_in = (const int32_t*)at(l1, tile->acc_in);
  call.ops.rq.mul = (const int64_t*)at(l1, tile->rq_mul);
  call.ops.rq.add = (const int64_t*)at(l1, tile->rq_add);
  call.ops.rq.shift = layer->rq_shift, call.ops.rq.lo = layer->rq_lo;
  call.ops.rq.hi = layer->rq_hi, call.ops.rq.per_channel = layer->rq_per_channel;
  call.ops.rq.minus_one = layer->rq_minus_one;
  call.ops.out = (void*)at(l1, tile->out);
  call.ops.scratch = (uint8_t*)at(l1, tile->scratch);
  call.ops.scratch_per_core = tile->scratch_per_core;
  pi_cl_team_fork(WREN_CORES, tile_entry, &call);
}

/* ---- the layer loop ----------------------------------------------------- */

typedef struct {
  dma_queue_t* dma;
  ram_queue_t* ram;
  uint8_t *l1, *l2;
} engine_t;

/* Whether tile ti of the layer starts its band `band` (layers with
 * activations in L3 run in row bands: docs/l3-activations.md). */
static int starts_band(const wren_layer_t* layer, uint32_t band, uint32_t ti) {
  return band < layer->band_count &&
         wren_bands[layer->band_begin + band].first_tile == layer->tile_begin + ti;
}

/* Before a band's first tile, as the emulator: everything in flight
 * completes, the previous band's output rows go L2 -> L3 (before this band's
 * tiles overwrite the staging), then this band's input rows L3 -> L2, waited
 * for. */
static void band_transition(engine_t* e, const wren_layer_t* layer, uint32_t band) {
  const wren_band_t* b = &wren_bands[layer->band_begin + band];
  dma_wait(e->dma, e->dma->issued);
  ram_wait_all(e->ram);
  if (band > 0) ram_issue(e->ram, e->l2, b[-1].store_begin, b[-1].store_count);
  ram_issue(e->ram, e->l2, b->load_begin, b->load_count);
  ram_wait_all(e->ram);
}

static void run_layer(engine_t* e, const wren_layer_t* layer) {
  dma_queue_t* dma = e->dma;
  uint8_t *l1 = e->l1, *l2 = e->l2;
  const wren_tile_t* tiles = WREN_TILE(layer->tile_begin);
  uint32_t next_in, last_out = 0, older_out = 0, ti, band = 0;
  if (starts_band(layer, band, 0)) band_transition(e, layer, band++);
  next_in = dma_issue(dma, l1, l2, tiles[0].dma_in_begin, tiles[0].dma_in_count);
  for (ti = 0; ti < layer->tile_count; ++ti) {
    const wren_tile_t* tile = &tiles[ti];
    const wren_tile_t* following = ti + 1 < layer->tile_count ? &tiles[ti + 1] : NULL;
    int band_next, early;
    uint32_t out;
    if (ti > 0 && starts_band(layer, band, ti)) {
      band_transition(e, layer, band++);
      next_in = dma_issue(dma, l1, l2, tile->dma_in_begin, tile->dma_in_count);
      last_out = older_out = 0;
    }
    /* A band's first tile loads from the staging its transition fills. */
    band_next = following != NULL && starts_band(layer, band, ti + 1);
    early = following != NULL && following->dma_in_early && !band_next;
    dma_wait(dma, next_in);
    if (tile->wait_previous_out) dma_wait(dma, last_out);
    /* Tile ti - 2 used the same half of a double buffer. */
    if (older_out > next_in) dma_wait(dma, older_out);
    next_in = early ? dma_issue(dma, l1, l2, following->dma_in_begin, following->dma_in_count) : 0;
    run_tile(l1, layer, tile);
    out = dma_issue(dma, l1, l2, tile->dma_out_begin, tile->dma_out_count);
    older_out = last_out;
    if (out != 0) last_out = out;
    if (following != NULL && !early && !band_next)
      next_in = dma_issue(dma, l1, l2, following->dma_in_begin, following->dma_in_count);
  }
  dma_wait(dma, dma->issued);
  if (layer->band_count > 0) {
    const wren_band_t* last = &wren_bands[layer->band_begin + layer->band_count - 1];
    ram_wait_all(e->ram);
    ram_issue(e->ram, l2, last->store_begin, last->store_count);
    ram_wait_all(e->ram);
  }
}

void wren_network_run(uint8_t* l1, uint8_t* l2, struct pi_device* ram, uint32_t l3_base,
                      wren_run_stats_t* stats, wren_layer_hook_t hook, void* hook_arg) {
  dma_queue_t dma;
  ram_queue_t staging;
  engine_t engine;
  int li;
  dma.issued = dma.completed = 0;
  engine.dma = &dma, engine.ram = &staging, engine.l1 = l1, engine.l2 = l2;
  staging.ram = ram, staging.l3_base = l3_base;
  staging.issued = staging.completed = 0;
#ifndef WREN_L2_PRELOADED
  /* Nothing runs before the first layer's weights are in L2. */
#ifdef WREN_ROWS_WINDOW
  wren_rows_window_load(ram, l3_base, 0);
#endif
  ram_stage(&staging, l2, &wren_layers[0]);
  ram_wait_all(&staging);
#endif
  for (li = WREN_LAYER_FIRST; li < WREN_LAYER_END; ++li) {
    uint64_t start;
#ifdef WREN_ROWS_WINDOW
    /* Between layers, nothing in flight: not part of any layer's cycles. */
    wren_rows_window_load(ram, l3_base, li);
#endif
#ifdef WREN_SNAPSHOT
    wren_snapshot_before_layer(li, l2);
#endif
    start = wren_port_cycles();
    /* The next layer's weights stream in while this one computes. */
    if (li + 1 < WREN_LAYER_END) ram_stage(&staging, l2, &wren_layers[li + 1]);
    run_layer(&engine, &wren_layers[li]);
    ram_wait_all(&staging);
    stats->cycles[li] = wren_port_cycles() - start;
    if (hook) hook(li, l2, hook_arg);
  }
}
