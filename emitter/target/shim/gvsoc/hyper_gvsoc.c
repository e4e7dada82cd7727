/* The L3 (HyperRAM) of the GVSoC build, on the uDMA's HyperBus channel,
 * bare metal (register facts in gap8_regs.h). As in PMSIS, the cluster
 * does not touch the uDMA: cluster core 0 posts its reads to a queue in L2
 * and the fabric controller, idle while the cluster runs, drives the
 * transfers one at a time (the channel's EXT_ADDR belongs to the transfer
 * being started) and counts the completed reads; a wait polls that count. */
#include "gap8_regs.h"
#include "gvsoc_shared.h"
#include "hyper_chunks.h"
#include "pmsis.h"
#include "wren_port.h"

#define QUEUE_SLOTS 32u /* network.c keeps at most 16 reads outstanding */

/* Written by cluster core 0 (reads, posted), by the FC (completed). */
static volatile struct {
  wren_hyper_read_t read[QUEUE_SLOTS];
  uint32_t posted, completed;
} queue;

/* The FC's side: the read in progress, and whether a transfer runs. */
static struct {
  uint32_t started;
  int open, running;
  wren_hyper_read_t current;
} fc;

static uint32_t channel(uint32_t which, uint32_t reg) {
  return GAP8_UDMA_HYPER + which + reg;
}

static int channel_busy(uint32_t which) {
  return (GAP8_REG(channel(which, GAP8_UDMA_CFG)) & GAP8_UDMA_CFG_EN) != 0;
}

static void start_transfer(uint32_t which, uint32_t ext, uint32_t l2, uint32_t bytes) {
  GAP8_REG(GAP8_HYPER_EXT_ADDR) = ext;
  GAP8_REG(channel(which, GAP8_UDMA_SADDR)) = l2;
  GAP8_REG(channel(which, GAP8_UDMA_SIZE)) = bytes;
  GAP8_REG(channel(which, GAP8_UDMA_CFG)) = GAP8_UDMA_CFG_EN;
}

void wren_gvsoc_hyper_open(void) {
  GAP8_REG(GAP8_UDMA_CG) |= 1u << GAP8_UDMA_HYPER_ID;
  GAP8_REG(GAP8_HYPER_MEM_CFG4) = GAP8_HYPER_MBR1 >> 24; /* RAM: chip select 0 */
  GAP8_REG(GAP8_HYPER_MEM_CFG3) = 0;                     /* memory, not registers */
  queue.posted = queue.completed = 0;
  fc.started = 0, fc.running = 0, fc.open = 1;
}

int wren_gvsoc_hyper_is_open(void) {
  return fc.open;
}

/* Called by the FC while it waits for the cluster: finishes the running
 * transfer's read when the channel is idle and starts the next transfer. */
void wren_gvsoc_hyper_service(void) {
  wren_hyper_chunk_t c;
  if (fc.running) {
    if (channel_busy(GAP8_UDMA_RX)) return;
    fc.running = 0;
  }
  for (;;) {
    if (fc.started == queue.completed) {
      if (queue.posted == fc.started) return;
      WREN_GVSOC_FENCE();
      fc.current = queue.read[fc.started % QUEUE_SLOTS];
      ++fc.started;
    }
    if (wren_hyper_next_chunk(&fc.current, &c)) {
      start_transfer(GAP8_UDMA_RX, c.ext, c.loc, c.bytes);
      fc.running = 1;
      return;
    }
    WREN_GVSOC_FENCE();
    queue.completed = fc.started;
  }
}

/* A blocking copy by the FC (start-up: flash reads, HyperRAM writes). */
void wren_gvsoc_hyper_copy(int to_device, uint32_t ext, void* l2, uint32_t bytes) {
  const uint32_t which = to_device ? GAP8_UDMA_TX : GAP8_UDMA_RX;
  wren_hyper_read_t w = {ext, (uint32_t)(uintptr_t)l2, bytes, bytes, bytes, 0};
  wren_hyper_chunk_t c;
  while (wren_hyper_next_chunk(&w, &c)) {
    start_transfer(which, c.ext, c.loc, c.bytes);
    while (channel_busy(which)) {
    }
  }
}

void pi_ram_write(struct pi_device* device, uint32_t pi_ram_addr, void* data, uint32_t size) {
  (void)device;
  wren_gvsoc_hyper_copy(1, pi_ram_addr, data, size);
}

static void post(uint32_t ext, void* addr, uint32_t size, uint32_t stride, uint32_t length,
                 pi_cl_ram_req_t* req) {
  const uint32_t slot = queue.posted % QUEUE_SLOTS;
  if (queue.posted - queue.completed == QUEUE_SLOTS) {
    wren_port_write("error: more than 32 L3 reads outstanding\n");
    wren_port_exit(2);
  }
  queue.read[slot].ext = ext, queue.read[slot].loc = (uint32_t)(uintptr_t)addr;
  queue.read[slot].size = size, queue.read[slot].stride = stride;
  queue.read[slot].length = length, queue.read[slot].done_bytes = 0;
  req->seq = queue.posted + 1;
  WREN_GVSOC_FENCE();
  queue.posted = req->seq;
}

void pi_cl_ram_read(struct pi_device* device, uint32_t pi_ram_addr, void* addr, uint32_t size,
                    pi_cl_ram_req_t* req) {
  (void)device;
  post(pi_ram_addr, addr, size, size, size, req);
}

void pi_cl_ram_read_2d(struct pi_device* device, uint32_t pi_ram_addr, void* addr, uint32_t size,
                       uint32_t stride, uint32_t length, pi_cl_ram_req_t* req) {
  (void)device;
  post(pi_ram_addr, addr, size, stride, length, req);
}

/* Reads complete in order: polling the FC's count, a few cycles apart so
 * the polls do not crowd the L2 port the transfers use. */
void pi_cl_ram_read_wait(pi_cl_ram_req_t* req) {
  while (queue.completed < req->seq) {
    int i;
    for (i = 0; i < 16; ++i) __asm__ volatile("nop");
  }
  WREN_GVSOC_FENCE();
}
