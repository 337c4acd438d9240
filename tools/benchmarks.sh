#!/usr/bin/env bash
# Reruns every measurement of docs/benchmarks.md with lightshafts-bench and writes the raw results
# (Google Benchmark JSON + the printed tables) to OUT_DIR, the figures' data to docs/data/ and the
# figures (tools/plot.py, python3-matplotlib) to docs/images/.
# Usage: tools/benchmarks.sh [BUILD_DIR] [OUT_DIR]   (about 75 minutes on lavapipe with 2 cores, the row step's CPU references included)
# Single steps: STEPS="paper scaling" tools/benchmarks.sh; STEPS=figures redraws the figures from
# docs/data without measuring. PYTHON: the python3 with matplotlib (default python3).
set -euo pipefail
build=${1:-build}; out=${2:-bench-results}
steps=${STEPS:-"paper scaling pareto lod lodpaper attenuation rowstep rowrefine batches figures"}
mkdir -p "$out" "$out/ref-cache"
b="$build/bin/lightshafts-bench"
plot() { "${PYTHON:-python3}" tools/plot.py "$@"; }
export LP_NUM_THREADS=${LP_NUM_THREADS:-2}
for step in $steps; do
  case $step in
  paper)  # the paper's frame: 256^2 grid (131,072 triangles), 640x480; with the trivial shader beside it
    "$b" --resolution 256 --sweep shader=full,trivial --warmup 1 --reps 3 --json "$out/paper.json" | tee "$out/paper.txt" ;;
  scaling)  # cost growth with grid size and with image size
    "$b" --width 320 --height 240 --sweep grid=32,64,128,256,512 --warmup 1 --reps 3 --json "$out/grid.json" | tee "$out/grid.txt"
    "$b" --resolution 128 --sweep size=160x120,320x240,640x480,1280x720 --warmup 1 --reps 3 --json "$out/size.json" \
      | tee "$out/size.txt"
    cp "$out/grid.json" docs/data/bench-grid.json
    cp "$out/size.json" docs/data/bench-size.json ;;
  pareto)  # error vs time for three scenes against a reference on a 2x finer grid
    "$b" --preset default,calm,choppy --width 240 --height 180 --sweep grid=32,64,128 \
      --sweep shape_tolerance=0.5,100 --sweep quadrature=closed_form,gauss2 --warmup 1 --reps 2 \
      --accuracy --reference-grid 256 --reference-cache "$out/ref-cache" --json "$out/pareto.json" | tee "$out/pareto.txt"
    cp "$out/pareto.json" docs/data/bench-pareto.json ;;
  lod)  # what each simplification costs: the level of detail of waves per scene, against full detail and the reference
    "$b" --preset default,calm,choppy,lookup,far --width 320 --height 240 --sweep lod_pixels=0,16,32,64 --warmup 1 --reps 2 \
      --crossings --accuracy --reference-cache "$out/ref-cache" --json "$out/lod.json" | tee "$out/lod.txt"
    cp "$out/lod.json" docs/data/bench-lod.json ;;
  lodpaper)  # the paper's frame by level of detail, and the tetrahedra beside it (issue: >= 5x)
    "$b" --resolution 256 --sweep lod_pixels=0,16,32,64 --warmup 1 --reps 2 --crossings --json "$out/lod-paper.json" \
      | tee "$out/lod-paper.txt"
    "$b" --resolution 256 --warmup 1 --reps 2 --compare decomposition=tetrahedra lod_pixels=32 \
      --json "$out/lod-compare.json" | tee "$out/lod-compare.txt" ;;
  attenuation)  # the level of detail's attenuation: the paper frame (table, Pareto data) and per scene
    "$b" --resolution 256 --sweep lod_pixels=0,16,32,48 --sweep lod_attenuation=0,1,2 --warmup 1 --reps 2 --accuracy \
      --reference-cache "$out/ref-cache" --json "$out/lod-attenuation.json" | tee "$out/lod-attenuation.txt"
    cp "$out/lod-attenuation.json" docs/data/bench-lod-attenuation.json
    "$b" --resolution 256 --sweep lod_pixels=0,12,16,20,24 --sweep lod_attenuation=1.25,1.5,1.75 --warmup 1 --reps 2 \
      --accuracy --reference-cache "$out/ref-cache" | tee "$out/lod-attenuation-fine.txt"
    "$b" --preset default,calm,choppy,lookup,far --width 320 --height 240 --sweep lod_pixels=0,16 --sweep lod_attenuation=0,1,2 \
      --warmup 1 --reps 2 --crossings --accuracy --reference-cache "$out/ref-cache" | tee "$out/lod-attenuation-scenes.txt" ;;
  rowstep)  # the row step's interpolation alone: the default and the paper frame (lod_pixels x shafts_row_step), per scene at 640x480
    "$b" --sweep lod_pixels=0,16,32 --sweep shafts_row_step=1,2,3,4 --sweep shafts_row_tolerance=0 --warmup 1 --reps 2 --accuracy \
      --reference-cache "$out/ref-cache" --json "$out/row-step.json" | tee "$out/row-step.txt"
    "$b" --resolution 256 --sweep lod_pixels=0,16,24,32 --sweep shafts_row_step=1,2,4 --sweep shafts_row_tolerance=0 --warmup 1 --reps 2 \
      --accuracy --reference-cache "$out/ref-cache" --json "$out/row-step-paper.json" | tee "$out/row-step-paper.txt"
    "$b" --preset calm,choppy,lookup,far --sweep shafts_row_step=1,2,4 --sweep shafts_row_tolerance=0 --warmup 1 --reps 2 --crossings --accuracy \
      --reference-cache "$out/ref-cache" --json "$out/row-step-scenes.json" | tee "$out/row-step-scenes.txt"
    cp "$out/row-step.json" docs/data/bench-row-step.json
    cp "$out/row-step-paper.json" docs/data/bench-row-step-paper.json
    cp "$out/row-step-scenes.json" docs/data/bench-row-step-scenes.json ;;
  rowrefine)  # the row step's refinement (shafts_row_tolerance) on the five scenes at 640x480
    "$b" --preset default,calm,choppy,lookup,far --sweep shafts_row_step=1,2,4 --sweep shafts_row_tolerance=0,0.02 --warmup 1 --reps 1 \
      --accuracy --reference-cache "$out/ref-cache" --json "$out/row-refine-scenes.json" | tee "$out/row-refine-scenes.txt"
    cp "$out/row-refine-scenes.json" docs/data/bench-row-refine-scenes.json ;;
  batches)  # the cost of splitting the paper-size frame into more batches (interleaved A/B)
    "$b" --resolution 256 --warmup 1 --reps 3 --compare vertex_budget=128 vertex_budget=32 \
      --json "$out/batches.json" | tee "$out/batches.txt" ;;
  figures)  # every plot of docs/images, from docs/data (paper-table.tsv: tools/paper_table.sh's table)
    plot scaling docs/data/bench-grid.json docs/images/bench-grid-scaling.png \
      --title "GPU time against the surface grid N (default scene, 320 × 240)"
    plot scaling docs/data/bench-size.json docs/images/bench-size-scaling.png \
      --title "GPU time against the image size (default scene, 128² grid)"
    plot pareto docs/data/bench-pareto.json docs/images/bench-pareto.png \
      --title "Error against frame time (240 × 180, reference on a 256² grid)"
    plot pareto docs/data/bench-lod.json docs/images/bench-lod-pareto.png --against first \
      --title "Level of detail of waves: error against full detail and frame time (320 × 240; labels: lod_pixels)"
    plot pareto docs/data/bench-lod-attenuation.json docs/images/bench-lod-attenuation-pareto.png --against first \
      --title "Paper frame (256², 640 × 480): lod_pixels × lod_attenuation"
    plot pareto docs/data/bench-row-step-paper.json docs/images/bench-row-step-pareto.png --against first \
      --title "Paper frame (256², 640 × 480): lod_pixels × shafts_row_step"
    plot paper-table docs/data/paper-table.tsv docs/images/paper-table.png \
      --title "The conventional method (K slabs) against the proposed method (default scene, 256² grid)" ;;
  *) echo "unknown step $step (paper, scaling, pareto, lod, lodpaper, attenuation, rowstep, rowrefine, batches, figures)" >&2; exit 2 ;;
  esac
done
