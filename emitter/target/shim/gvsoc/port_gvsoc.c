/* The GVSoC GAP8 port: cluster core 0's cycle counter, the FC's stdout
 * peripheral, the end of the run through the SoC's core-status register,
 * and the L3 (HyperRAM: hyper_gvsoc.c). */
#include "gap8_regs.h"
#include "gvsoc_shared.h"
#include "pmsis.h"
#include "wren_port.h"

/* Counters run from reset; core 0 restarts them with the events it reads
 * (the cycles in counter 0). */
void wren_gvsoc_counters_start(void) {
  const uint32_t events = GAP8_PCER_CYCLES | GAP8_PCER_INSTR | GAP8_PCER_LD_STALL |
                          GAP8_PCER_JMP_STALL | GAP8_PCER_IMISS | GAP8_PCER_TCDM_CONT;
  __asm__ volatile(
      "csrw 0x7A1, zero; csrw 0x780, zero; csrw 0x7A0, %0; csrw 0x7A1, 1" ::"r"(events));
}

/* The target's clocks (FC/SoC 250 MHz, cluster 175 MHz) from GVSoC's DCO
 * model (gvsoc_gap/models/pulp/fll/fll_v1_impl.cpp: f(code) = -11.237 -
 * 0.752 code + 0.003674 code^2 MHz): code 489 / 2 = 249.8 MHz, code 432 / 2
 * = 174.8 MHz. Open loop: the model applies a code at once (locking takes
 * reference-clock periods of 30 us). Called by crt0_gvsoc.S before main;
 * WREN_GVSOC_RESET_CLOCKS keeps the reset clocks. */
void wren_gvsoc_clocks(void) {
#ifndef WREN_GVSOC_RESET_CLOCKS
  GAP8_REG(GAP8_FLL_SOC_CONF1) = GAP8_FLL_OPEN_LOOP(489, 1);
  GAP8_REG(GAP8_FLL_CLUSTER_CONF1) = GAP8_FLL_OPEN_LOOP(432, 1);
#endif
}

uint64_t wren_port_cycles(void) {
  uint32_t cycles;
  __asm__ volatile("csrr %0, 0x780" : "=r"(cycles));
  return cycles;
}

const char* wren_port_clock_name(void) {
  return "GVSoC GAP8 cluster cycles: cluster core 0's cycle counter (gap_rev1 "
         "model, " WREN_GVSOC_CLOCKS ")";
}

void wren_port_write(const char* text) {
  while (*text) GAP8_REG(GAP8_STDOUT + (GAP8_FC_CLUSTER_ID << 7)) = (uint8_t)*text++;
}

void wren_port_exit(int code) {
  GAP8_REG(GAP8_CORESTATUS) = 0x80000000u | ((uint32_t)code & 0x7FFFFFFFu);
  for (;;) {
  }
}

/* Preloaded L2 needs no L3 (a per-layer run); a whole-network run gets the
 * HyperRAM from address 0 (hyper_gvsoc.c). */
int wren_port_l3_open(struct pi_device* ram, uint32_t bytes, uint32_t* base) {
  ram->config = 0;
  ram->data = 0;
  *base = 0;
#ifdef WREN_L2_PRELOADED
  (void)bytes;
  return 0;
#else
  if (bytes > GAP8_HYPER_RAM_BYTES / 2) return -1; /* the rows window's tables follow */
  wren_gvsoc_hyper_open();
  return 0;
#endif
}
