#!/usr/bin/env bash
# measure-gvsoc.sh MANIFEST INPUT OUT [XPULP]: compiles the manifest's plan,
# emits it, runs every layer alone on GVSoC's GAP8 (make run-gvsoc-layers
# DUMP=1: each layer on the L2 contents the whole network gives it, its
# weights preloaded in L2), checks every layer's output element by element
# against `wren run --dump`, and writes the measurement OUT (the lines
# `wren report PLAN --measured OUT` reads, after `# key: value` lines:
# commits, date, command). Needs GVSOC_SDK (docs/gvsoc.md) and wren built in
# build/ (or WREN=path). GAP_SDK_COMMIT names the gap_sdk snapshot GVSoC was
# built from. XPULP=0 measures the plain C kernels. COMPILE_ARGS adds wren
# compile options (e.g. "--tiler dory", "--target models/targets/gap8-wren-c.toml").
# WHOLE=1 runs the whole network instead (make run-gvsoc DUMP=1: weights
# staged from the HyperRAM as the plan says, docs/gvsoc.md "L3").
# Exit 0: every layer bit-exact; 8: a layer differs; 2: usage; 3: no GVSoC.
set -euo pipefail
[ $# -ge 3 ] || { echo "usage: $0 MANIFEST INPUT OUT [XPULP=1|0]" >&2; exit 2; }
manifest=$1 input=$2 out=$3 xpulp=${4:-1}
repo=$(cd "$(dirname "$0")/.." && pwd)
wren=${WREN:-$repo/build/tools/wren/wren}
[ -n "${GVSOC_SDK:-}" ] && [ -f "$GVSOC_SDK/configs/ai_deck.sh" ] ||
  { echo "$0: GVSOC_SDK is not a gap_sdk tree with GVSoC built (docs/gvsoc.md)" >&2; exit 3; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# shellcheck disable=SC2086 # COMPILE_ARGS: options, split on purpose
(cd "$repo" && "$wren" compile --manifest "$manifest" ${COMPILE_ARGS:-} -o "$work/plan.wplan" > "$work/compile.txt")
"$wren" emit "$work/plan.wplan" -o "$work/app" --input "$input" > /dev/null
"$wren" run "$work/plan.wplan" --input "$input" --dump "$work/dump" > "$work/run.txt"
if [ "${WHOLE:-0}" = 1 ]; then target=run-gvsoc; else target=run-gvsoc-layers; fi
make -s -C "$work/app" "$target" DUMP=1 XPULP="$xpulp" > "$work/gvsoc.txt"
# Every layer's values against wren run's dump of it.
python3 - "$work/gvsoc.txt" "$work/dump" > "$work/exact.txt" <<'PY' || { cat "$work/exact.txt"; exit 8; }
import re, sys, pathlib
bad = 0
for line in open(sys.argv[1]):
    m = re.match(r"dump (\d+) (\S+) (\d+): ?(.*)", line)
    if not m:
        continue
    i, name, n = int(m[1]), m[2], int(m[3])
    got = [int(v) for v in m[4].split()]
    text = (pathlib.Path(sys.argv[2]) / f"out_layer{i}.txt").read_text().splitlines()
    want = [int(v.strip().rstrip(",")) for v in text[1:] if v.strip()]
    equal = sum(a == b for a, b in zip(got, want))
    ok = equal == len(want) == len(got) == n
    bad += not ok
    print(f"layer {i} {name}: {equal}/{len(want)} elements bit-exact to wren run" + ("" if ok else " MISMATCH"))
sys.exit(1 if bad else 0)
PY
if [ "$target" = run-gvsoc ] && ! cmp -s <(grep -m1 '^outputs:' "$work/gvsoc.txt") <(grep -m1 '^outputs:' "$work/run.txt"); then
  echo "$0: the network's outputs differ from wren run's" >&2
  exit 8
fi
{
  echo "# wren measurement: GVSoC GAP8 cluster, wren's emitted application"
  echo "# plan: $manifest (wren compile --manifest${COMPILE_ARGS:+ $COMPILE_ARGS}), input $(basename "$input")"
  echo "# wren commit: $(git -C "$repo" rev-parse HEAD)$(git -C "$repo" diff --quiet HEAD -- . || echo ' (modified)')"
  echo "# gap_sdk commit: ${GAP_SDK_COMMIT:-unknown} (GVSoC target ai_deck = gap_rev1)"
  echo "# date: $(date -u +%Y-%m-%dT%H:%MZ)"
  echo "# command: ${COMPILE_ARGS:+COMPILE_ARGS='$COMPILE_ARGS' }${WHOLE:+WHOLE=$WHOLE }scripts/measure-gvsoc.sh $manifest $(basename "$input") OUT $xpulp"
  case $xpulp in
    2) echo "# kernels: Xpulp pv.sdotusp.b / pv.sdotsp.b in hardware loops with post-increment loads (XPULP=2)" ;;
    1) echo "# kernels: Xpulp pv.sdotusp.b / pv.sdotsp.b in C loops (XPULP=1)" ;;
    *) echo "# kernels: plain C (XPULP=0)" ;;
  esac
  if [ "$target" = run-gvsoc ]; then
    echo "# mode: whole network: weights, input and rows from flash into the HyperRAM, L3 -> L2 staging by the uDMA as the plan says (its waits included)"
  else
    echo "# mode: per layer: each layer alone, its input and weights preloaded in L2 (L3 -> L2 staging not included)"
  fi
  echo "# bit-exact: $(grep -c 'elements bit-exact' "$work/exact.txt") layers, every element equal to wren run --dump"
  [ "$target" = run-gvsoc ] && echo "# $(grep -m1 '^outputs:' "$work/gvsoc.txt") (equal to wren run's)"
  grep -E '^(layer |clock: |total cycles )' "$work/gvsoc.txt"
} > "$out.tmp"
mv "$out.tmp" "$out"
cat "$work/exact.txt"
"$wren" report "$work/plan.wplan" --measured "$out"
