/* The subset of the PMSIS API (GreenWaves pmsis_api, Apache-2.0) that the
 * emitted application uses, declared from its documented signatures for the
 * builds without the GAP SDK: pmsis_host.c (threads) and pmsis_rv32.c (bare
 * metal, QEMU virt). The GAP8 build uses the SDK's own pmsis.h instead.
 *
 * Addresses are passed as uint32_t, as PMSIS does: both shims keep L1, L2
 * and the L3 image below 4 GiB. DMA and RAM copies happen when they are
 * waited for (in issue order), so a missing wait reads stale data, as it
 * would on the chip. */
#ifndef WREN_PMSIS_SHIM_H
#define WREN_PMSIS_SHIM_H

#include <stddef.h>
#include <stdint.h>

struct pi_device {
  void* config;
  void* data;
};

struct pi_cluster_conf {
  int id;
};

struct pi_cluster_task {
  void (*entry)(void* arg);
  void* arg;
};

typedef enum { PI_CL_DMA_DIR_LOC2EXT = 0, PI_CL_DMA_DIR_EXT2LOC = 1 } pi_cl_dma_dir_e;

/* A pending copy: rows of `length` bytes, `stride` apart on the external
 * side, dense on the local side. */
typedef struct {
  uint32_t ext, loc, size, stride, length;
  int dir;
  uint32_t seq; /* issue order */
} pi_cl_dma_cmd_t;

typedef struct {
  uint32_t ext, size, stride, length;
  void* loc;
  uint32_t seq;
} pi_cl_ram_req_t;

/* Devices and the cluster (fabric controller side). */
void pi_cluster_conf_init(struct pi_cluster_conf* conf);
void pi_open_from_conf(struct pi_device* device, void* conf);
int pi_cluster_open(struct pi_device* device);
int pi_cluster_close(struct pi_device* device);
struct pi_cluster_task* pi_cluster_task(struct pi_cluster_task* task, void (*entry)(void*),
                                        void* arg);
int pi_cluster_send_task_to_cl(struct pi_device* device, struct pi_cluster_task* task);

/* Memory. */
void* pi_l2_malloc(int size);
void pi_l2_free(void* chunk, int size);
void* pi_cl_l1_malloc(struct pi_device* device, uint32_t size);
void pi_cl_l1_free(struct pi_device* device, void* chunk, uint32_t size);

/* The team (cluster side). nb_cores 0: all cores. */
void pi_cl_team_fork(int nb_cores, void (*entry)(void*), void* arg);
void pi_cl_team_barrier(void);
int pi_cl_team_nb_cores(void);
int pi_core_id(void);
int pi_cluster_id(void);

/* Cluster DMA (L2 <-> L1). */
void pi_cl_dma_cmd(uint32_t ext, uint32_t loc, uint32_t size, pi_cl_dma_dir_e dir,
                   pi_cl_dma_cmd_t* cmd);
void pi_cl_dma_cmd_2d(uint32_t ext, uint32_t loc, uint32_t size, uint32_t stride, uint32_t length,
                      pi_cl_dma_dir_e dir, pi_cl_dma_cmd_t* cmd);
void pi_cl_dma_cmd_wait(pi_cl_dma_cmd_t* cmd);

/* External RAM (L3): fabric-controller reads and writes, cluster reads and
 * writes (the writes: row bands of activations in L3). */
void pi_ram_write(struct pi_device* device, uint32_t pi_ram_addr, void* data, uint32_t size);
void pi_ram_read(struct pi_device* device, uint32_t pi_ram_addr, void* data, uint32_t size);
void pi_cl_ram_read(struct pi_device* device, uint32_t pi_ram_addr, void* addr, uint32_t size,
                    pi_cl_ram_req_t* req);
void pi_cl_ram_read_2d(struct pi_device* device, uint32_t pi_ram_addr, void* addr, uint32_t size,
                       uint32_t stride, uint32_t length, pi_cl_ram_req_t* req);
void pi_cl_ram_read_wait(pi_cl_ram_req_t* req);
void pi_cl_ram_write(struct pi_device* device, uint32_t pi_ram_addr, void* addr, uint32_t size,
                     pi_cl_ram_req_t* req);
void pi_cl_ram_write_2d(struct pi_device* device, uint32_t pi_ram_addr, void* addr, uint32_t size,
                        uint32_t stride, uint32_t length, pi_cl_ram_req_t* req);
void pi_cl_ram_write_wait(pi_cl_ram_req_t* req);

#endif
