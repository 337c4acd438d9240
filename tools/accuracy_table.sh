#!/usr/bin/env bash
# Regenerates the accuracy table of docs/accuracy.md: for each scene and grid N, the method error
# (proposed on N vs reference on N) and the discretisation error (proposed on N vs the reference
# on a grid FINE times finer, the continuous surface's stand-in), plus the image means.
# Usage: tools/accuracy_table.sh [BUILD_DIR] [WIDTH HEIGHT] > table.md   (takes minutes)
set -euo pipefail
build=${1:-build}; w=${2:-160}; h=${3:-120}
fine=${FINE:-512}
grids=${GRIDS:-"32 64 128 256"}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
r="$build/bin/lightshafts-render"; c="$build/bin/lightshafts-compare"
metric() { "$c" "$1" "$2" --json | python3 -c 'import json,sys; d=json.load(sys.stdin); print("%.4f %.4f" % (d["relativeRmse"], d["p99RelativeError"]))'; }
mean() { oiiotool "$1" --printstats | awk '/Stats Avg/ {print ($3+$4+$5)/3}'; }
echo "| scene | N | method rel. RMSE | method p99 | discretisation rel. RMSE | discretisation p99 | mean GPU / mean ref |"
echo "|---|---|---|---|---|---|---|"
for scene in docs/scenes/calm.json docs/scenes/choppy.json docs/scenes/lookup.json; do
  name=$(basename "$scene" .json)
  "$r" -q --scene "$scene" --width "$w" --height "$h" --resolution "$fine" --method reference --out "$out/fine.exr"
  for n in $grids; do
    "$r" -q --scene "$scene" --width "$w" --height "$h" --resolution "$n" --out "$out/g.exr"
    "$r" -q --scene "$scene" --width "$w" --height "$h" --resolution "$n" --method reference --out "$out/ref.exr"
    read -r mr mp <<<"$(metric "$out/g.exr" "$out/ref.exr")"
    read -r dr dp <<<"$(metric "$out/g.exr" "$out/fine.exr")"
    ratio=$(python3 -c "print('%.4f' % ($(mean "$out/g.exr") / $(mean "$out/ref.exr")))")
    echo "| $name | $n | $mr | $mp | $dr | $dp | $ratio |"
  done
done
