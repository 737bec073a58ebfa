#!/bin/sh
# Terrain models' speed, in one command on one machine (issue 8; BENCHMARKS.md "Terrain
# models"): f + ∇f + H of the Jacksboro and a synthetic spline beside the generated crater
# kernel — criterion, the best of 2000 short batches, and callgrind's instructions per call
# (repeatable under any load) — then loading a 4000 × 4000 float32 GeoTIFF and building the
# spline. TERRAIN_BENCH_HUGE=1 adds 6000 × 15000 (time, spline bytes, peak RSS).
#
#   sh scripts/terrain-bench.sh          # from the root of the workspace
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
echo "== machine"
date -u '+date: %Y-%m-%d %H:%M UTC'
echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), $(nproc) cores"
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
rustc --version

echo "== cargo bench --bench terrain_kernel (criterion, then best of batches)"
cargo bench --bench terrain_kernel -- --warm-up-time 1 --measurement-time 3 2>&1 |
  grep -E "^terrain_kernel|time:" || true

BIN=$(cargo bench --bench terrain_kernel --no-run 2>&1 | sed -n 's/.*Executable.*(\(.*\))$/\1/p' | tail -1)
[ -x "$BIN" ] || { echo "cannot find the terrain_kernel bench binary" >&2; exit 1; }
echo "== callgrind instructions per call (20000 calls each)"
for k in crater jacksboro synthetic; do
  probe=spline; [ "$k" = crater ] && probe=crater
  ir=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null "--toggle-collect=*tw_probe_terrain_$probe*" \
    "$BIN" probe "$k" 20000 2>&1 >/dev/null | sed -n 's/.*Collected : \([0-9]*\).*/\1/p')
  echo "ir $k $ir"
done | awk '{ ir[$2] = $3 / 20000; printf "%-10s %8.1f instructions per call\n", $2, ir[$2] }
  END { printf "ratio: jacksboro / crater %.2f, synthetic / crater %.2f\n", ir["jacksboro"] / ir["crater"], ir["synthetic"] / ir["crater"] }'

echo "== cargo bench --bench terrain_load"
TUMBLEWEED_BENCH_HUGE=${TERRAIN_BENCH_HUGE:-0} cargo bench --bench terrain_load -- --warm-up-time 1 --measurement-time 3 2>&1 |
  grep -E "^terrain_load|time:" || true
