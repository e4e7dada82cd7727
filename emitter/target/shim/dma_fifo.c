/* The DMA and RAM copies of both shims: queued at issue, performed in issue
 * order by the thread that waits (cluster core 0 drives the DMA, as in
 * DORY), so a transfer nobody waits for never lands. Not thread-safe: one
 * issuing core. */
#include "dma_fifo.h"

#include <string.h>

/* Queued copies; a full queue performs its oldest copy first. */
#define FIFO_SLOTS 256

typedef struct {
  uint8_t* dst;
  const uint8_t* src;
  uint32_t size, length, src_stride, dst_stride;
} copy_t;

static copy_t fifo[FIFO_SLOTS];
static uint32_t fifo_issued, fifo_done;

static void perform(const copy_t* c) {
  uint32_t done = 0, row = 0;
  while (done < c->size) {
    const uint32_t n = c->size - done < c->length ? c->size - done : c->length;
    memmove(c->dst + row * c->dst_stride, c->src + row * c->src_stride, n);
    done += n, ++row;
  }
}

static void perform_oldest(void) {
  perform(&fifo[fifo_done % FIFO_SLOTS]);
  ++fifo_done;
}

uint32_t wren_fifo_push(void* dst, const void* src, uint32_t size, uint32_t length,
                        uint32_t src_stride, uint32_t dst_stride) {
  copy_t* c;
  if (fifo_issued - fifo_done == FIFO_SLOTS) perform_oldest();
  c = &fifo[fifo_issued % FIFO_SLOTS];
  c->dst = (uint8_t*)dst, c->src = (const uint8_t*)src;
  c->size = size, c->length = length == 0 ? size : length;
  c->src_stride = src_stride, c->dst_stride = dst_stride;
  return ++fifo_issued;
}

void wren_fifo_wait(uint32_t seq) {
  while (fifo_done < seq) perform_oldest();
}

static void* ptr(uint32_t address) {
  return (void*)(uintptr_t)address;
}

void pi_cl_dma_cmd(uint32_t ext, uint32_t loc, uint32_t size, pi_cl_dma_dir_e dir,
                   pi_cl_dma_cmd_t* cmd) {
  pi_cl_dma_cmd_2d(ext, loc, size, size, size, dir, cmd);
}

void pi_cl_dma_cmd_2d(uint32_t ext, uint32_t loc, uint32_t size, uint32_t stride, uint32_t length,
                      pi_cl_dma_dir_e dir, pi_cl_dma_cmd_t* cmd) {
  cmd->ext = ext, cmd->loc = loc, cmd->size = size, cmd->stride = stride;
  cmd->length = length, cmd->dir = dir;
  cmd->seq = dir == PI_CL_DMA_DIR_EXT2LOC
                 ? wren_fifo_push(ptr(loc), ptr(ext), size, length, stride, length)
                 : wren_fifo_push(ptr(ext), ptr(loc), size, length, length, stride);
}

void pi_cl_dma_cmd_wait(pi_cl_dma_cmd_t* cmd) {
  wren_fifo_wait(cmd->seq);
}

void pi_ram_write(struct pi_device* device, uint32_t pi_ram_addr, void* data, uint32_t size) {
  (void)device;
  memcpy(ptr(pi_ram_addr), data, size);
}

void pi_ram_read(struct pi_device* device, uint32_t pi_ram_addr, void* data, uint32_t size) {
  (void)device;
  memcpy(data, ptr(pi_ram_addr), size);
}

void pi_cl_ram_read(struct pi_device* device, uint32_t pi_ram_addr, void* addr, uint32_t size,
                    pi_cl_ram_req_t* req) {
  pi_cl_ram_read_2d(device, pi_ram_addr, addr, size, size, size, req);
}

void pi_cl_ram_read_2d(struct pi_device* device, uint32_t pi_ram_addr, void* addr, uint32_t size,
                       uint32_t stride, uint32_t length, pi_cl_ram_req_t* req) {
  (void)device;
  req->ext = pi_ram_addr, req->loc = addr, req->size = size;
  req->stride = stride, req->length = length;
  req->seq = wren_fifo_push(addr, ptr(pi_ram_addr), size, length, stride, length);
}

void pi_cl_ram_read_wait(pi_cl_ram_req_t* req) {
  wren_fifo_wait(req->seq);
}

void pi_cl_ram_write(struct pi_device* device, uint32_t pi_ram_addr, void* addr, uint32_t size,
                     pi_cl_ram_req_t* req) {
  pi_cl_ram_write_2d(device, pi_ram_addr, addr, size, size, size, req);
}

/* Rows of `length` bytes, dense in L2, `stride` apart in L3. */
void pi_cl_ram_write_2d(struct pi_device* device, uint32_t pi_ram_addr, void* addr, uint32_t size,
                        uint32_t stride, uint32_t length, pi_cl_ram_req_t* req) {
  (void)device;
  req->ext = pi_ram_addr, req->loc = addr, req->size = size;
  req->stride = stride, req->length = length;
  req->seq = wren_fifo_push(ptr(pi_ram_addr), addr, size, length, length, stride);
}

void pi_cl_ram_write_wait(pi_cl_ram_req_t* req) {
  wren_fifo_wait(req->seq);
}
