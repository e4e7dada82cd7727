/* PMSIS on GAP8's cluster, bare metal, for GVSoC (no OS, no gap_sdk code):
 * the fabric controller powers the cluster up and boots its cores; cluster
 * core 0 runs the task and drives the cluster DMA (mchan); the other cores
 * sleep on the event unit's hardware barrier between forks. The register
 * facts are in gap8_regs.h with the gap_sdk headers they come from. */
#include "gap8_regs.h"
#include "gvsoc_shared.h"
#include "net_config.h"
#include "pmsis.h"
#include "wren_port.h"

/* ---- the fabric controller's side -------------------------------------- */

/* Cluster core 0 waits here (L2) for the FC's task; the FC for its end. */
static volatile struct {
  struct pi_cluster_task* task;
  uint32_t sent, done;
} mailbox;
static int cluster_booted;

extern char wren_gvsoc_cluster_boot[]; /* crt0_gvsoc.S */

void pi_cluster_conf_init(struct pi_cluster_conf* conf) {
  conf->id = 0;
}

void pi_open_from_conf(struct pi_device* device, void* conf) {
  device->config = conf;
  device->data = 0;
}

/* The power-up order of the GAP8 PMU bypass register; GVSoC applies each
 * write at once (silicon waits for the PMU between them). The reset is
 * released in a write of its own, once the power is on. */
int pi_cluster_open(struct pi_device* device) {
  uint32_t bypass = GAP8_REG(GAP8_CL_BYPASS);
  (void)device;
  bypass |= GAP8_BYPASS_CL_CLOCK_GATE;
  GAP8_REG(GAP8_CL_BYPASS) = bypass;
  bypass |= GAP8_BYPASS_CL_ON;
  GAP8_REG(GAP8_CL_BYPASS) = bypass;
  GAP8_REG(GAP8_CL_ISOLATE) = 0;
  bypass &= ~GAP8_BYPASS_CL_RESET;
  GAP8_REG(GAP8_CL_BYPASS) = bypass;
  bypass &= ~GAP8_BYPASS_CL_CLOCK_GATE;
  GAP8_REG(GAP8_CL_BYPASS) = bypass;
  GAP8_REG(GAP8_CL_BYPASS) = bypass | GAP8_BYPASS_USER0;
  GAP8_REG(GAP8_CL_ICACHE_ENABLE) = 0xFFFFFFFFu;
  return 0;
}

int pi_cluster_close(struct pi_device* device) {
  (void)device;
  return 0;
}

struct pi_cluster_task* pi_cluster_task(struct pi_cluster_task* task, void (*entry)(void*),
                                        void* arg) {
  task->entry = entry;
  task->arg = arg;
  return task;
}

static void boot_cores(void) {
  uint32_t i;
  for (i = 0; i < WREN_CORES; ++i)
    GAP8_REG(GAP8_CL_BOOT_ADDR(i)) = (uint32_t)(uintptr_t)wren_gvsoc_cluster_boot;
  GAP8_REG(GAP8_CL_FETCH_ENABLE) = (1u << WREN_CORES) - 1u;
}

int pi_cluster_send_task_to_cl(struct pi_device* device, struct pi_cluster_task* task) {
  const uint32_t ticket = mailbox.sent + 1;
  /* The FC drives the cluster's L3 reads while it waits (hyper_gvsoc.c);
   * without L3 the loop stays as light as the per-layer numbers had it. */
  const int serve_l3 = wren_gvsoc_hyper_is_open();
  (void)device;
  mailbox.task = task;
  WREN_GVSOC_FENCE();
  mailbox.sent = ticket;
  if (!cluster_booted) boot_cores(), cluster_booted = 1;
  while (mailbox.done != ticket) {
    int i;
    if (serve_l3) wren_gvsoc_hyper_service();
    for (i = 0; i < 64; ++i) __asm__ volatile("nop");
  }
  WREN_GVSOC_FENCE();
  return 0;
}

/* ---- the cluster: fork, barrier ---------------------------------------- */

static wren_gvsoc_l1_t* l1_shared(void) {
  return (wren_gvsoc_l1_t*)(uintptr_t)WREN_GVSOC_L1_SHARED;
}

int pi_core_id(void) {
  uint32_t id;
  __asm__ volatile("csrr %0, 0xF14" : "=r"(id)); /* mhartid: cluster << 5 | core */
  return (int)(id & 0x1Fu);
}

int pi_cluster_id(void) {
  return 0;
}

/* All WREN_CORES cores meet at hardware barrier 0 (each core programmed
 * its masks at boot); the load sleeps until the last one arrives. */
void pi_cl_team_barrier(void) {
  (void)GAP8_REG(GAP8_EU_BARRIER_WAIT);
}

int pi_cl_team_nb_cores(void) {
  return (int)l1_shared()->fork_nb;
}

/* Dispatch and join are both barriers of every core: the workers wait for
 * the dispatch in the barrier, so a team of fewer cores than WREN_CORES
 * leaves the rest idle between the two (pi_cl_team_barrier then needs the
 * whole team: network.c always forks WREN_CORES). */
void pi_cl_team_fork(int nb_cores, void (*entry)(void*), void* arg) {
  wren_gvsoc_l1_t* s = l1_shared();
  s->fork_entry = entry, s->fork_arg = arg;
  s->fork_nb = nb_cores <= 0 || nb_cores > WREN_CORES ? WREN_CORES : (uint32_t)nb_cores;
  WREN_GVSOC_FENCE();
  pi_cl_team_barrier();
  entry(arg);
  pi_cl_team_barrier();
}

static void worker_loop(int core) {
  wren_gvsoc_l1_t* s = l1_shared();
  for (;;) {
    pi_cl_team_barrier();
    if ((uint32_t)core < s->fork_nb) s->fork_entry(s->fork_arg);
    pi_cl_team_barrier();
  }
}

static void cluster_master(void) {
  uint32_t seen = 0;
  for (;;) {
    while (mailbox.sent == seen) {
      int i;
      for (i = 0; i < 64; ++i) __asm__ volatile("nop");
    }
    seen = mailbox.sent;
    WREN_GVSOC_FENCE();
    mailbox.task->entry(mailbox.task->arg);
    WREN_GVSOC_FENCE();
    mailbox.done = seen;
  }
}

/* Every cluster core enters here from crt0_gvsoc.S, its stack in L1. */
void wren_gvsoc_cluster_main(int core) {
  GAP8_REG(GAP8_EU_MASK) = GAP8_EVENT_BARRIER;
  GAP8_REG(GAP8_EU_BARRIER_TRIGGER_MASK) = (1u << WREN_CORES) - 1u;
  GAP8_REG(GAP8_EU_BARRIER_TARGET_MASK) = (1u << WREN_CORES) - 1u;
  if (core != 0) worker_loop(core);
  wren_gvsoc_dma_init();
  wren_gvsoc_counters_start();
  cluster_master();
}

/* ---- memory ------------------------------------------------------------ */

void* pi_l2_malloc(int size) {
  return size >= 0 && (uint32_t)size <= WREN_L2_BYTES ? (void*)wren_gvsoc_l2_area : 0;
}

void pi_l2_free(void* chunk, int size) {
  (void)chunk, (void)size;
}

void* pi_cl_l1_malloc(struct pi_device* device, uint32_t size) {
  (void)device;
  return size <= WREN_L1_BYTES ? (void*)(uintptr_t)GAP8_L1_BASE : 0;
}

void pi_cl_l1_free(struct pi_device* device, void* chunk, uint32_t size) {
  (void)device, (void)chunk, (void)size;
}
