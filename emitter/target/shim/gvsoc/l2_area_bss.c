/* The plan's L2 data area of a whole-network run: zeros, filled by the FC
 * with the constants and the input (main.c). A run that loads them from
 * flash (flash_gvsoc.c) sizes it to what the plan touches
 * (WREN_GVSOC_L2_AREA_BYTES, from the host build's l2-used). */
#include "gvsoc_shared.h"

uint8_t wren_gvsoc_l2_area[WREN_GVSOC_L2_AREA_BYTES] __attribute__((aligned(64)));
