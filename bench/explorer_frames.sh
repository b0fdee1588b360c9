#!/usr/bin/env bash
# Explorer frame times per preset and view (docs/benchmarks.md, "Explorer
# in three dimensions (issue 15)").
#
#   bench/explorer_frames.sh                    # from the repository root
#   FRAMES=300 bench/explorer_frames.sh         # frames per run (default 120)
#   PRESETS="bishop-focused lytro-illum" VIEWS="lattice 3d" bench/explorer_frames.sh
#   ZOOM=1.8 VIEWS=lattice bench/explorer_frames.sh   # the first fit magnified (--zoom)
#   SECTION=row:40 VIEWS="layout phase-space" bench/explorer_frames.sh   # a section (--section)
#
# Runs `eca-viz --benchmark $FRAMES --preset P --view V` (headless, the
# window's renderer options, the main lens animating) for each preset and
# view, and prints one markdown table row each: the mean and p99 frame time,
# the CPU part of a frame (the egui pass with the model update, tessellation
# and the renderer's CPU work: `cpu_mean_ms`, `cpu_p99_ms`), the wait for the
# renderer (`gpu_wait_mean_ms`) and the blank frame (the renderer's floor),
# then the ratio of each view's CPU part to the first preset's.
#
# It makes a RELEASE build (`cargo build --release -p eca-viz`); it is a
# manual benchmark and is not run in CI. Needs a wgpu adapter (a software one
# is fine: see the README).
set -euo pipefail

cd "$(dirname "$0")/.."
FRAMES=${FRAMES:-120}
PRESETS=${PRESETS:-"bishop-focused lytro-illum"}
VIEWS=${VIEWS:-"layout phase-space plots lattice 3d"}
BIN=target/release/eca-viz
cargo build --release -q -p eca-viz

field() { sed -n "s/.* $1=\([^ ]*\).*/\1/p"; }

declare -A base
echo "| preset | view | mean | p99 | CPU part mean | CPU part p99 | wait for the renderer | blank frame | CPU vs first preset |"
echo "|---|---|---|---|---|---|---|---|---|"
first=""
for p in $PRESETS; do
    [ -z "$first" ] && first=$p
    for v in $VIEWS; do
        line=$("$BIN" --preset "$p" --view "$v" --benchmark "$FRAMES" ${ZOOM:+--zoom "$ZOOM"} ${SECTION:+--section "$SECTION"} | tail -n 1)
        cpu=$(field cpu_mean_ms <<<"$line")
        ratio="—"
        if [ "$p" = "$first" ]; then
            base[$v]=$cpu
        elif [ -n "${base[$v]:-}" ]; then
            ratio=$(awk -v a="$cpu" -v b="${base[$v]}" 'BEGIN { printf "%.2f×", a / b }')
        fi
        echo "| $p | $v | $(field mean_ms <<<"$line") ms | $(field p99_ms <<<"$line") ms | $cpu ms | $(field cpu_p99_ms <<<"$line") ms | $(field gpu_wait_mean_ms <<<"$line") ms | $(field blank_frame_mean_ms <<<"$line") ms | $ratio |"
    done
done
