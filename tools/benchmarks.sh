#!/usr/bin/env bash
# Reruns every measurement of docs/benchmarks.md with lightshafts-bench and writes the raw results
# (Google Benchmark JSON + the printed tables) to OUT_DIR and the plots to docs/images/.
# Usage: tools/benchmarks.sh [BUILD_DIR] [OUT_DIR]   (about an hour on lavapipe with 2 cores)
# Single steps: STEPS="paper scaling" tools/benchmarks.sh
set -euo pipefail
build=${1:-build}; out=${2:-bench-results}
steps=${STEPS:-"paper scaling pareto"}
mkdir -p "$out" "$out/ref-cache"
b="$build/bin/lightshafts-bench"
export LP_NUM_THREADS=${LP_NUM_THREADS:-2}
for step in $steps; do
  case $step in
  paper)  # the paper's frame: 256^2 grid (131,072 triangles), 640x480; with the trivial shader beside it
    "$b" --resolution 256 --sweep shader=full,trivial --warmup 1 --reps 3 --json "$out/paper.json" | tee "$out/paper.txt" ;;
  scaling)  # cost growth with grid size and with image size
    "$b" --width 320 --height 240 --sweep grid=32,64,128,256,512 --warmup 1 --reps 3 --json "$out/grid.json" \
      --plot docs/images/bench-grid-scaling.png | tee "$out/grid.txt"
    "$b" --resolution 128 --sweep size=160x120,320x240,640x480,1280x720 --warmup 1 --reps 3 --json "$out/size.json" \
      --plot docs/images/bench-size-scaling.png | tee "$out/size.txt" ;;
  pareto)  # error vs time for three scenes against the 512^2 reference
    "$b" --preset default,calm,choppy --width 320 --height 240 --sweep grid=64,128,256 \
      --sweep shape_tolerance=0.25,1,100 --sweep quadrature=closed_form,gauss2 --warmup 1 --reps 3 \
      --accuracy --reference-grid 512 --reference-cache "$out/ref-cache" --json "$out/pareto.json" \
      --plot docs/images/bench-pareto.png | tee "$out/pareto.txt" ;;
  *) echo "unknown step $step (paper, scaling, pareto)" >&2; exit 2 ;;
  esac
done
