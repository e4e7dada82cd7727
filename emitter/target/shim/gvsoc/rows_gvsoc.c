/* The rows window of a whole-network GVSoC run (WREN_ROWS_WINDOW,
 * wren_net.h): PULP-Dronet's tile and transfer tables (50-62 kB) do not fit
 * in L2 next to the plan's area, so they wait in the HyperRAM after the L3
 * image (flash_gvsoc.c puts them there) and cluster core 0 reads the rows a
 * layer needs into L2 before it starts, outside its cycle count. The sizes
 * come from the host build (gvsoc_l3_build.h). */
#include "gvsoc_rows.h"
#include "pmsis.h"
#include "wren_net.h"

static wren_tile_t window_tiles[WREN_GVSOC_WINDOW_TILES];
static wren_transfer_t window_transfers[WREN_GVSOC_WINDOW_TRANSFERS];
wren_rows_window_t wren_rows_window = {0, 0, window_tiles, window_transfers};

static uint32_t transfer_block(int layer) {
  return layer < WREN_NUM_LAYERS ? wren_row_bases[layer].transfer : WREN_GVSOC_TRANSFER_ROWS;
}

static void read_rows(struct pi_device* ram, uint32_t from, void* to, uint32_t bytes) {
  pi_cl_ram_req_t req;
  if (bytes == 0) return;
  pi_cl_ram_read(ram, from, to, bytes, &req);
  pi_cl_ram_read_wait(&req);
}

void wren_rows_window_load(struct pi_device* ram, uint32_t l3_base, int layer) {
  const uint32_t tile = wren_row_bases[layer].tile;
  const uint32_t tile_end =
      layer + 1 < WREN_NUM_LAYERS ? wren_row_bases[layer + 1].tile : WREN_GVSOC_TILE_ROWS;
  const uint32_t transfer = transfer_block(layer);
  const uint32_t transfer_end = transfer_block(layer + 2);
  read_rows(ram, l3_base + WREN_GVSOC_TILES_L3 + tile * (uint32_t)sizeof(wren_tile_t), window_tiles,
            (tile_end - tile) * (uint32_t)sizeof(wren_tile_t));
  read_rows(ram, l3_base + WREN_GVSOC_TRANSFERS_L3 + transfer * (uint32_t)sizeof(wren_transfer_t),
            window_transfers, (transfer_end - transfer) * (uint32_t)sizeof(wren_transfer_t));
  wren_rows_window.tile_base = tile, wren_rows_window.transfer_base = transfer;
}
