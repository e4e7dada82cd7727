/* What the GVSoC build's files share: the cluster's control block in L1
 * (above the plan's tile area, below the core stacks), the L2 data area,
 * and the cluster-side services started at boot. */
#ifndef WREN_GVSOC_SHARED_H
#define WREN_GVSOC_SHARED_H

#include <stdint.h>

#include "gap8_regs.h"
#include "net_config.h"

#define WREN_GVSOC_FENCE() __asm__ volatile("" ::: "memory")

/* Stacks at the top of L1 (set by the Makefile for crt0_gvsoc.S too):
 * core 0's holds the engine's DMA and staging queues (~2.2 kB). */
#if !defined(WREN_GVSOC_STACK_BYTES) || !defined(WREN_GVSOC_STACK0_BYTES)
#error "WREN_GVSOC_STACK_BYTES, WREN_GVSOC_STACK0_BYTES: set by the Makefile"
#endif
#define WREN_GVSOC_L1_SHARED (GAP8_L1_BASE + ((WREN_L1_BYTES + 63u) & ~63u))

/* The DMA's outstanding counters, oldest first (cluster core 0 only). */
typedef struct {
  uint32_t counter[GAP8_MCHAN_COUNTERS];
  uint32_t issued, completed; /* command sequence numbers */
} wren_gvsoc_dma_t;

typedef struct {
  void (*volatile fork_entry)(void*);
  void* volatile fork_arg;
  volatile uint32_t fork_nb;
  wren_gvsoc_dma_t dma;
} wren_gvsoc_l1_t;

_Static_assert(WREN_GVSOC_L1_SHARED + sizeof(wren_gvsoc_l1_t) <=
                   GAP8_L1_BASE + GAP8_L1_BYTES - WREN_GVSOC_STACK0_BYTES -
                       (WREN_CORES - 1) * WREN_GVSOC_STACK_BYTES,
               "the plan's L1 tile area leaves no room for the cluster stacks");

/* The plan's L2 data area (zeros in .bss, or l2_area.S: the state before
 * the layer of a per-layer run). */
extern uint8_t wren_gvsoc_l2_area[];
#ifndef WREN_GVSOC_L2_AREA_BYTES
#define WREN_GVSOC_L2_AREA_BYTES WREN_L2_BYTES
#endif

void wren_gvsoc_dma_init(void);
void wren_gvsoc_counters_start(void);

/* The HyperRAM (hyper_gvsoc.c): opened by the FC, which also drives the
 * cluster's reads while it waits for the cluster. */
void wren_gvsoc_hyper_open(void);
void wren_gvsoc_hyper_service(void);
int wren_gvsoc_hyper_is_open(void);
/* A blocking uDMA copy between L2 and the HyperBus address ext (the RAM
 * below GAP8_HYPER_MBR1, the flash from it), by the FC. */
void wren_gvsoc_hyper_copy(int to_device, uint32_t ext, void* l2, uint32_t bytes);

#endif
