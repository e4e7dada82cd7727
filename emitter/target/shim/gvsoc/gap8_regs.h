/* GAP8 (gap_rev1, the AI-deck's chip) registers the bare-metal GVSoC build
 * touches. Addresses and bits are facts from the gap_sdk headers named on
 * each group (paths under gap8/rtos/pulp/archi_pulp/include/archi/ and
 * gap8/rtos/pulp/hal_pulp/include/hal/); no gap_sdk code is used. */
#ifndef WREN_GAP8_REGS_H
#define WREN_GAP8_REGS_H

#include <stdint.h>

#define GAP8_REG(addr) (*(volatile uint32_t*)(uintptr_t)(addr))

/* chips/gap/memory_map.h: L2, the SoC peripherals, the FC's stdout. */
#define GAP8_L2_BASE 0x1C000000u
#define GAP8_APB_SOC 0x1A104000u   /* ARCHI_APB_SOC_CTRL_ADDR */
#define GAP8_STDOUT 0x1A110000u    /* ARCHI_STDOUT_ADDR; + cluster id << 7 + core id << 3 */
#define GAP8_FC_CLUSTER_ID 32u     /* chips/gap/properties.h: ARCHI_FC_CID */
#define GAP8_FC_ICACHE 0x00201400u /* ARCHI_FC_ICACHE_ADDR: write all ones to enable */

/* chips/gap/apb_soc.h and hal/maestro/pmu_v1.h (PMU_BypassT, CHIP_GAP):
 * the cluster's power, clock gate, reset and isolation. */
#define GAP8_CL_ISOLATE (GAP8_APB_SOC + 0x0Cu) /* APB_SOC_CL_ISOLATE_OFFSET */
#define GAP8_CL_BYPASS (GAP8_APB_SOC + 0x70u)  /* APB_SOC_CL_BYPASS_OFFSET */
#define GAP8_CORESTATUS (GAP8_APB_SOC + 0xA0u) /* bit 31: end of the run, low bits: status */
#define GAP8_BYPASS_CL_ON (1u << 3)
#define GAP8_BYPASS_CL_CLOCK_GATE (1u << 10)
#define GAP8_BYPASS_CL_RESET (1u << 13)
#define GAP8_BYPASS_USER0 (1u << 14) /* "cluster on", read by debug tools */

/* memory_map.h (ARCHI_CLUSTER_GLOBAL_ADDR(0), peripherals at +0x200000) and
 * cluster_ctrl/cluster_ctrl_v2.h, hal/icache/icache_ctrl_v2.h. */
#define GAP8_L1_BASE 0x10000000u
#define GAP8_L1_BYTES 0x10000u
#define GAP8_CL_CTRL 0x10200000u
#define GAP8_CL_FETCH_ENABLE (GAP8_CL_CTRL + 0x08u)                  /* one bit per core */
#define GAP8_CL_BOOT_ADDR(core) (GAP8_CL_CTRL + 0x40u + 4u * (core)) /* 256-byte aligned */
#define GAP8_CL_ICACHE_ENABLE 0x10201400u                            /* write all ones */

/* Per-core "demux" peripherals, cluster-local (memory_map.h:
 * ARCHI_DEMUX_PERIPHERALS_OFFSET), event unit eu/eu_v3.h. */
#define GAP8_EU 0x00204000u
#define GAP8_EU_MASK (GAP8_EU + 0x00u)
#define GAP8_EU_MASK_CLEAR (GAP8_EU + 0x04u) /* EU_CORE_MASK_AND: clears the bits written */
#define GAP8_EU_MASK_SET (GAP8_EU + 0x08u)   /* EU_CORE_MASK_OR */
#define GAP8_EU_WAIT (GAP8_EU + 0x38u)       /* load: sleep until a masked event */
#define GAP8_EU_WAIT_CLEAR (GAP8_EU + 0x3Cu) /* load: sleep, then clear the masked events */
#define GAP8_EU_BARRIER0 (GAP8_EU + 0x200u)  /* hardware barrier 0 */
#define GAP8_EU_BARRIER_TRIGGER_MASK (GAP8_EU_BARRIER0 + 0x00u)
#define GAP8_EU_BARRIER_TARGET_MASK (GAP8_EU_BARRIER0 + 0x0Cu)
#define GAP8_EU_BARRIER_WAIT (GAP8_EU_BARRIER0 + 0x1Cu) /* load: arrive, sleep, clear */
#define GAP8_EVENT_DMA (1u << 8)      /* chips/gap/properties.h: ARCHI_CL_EVT_DMA0 */
#define GAP8_EVENT_BARRIER (1u << 16) /* PULP_HW_BAR_EVENT */

/* Cluster DMA, dma/mchan_v6.h and hal/dma/mchan_v6.h: a read of the
 * command register allocates a counter (16; the read stalls while none is
 * free), then command, L1 address, L2 address [, 2-D word] are pushed. */
#define GAP8_MCHAN_CMD (GAP8_EU + 0x400u)
#define GAP8_MCHAN_STATUS (GAP8_EU + 0x404u) /* bit c: counter c busy; write 1 << c frees it */
#define GAP8_MCHAN_COUNTERS 16u
#define GAP8_MCHAN_MAX_BYTES 0xFFFFu  /* PLP_DMA_SIZE_WIDTH 16 */
#define GAP8_MCHAN_2D_MAX 0x7FFFu     /* PLP_DMA_2D_STRIDE/LEN_WIDTH 15 */
#define GAP8_MCHAN_EXT2LOC (1u << 16) /* PLP_DMA_TYPE_BIT */
#define GAP8_MCHAN_INCR (1u << 17)
#define GAP8_MCHAN_2D (1u << 18)
#define GAP8_MCHAN_EVENT (1u << 19)     /* ELE: an event at completion */
#define GAP8_MCHAN_BROADCAST (1u << 21) /* BLE */
#define GAP8_MCHAN_2D_WORD(stride, length) (((uint32_t)(stride) << 16) | (uint32_t)(length))

/* The FLLs, fll/fll_v1.h and memory_map.h (ARCHI_FLL_OFFSET, area 0x10):
 * FLL 0 clocks the SoC (FC, L2, peripherals), FLL 1 the cluster. CONF1 in
 * open loop (mode 0): the output is the DCO's at code `dco`, divided by
 * 2^div. */
#define GAP8_FLL_SOC_CONF1 0x1A100004u
#define GAP8_FLL_CLUSTER_CONF1 0x1A100014u
#define GAP8_FLL_OPEN_LOOP(dco, div) (((uint32_t)(div) << 26) | ((uint32_t)(dco) << 16))

/* riscv/pcer_v1.h: RI5CY performance counters (CSR 0x7A0 event enable,
 * 0x7A1 mode: bit 0 enables; 0x780 + n counter n, 0 = cycles). */
#define GAP8_PCER_CYCLES (1u << 0)
#define GAP8_PCER_INSTR (1u << 1)
#define GAP8_PCER_LD_STALL (1u << 2)
#define GAP8_PCER_JMP_STALL (1u << 3)
#define GAP8_PCER_IMISS (1u << 4)
#define GAP8_PCER_TCDM_CONT (1u << 15)

/* The uDMA (udma/udma_v2.h, chips/gap/memory_map.h ARCHI_UDMA_OFFSET,
 * chips/gap/properties.h ARCHI_UDMA_HYPER_ID): peripheral p's registers at
 * GAP8_UDMA + 128 p, its RX channel at +0x00, TX at +0x10 (SADDR: the L2
 * address, SIZE: bytes, CFG: bit 4 writes start a transfer, reads "a
 * transfer is pending or running" in GVSoC's udma_v2_impl.cpp), its own
 * registers from +0x20. The clock-gating register enables peripheral p
 * with bit p. */
#define GAP8_UDMA 0x1A102000u
#define GAP8_UDMA_CG (GAP8_UDMA + 0x780u) /* UDMA_CONF_OFFSET + UDMA_CONF_CG_OFFSET */
#define GAP8_UDMA_HYPER_ID 3u
#define GAP8_UDMA_HYPER (GAP8_UDMA + (GAP8_UDMA_HYPER_ID << 7))
#define GAP8_UDMA_RX 0x00u
#define GAP8_UDMA_TX 0x10u
#define GAP8_UDMA_SADDR 0x0u
#define GAP8_UDMA_SIZE 0x4u
#define GAP8_UDMA_CFG 0x8u
#define GAP8_UDMA_CFG_EN (1u << 4)    /* UDMA_CHANNEL_CFG_EN; 8-bit, not continuous */
#define GAP8_UDMA_CFG_CLEAR (1u << 5) /* UDMA_CHANNEL_CFG_CLEAR */

/* The HyperBus interface (archi/udma/hyper/udma_hyper_v1.h): EXT_ADDR is
 * the external address of the next transfer; MEM_CFG3 bit 3 (CRT0)
 * selects the device's register space instead of its memory; MEM_CFG4
 * bits 0-7 (MBR1) are the flash's base address >> 24 (REG_MBR1 =
 * 0x01000000): addresses below it select chip select 0, which is the
 * AI-deck's HyperRAM (GVSoC's ai_deck.json: board/devices/ram/cs 0). */
#define GAP8_HYPER_EXT_ADDR (GAP8_UDMA_HYPER + 0x20u)
#define GAP8_HYPER_MEM_CFG3 (GAP8_UDMA_HYPER + 0x34u)
#define GAP8_HYPER_MEM_CFG4 (GAP8_UDMA_HYPER + 0x38u)
#define GAP8_HYPER_MBR1 0x01000000u
#define GAP8_HYPER_RAM_BYTES 0x00800000u /* 8 MB: the AI-deck's S27KS0641 */

#endif
