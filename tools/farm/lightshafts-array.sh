#!/usr/bin/env bash
# Renders one chunk of an animated shot per Slurm array task (docs/farm.md).
#
#   sbatch --array=0-(N-1) tools/farm/lightshafts-array.sh SCENE OUTDIR [FRAMES [FPS]] [-- RENDER FLAGS...]
#
#   SCENE   the scene file (JSON; camera.keyframes for a moving camera)
#   OUTDIR  where frame_####.exr go (made if missing; LIGHTSHAFTS_PNG=1 adds frame_####.png)
#   FRAMES  the whole shot's range, A-B[:STEP] (default 1-48); FPS frames per second (default 24)
#   after --: more lightshafts-render flags (e.g. --width 1280 --height 720 --resolution 256)
#
# Task k of the array renders chunk (k - min)/N of FRAMES (`lightshafts-render --chunk`): contiguous
# parts whose frames equal one sequential run bit for bit. Re-running (or a requeued task) skips the
# frames already written (--skip-existing; every frame is written atomically, so a killed task leaves
# no half file). The array must be contiguous with step 1 (--array=0-3, not 0-6:2).
# lightshafts-render: $LIGHTSHAFTS_RENDER, else on PATH, else build/bin under the submit directory.
#SBATCH --job-name=lightshafts
#SBATCH --cpus-per-task=2
#SBATCH --output=lightshafts-%A_%a.out
set -euo pipefail

usage() { echo "usage: sbatch --array=0-(N-1) $0 SCENE OUTDIR [FRAMES [FPS]] [-- FLAGS...]" >&2; exit 2; }
[ $# -ge 2 ] || usage
scene=$1 outdir=$2
shift 2
frames=1-48 fps=24
if [ $# -gt 0 ] && [ "$1" != "--" ]; then frames=$1; shift; fi
if [ $# -gt 0 ] && [ "$1" != "--" ]; then fps=$1; shift; fi
if [ $# -gt 0 ]; then [ "$1" = "--" ] || usage; shift; fi

: "${SLURM_ARRAY_TASK_ID:?not in a Slurm array task: submit with sbatch --array=0-(N-1)}"
min=${SLURM_ARRAY_TASK_MIN:-0}
count=${SLURM_ARRAY_TASK_COUNT:?Slurm did not set SLURM_ARRAY_TASK_COUNT}
chunk=$((SLURM_ARRAY_TASK_ID - min))/$count

render=${LIGHTSHAFTS_RENDER:-$(command -v lightshafts-render || echo "${SLURM_SUBMIT_DIR:-.}/build/bin/lightshafts-render")}
[ -x "$render" ] || { echo "lightshafts-array: lightshafts-render not found at $render (set LIGHTSHAFTS_RENDER)" >&2; exit 2; }

mkdir -p "$outdir"
png=()
[ "${LIGHTSHAFTS_PNG:-0}" = 1 ] && png=(--png "$outdir/frame_####.png")
echo "lightshafts-array: job ${SLURM_ARRAY_JOB_ID:-?} task $SLURM_ARRAY_TASK_ID: frames $frames chunk $chunk on $(hostname)"
exec "$render" --scene "$scene" --frames "$frames" --fps "$fps" --chunk "$chunk" --skip-existing \
  --out "$outdir/frame_####.exr" "${png[@]}" "$@"
