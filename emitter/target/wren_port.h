/* What the emitted application needs besides PMSIS, one implementation per
 * build: shim/port_host.c (host), shim/port_rv32.c (QEMU virt),
 * gap8/port_gap8.c (GAP SDK). A new back end (e.g. a bare-metal GVSoC
 * build) is a pmsis.h implementation plus these functions. */
#ifndef WREN_PORT_H
#define WREN_PORT_H

#include <stdint.h>

struct pi_device;

/* The counter per-layer figures are read from, and what it counts. */
uint64_t wren_port_cycles(void);
const char* wren_port_clock_name(void);

/* Text to the console (stdout, the UART, the GAP8 printf). */
void wren_port_write(const char* text);

/* Ends the application with `code` (0: success). */
void wren_port_exit(int code);

/* Opens the external RAM holding the L3 image of `bytes` bytes; *base is
 * the address of its first byte for pi_cl_ram_read. 0 on success. */
int wren_port_l3_open(struct pi_device* ram, uint32_t bytes, uint32_t* base);

/* With WREN_PORT_LOADS_L2 (a build whose weights and input do not travel
 * in the program: shim/gvsoc/flash_gvsoc.c), the port puts the constants
 * and the input into L2 and the L3 image into the RAM. 0 on success. */
int wren_port_load_l2(uint8_t* l2, struct pi_device* ram, uint32_t l3_base);

#endif
