/* Where a whole-network GVSoC run keeps the plan's rows in the HyperRAM:
 * after the L3 image, the tile rows, then the transfer rows, each 64-byte
 * aligned (flash_gvsoc.c writes them, rows_gvsoc.c reads them). */
#ifndef WREN_GVSOC_ROWS_H
#define WREN_GVSOC_ROWS_H

#include "net_config.h"
#include "wren_net.h"

#define WREN_GVSOC_ALIGN64(x) (((x) + 63u) & ~63u)
#define WREN_GVSOC_TILES_L3 WREN_GVSOC_ALIGN64(WREN_L3_BYTES)
#define WREN_GVSOC_TILES_BYTES (WREN_GVSOC_TILE_ROWS * (uint32_t)sizeof(wren_tile_t))
#define WREN_GVSOC_TRANSFERS_L3 (WREN_GVSOC_TILES_L3 + WREN_GVSOC_ALIGN64(WREN_GVSOC_TILES_BYTES))
#define WREN_GVSOC_TRANSFERS_BYTES (WREN_GVSOC_TRANSFER_ROWS * (uint32_t)sizeof(wren_transfer_t))
#define WREN_GVSOC_L3_USED (WREN_GVSOC_TRANSFERS_L3 + WREN_GVSOC_TRANSFERS_BYTES)

#endif
