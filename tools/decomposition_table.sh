#!/usr/bin/env bash
# The waves table of docs/accuracy.md ("The two decompositions against the reference"): for each
# scene and grid N, the proposed method with render.decomposition = volumes and = tetrahedra
# against the CPU reference on the same grid (the method's error): relative RMSE over pixels, over
# 8x8-pixel blocks, and the image mean's ratio.
# Usage: tools/decomposition_table.sh [BUILD_DIR] [WIDTH HEIGHT] > table.md   (takes about 15 minutes)
set -euo pipefail
build=${1:-build}; w=${2:-160}; h=${3:-120}
grids=${GRIDS:-"64 128 256"}
scenes=${SCENES:-"default docs/scenes/calm.json docs/scenes/choppy.json docs/scenes/lookup.json"}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
r="$build/bin/lightshafts-render"; c="$build/bin/lightshafts-compare"
# relative RMSE, 8x8-block relative RMSE, mean ratio (lightshafts-compare --json)
metric() {
  "$c" "$1" "$2" --json --block 8 | python3 -c 'import json,sys; d=json.load(sys.stdin); print("%.4f %.4f %.4f" % (d["relativeRmse"], d["blockRelativeRmse"], d["meanA"] / d["meanB"]))'
}
echo "| scene | N | volumes rel. RMSE | volumes 8×8 blocks | volumes mean / ref | tetrahedra rel. RMSE | tetrahedra 8×8 blocks | tetrahedra mean / ref |"
echo "|---|---|---|---|---|---|---|---|"
for scene in $scenes; do
  if [[ $scene == default ]]; then name=default; args=(); else name=$(basename "$scene" .json); args=(--scene "$scene"); fi
  for n in $grids; do
    common=("${args[@]}" --width "$w" --height "$h" --resolution "$n" -q)
    "$r" "${common[@]}" --method reference --out "$out/ref.exr"
    "$r" "${common[@]}" --decomposition volumes --out "$out/v.exr"
    "$r" "${common[@]}" --decomposition tetrahedra --out "$out/t.exr"
    read -r vr vb vm <<<"$(metric "$out/v.exr" "$out/ref.exr")"
    read -r tr tb tm <<<"$(metric "$out/t.exr" "$out/ref.exr")"
    echo "| $name | $n | $vr | $vb | $vm | $tr | $tb | $tm |"
  done
done
