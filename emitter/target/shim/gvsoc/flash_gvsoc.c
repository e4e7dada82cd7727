/* A whole-network run's constants from flash (WREN_PORT_LOADS_L2): the
 * program alone fills L2 with the plan's area, so the weights and the input
 * do not travel in the ELF. run_gvsoc.sh puts the host build's l3.bin (the
 * L3 image) and l2-initial.bin (the area's first bytes with the L2
 * constants and the input in place) into the flash's readfs partition; the
 * FC finds them (and tiles.bin, transfers.bin: the plan's rows,
 * rows_gvsoc.c) through gapy's layout (utils/gapy: the flash starts with
 * the partition table's offset; the table, gen_partition/partition: a
 * 32-byte header, then 32-byte entries of magic BA 01, type, subtype,
 * offset, size, 16-byte name, flags; readfs, gen_readfs.py: a 64-bit
 * header size, a file count, then per file its offset in the partition,
 * size, name length and name), copies l3.bin and the rows to the HyperRAM
 * through the area (unused yet) and reads l2-initial.bin into the area. */
#include <string.h>

#include "gvsoc_rows.h"
#include "gvsoc_shared.h"
#include "pmsis.h"
#include "wren_port.h"

#define TABLE_BYTES 1024u /* a header and 31 entries; also the readfs header */
#define BOUNCE_BYTES 0x10000u

static uint8_t table[TABLE_BYTES] __attribute__((aligned(4)));

static uint32_t le32(const uint8_t* p) {
  return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static void flash_read(uint32_t offset, void* l2, uint32_t bytes) {
  wren_gvsoc_hyper_copy(0, GAP8_HYPER_MBR1 + offset, l2, bytes);
}

/* The readfs partition's flash offset, 0 when the table has none. */
static uint32_t readfs_partition(void) {
  uint32_t entries, i;
  flash_read(0, table, 4);
  flash_read(le32(table), table, TABLE_BYTES);
  if (table[0] != 0xBA || table[1] != 0x02) return 0;
  entries = table[3] < 31 ? table[3] : 31;
  for (i = 0; i < entries; ++i) {
    const uint8_t* e = table + 32 + 32 * i;
    if (e[0] == 0xBA && e[1] == 0x01 && memcmp(e + 12, "readfs", 7) == 0) return le32(e + 4);
  }
  return 0;
}

/* File `name`'s flash offset and size in the readfs partition at `part`. */
static int readfs_find(uint32_t part, const char* name, uint32_t* offset, uint32_t* bytes) {
  const uint32_t name_bytes = (uint32_t)strlen(name) + 1;
  uint32_t at = 12, i, count;
  flash_read(part, table, TABLE_BYTES);
  count = le32(table + 8);
  for (i = 0; i < count && at + 12 <= TABLE_BYTES; ++i) {
    const uint32_t length = le32(table + at + 8);
    if (at + 12 + length > TABLE_BYTES) return -1;
    if (length == name_bytes && memcmp(table + at + 12, name, name_bytes) == 0) {
      *offset = part + le32(table + at), *bytes = le32(table + at + 4);
      return 0;
    }
    at += 12 + length;
  }
  return -1;
}

/* File `name` (of `bytes` bytes) from flash to the HyperRAM at `to`,
 * through the L2 area (not in use yet). */
static int file_to_ram(uint32_t part, const char* name, uint32_t bytes, uint8_t* bounce,
                       struct pi_device* ram, uint32_t to) {
  uint32_t at, size, done;
  if (readfs_find(part, name, &at, &size) || size != bytes) return -1;
  for (done = 0; done < size; done += BOUNCE_BYTES) {
    const uint32_t n = size - done < BOUNCE_BYTES ? size - done : BOUNCE_BYTES;
    flash_read(at + done, bounce, n);
    pi_ram_write(ram, to + done, bounce, n);
  }
  return 0;
}

int wren_port_load_l2(uint8_t* l2, struct pi_device* ram, uint32_t l3_base) {
  const uint32_t part = readfs_partition();
  uint32_t l2_at, l2_bytes;
  if (part == 0 || file_to_ram(part, "l3.bin", WREN_L3_BYTES, l2, ram, l3_base) ||
      file_to_ram(part, "tiles.bin", WREN_GVSOC_TILES_BYTES, l2, ram,
                  l3_base + WREN_GVSOC_TILES_L3) ||
      file_to_ram(part, "transfers.bin", WREN_GVSOC_TRANSFERS_BYTES, l2, ram,
                  l3_base + WREN_GVSOC_TRANSFERS_L3) ||
      readfs_find(part, "l2-initial.bin", &l2_at, &l2_bytes) || l2_bytes > WREN_GVSOC_L2_AREA_BYTES)
    return -1;
  flash_read(l2_at, l2, l2_bytes);
  return 0;
}
