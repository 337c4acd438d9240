#!/usr/bin/env bash
# The seed paper's section 4 on this machine (docs/paper-table.md): the default scene, the proposed
# and the conventional method side by side in one run.
#
#   tools/paper_table.sh [BUILD_DIR] [OUT_DIR]
#
# Environment (defaults = the paper's setting where it fits):
#   GRID=256            surface vertices per side (256 x 256 x 2 triangles in the paper)
#   TIME_SIZE=640x480   image size of the timed runs
#   ERROR_SIZE=160x120  image size of the error runs against the CPU reference
#   REPEAT=3            frames per timed run; the median of frames 2..REPEAT is reported
#   SLABS="1 4 16 64 256"   slab counts of the conventional method
#   THREADS=0           reference worker threads (0 = all cores)
#   SCENE=              a scene file instead of the built-in default scene
#
# Writes OUT_DIR/table.tsv (one row per method and slab count: median frame time, CPU prepare,
# GPU frame, raster, pieces (tetrahedra, or the proposed method's sub-volume triangles), relative RMSE and mean ratio against the reference), the images,
# its plot OUT_DIR/table.png (tools/plot.py paper-table) and the raw stderr lines of every run
# (OUT_DIR/log.txt). Needs lightshafts-render, lightshafts-compare (BUILD_DIR/bin), iinfo
# (openimageio-tools) for the image means and, for the plot, python3-matplotlib (PYTHON: the
# python3 that has it, default python3).
set -euo pipefail
BUILD=${1:-build}
OUT=${2:-paper-table-out}
GRID=${GRID:-256}
TIME_SIZE=${TIME_SIZE:-640x480}
ERROR_SIZE=${ERROR_SIZE:-160x120}
REPEAT=${REPEAT:-3}
SLABS=${SLABS:-"1 4 16 64 256"}
THREADS=${THREADS:-0}
SCENE_ARGS=()
[ -n "${SCENE:-}" ] && SCENE_ARGS=(--scene "$SCENE")
R="$BUILD/bin/lightshafts-render"
C="$BUILD/bin/lightshafts-compare"
mkdir -p "$OUT"
LOG="$OUT/log.txt"
: > "$LOG"
tw=${TIME_SIZE%x*} th=${TIME_SIZE#*x} ew=${ERROR_SIZE%x*} eh=${ERROR_SIZE#*x}

# Image mean over all pixels and channels (iinfo --stats prints the per-channel averages).
mean() { iinfo --stats "$1" | awk '/Stats Avg/ { print ($3 + $4 + $5) / 3 }'; }
field() { sed -n "s/.*$1 \([0-9.]*\).*/\1/p" <<<"$2" | head -1; }

echo "== reference at $ERROR_SIZE, grid $GRID" | tee -a "$LOG"
"$R" "${SCENE_ARGS[@]}" --method reference --threads "$THREADS" --resolution "$GRID" --width "$ew" --height "$eh" \
  --out "$OUT/reference.exr" 2>&1 | tr '\r' '\n' | grep -v '^reference: ' | tee -a "$LOG"
refMean=$(mean "$OUT/reference.exr")

printf 'method\tslabs\tframe_ms\tcpu_prepare_ms\tgpu_ms\traster_ms\tpieces\trel_rmse\tmean_ratio\n' > "$OUT/table.tsv"
run() {  # run LABEL SLABS RENDER_ARGS...
  local label=$1 k=$2 tag=$1
  shift 2
  local extra=("$@")
  if [ "$label" = conventional ]; then
    extra+=(--slabs "$k")
    tag="$label-$k"
  fi
  echo "== $tag timed at $TIME_SIZE" | tee -a "$LOG"
  local line
  line=$("$R" "${extra[@]}" --resolution "$GRID" --width "$tw" --height "$th" --repeat "$REPEAT" \
    --png "$OUT/$tag.png" 2>&1 | grep -E '^(proposed|conventional) on' | tee -a "$LOG")
  local frame cpu gpu raster tets
  frame=$(sed -n 's/.*median over [0-9]* frames after the first: frame \([0-9.]*\) ms (CPU prepare \([0-9.]*\), GPU \([0-9.]*\)).*/\1/p' <<<"$line")
  cpu=$(sed -n 's/.*median over [0-9]* frames after the first: frame [0-9.]* ms (CPU prepare \([0-9.]*\), GPU.*/\1/p' <<<"$line")
  gpu=$(sed -n 's/.*median over [0-9]* frames after the first: frame [0-9.]* ms (CPU prepare [0-9.]*, GPU \([0-9.]*\)).*/\1/p' <<<"$line")
  raster=$(field "raster" "$line")
  tets=$(field "tetrahedra" "$line")
  [ -n "$tets" ] || tets=$(field "sub-volume triangles" "$line")
  echo "== $tag at $ERROR_SIZE against the reference" | tee -a "$LOG"
  "$R" "${extra[@]}" --resolution "$GRID" --width "$ew" --height "$eh" --out "$OUT/$tag.exr" 2>&1 | tee -a "$LOG" >/dev/null
  local cmp rmse m
  cmp=$("$C" "$OUT/$tag.exr" "$OUT/reference.exr" | tee -a "$LOG")
  rmse=$(awk '/relative RMSE/ { print $3 }' <<<"$cmp")
  m=$(awk -v a="$(mean "$OUT/$tag.exr")" -v b="$refMean" 'BEGIN { printf "%.4f", a / b }')
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$label" "$k" "$frame" "${cpu:-0}" "$gpu" "$raster" "$tets" "$rmse" "$m" \
    | tee -a "$OUT/table.tsv"
}
run proposed 0 "${SCENE_ARGS[@]}" --method proposed
# The proposed method coarsened to one piece per volume (no splitting at foci or where the rays
# spread): a cheaper point of the proposed method, near the conventional method's error.
"$R" "${SCENE_ARGS[@]}" --print-scene | sed 's/"split_foci": true/"split_foci": false/' > "$OUT/unsplit.json"
run proposed-unsplit 0 --scene "$OUT/unsplit.json" --method proposed --shape-tolerance 100 --focus-tolerance 100
for k in $SLABS; do run conventional "$k" "${SCENE_ARGS[@]}" --method conventional; done
"${PYTHON:-python3}" "$(dirname "$0")/plot.py" paper-table "$OUT/table.tsv" "$OUT/table.png"
echo "wrote $OUT/table.tsv and $OUT/table.png"
