#!/bin/bash
# run_gvsoc.sh ELF [FILE...]: runs a bare-metal GAP8 ELF (linked into L2,
# booted by the ROM from flash) on GVSoC's ai_deck (gap_rev1) target of the
# gap_sdk tree in $GVSOC_SDK, the FILEs in the flash's readfs partition
# (flash_gvsoc.c reads them); prints what the program prints.
set -euo pipefail
elf=$(readlink -f "$1")
shift
readfs=()
for file in "$@"; do readfs+=("--config-opt=**/flash/content/partitions/readfs/files=$(readlink -f "$file")"); done
sdk=${GVSOC_SDK:?GVSOC_SDK: a gap_sdk tree with GVSoC built}
[ -f "$sdk/configs/ai_deck.sh" ] || { echo "error: $sdk has no configs/ai_deck.sh (docs/gvsoc.md)" >&2; exit 3; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The SDK's Python scripts need Debian's python3 and its modules.
export PATH=/usr/bin:$PATH
[ -d "$sdk/pybin" ] && export PATH=$sdk/pybin:$PATH
cd "$sdk"
set +u
source configs/ai_deck.sh > /dev/null 2>&1
set -u
gapy --target=ai_deck --platform=gvsoc --work-dir="$work" "${readfs[@]}" run --image --flash \
  --exec-prepare --exec --binary="$elf"
