/* GAP8 L2 (512 kB at 0x1C000000) holds the code, the tables, the FC stack
 * and the plan's L2 data area; the cluster's tile area, control block and
 * stacks are in L1 at fixed addresses (gvsoc_shared.h). The ROM keeps its
 * boot data in the last 32 kB of L2 (0x1C078000, seen in GVSoC's trace):
 * what the ROM loads must end below; .bss (a whole-network run's area) and
 * the FC stack (the last 2 kB) may lie above. */
OUTPUT_ARCH("riscv")
ENTRY(_start)
MEMORY {
  L2 (rwx) : ORIGIN = 0x1C000000, LENGTH = 510K
  L2_TOP (rw) : ORIGIN = 0x1C07F800, LENGTH = 2K
}
SECTIONS {
  .text : { KEEP(*(.text.start)) . = ALIGN(256); KEEP(*(.text.clboot)) *(.text .text.*) } > L2
  .rodata : { *(.rodata .rodata.* .srodata .srodata.*) } > L2
  .data : { *(.data .data.*) __global_pointer$ = . + 0x800; *(.sdata .sdata.*) } > L2
  .l2_area : { . = ALIGN(64); KEEP(*(.l2_area)) __load_end = .; } > L2
  .bss (NOLOAD) : { . = ALIGN(4); __bss_start = .; *(.sbss .sbss.*) *(.bss .bss.*) *(COMMON) . = ALIGN(4); __bss_end = .; } > L2
  .fc_stack (NOLOAD) : { . = ALIGN(16); . += 2048; __fc_stack_top = .; } > L2_TOP
}
ASSERT(__load_end <= 0x1C078000, "region `L2' overflowed: what the ROM loads must end below its boot data at 0x1C078000")
