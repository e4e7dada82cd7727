#!/usr/bin/env bash
# One command from a fresh Debian 12 machine to a verified, compiled and
# explained PULP-Dronet plan: installs the dependencies, builds wren, then
# verifies NEMO's PULP-Dronet against DORY's golden activations, compiles it
# for GAP8 and prints the cycle report (plot in out/); then quantizes the
# trained PULP-Dronet v2 the seed paper flew (models/pulp-dronet.toml) and
# runs its plan on a real camera frame with the ToF frame nearest in time.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"

data=${WREN_DATA_DIR:-../shared}
if [ ! -d "$data/models/nemo-dronet" ]; then
  echo "quickstart: reference data not found in $data: fetch it with scripts/fetch-data.sh $data (or set WREN_DATA_DIR)" >&2
  exit 3
fi
wren=build/tools/wren/wren
mkdir -p out
nemo=$data/models/nemo-dronet
set -x
$wren verify "$nemo/model_int.onnx" --input "$nemo/input.txt" --golden "$nemo"
$wren compile --manifest models/nemo-dronet.toml -o out/nemo-dronet.wplan
$wren report out/nemo-dronet.wplan --plot out/nemo-dronet.png
flight=$data/data/flights/O0
frame=$(ls "$flight/images" | sort -n | sed -n 100p)
$wren compile --manifest models/pulp-dronet.toml -o out/pulp-dronet.wplan -q
$wren run out/pulp-dronet.wplan --input "$flight/images/$frame" --tof "$flight/state_ToF.csv" \
  --time-ms "${frame%.jpeg}" --format text
