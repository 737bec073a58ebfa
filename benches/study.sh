#!/usr/bin/env bash
# BENCHMARKS.md, "Design studies": a study's scaling from 1 to 2 jobs, its cost per run against
# the integration alone, and the peak memory of a 10⁵-run study. Run from the repository root
# after `cargo build --release`.
set -euo pipefail
cd "$(dirname "$0")/.."
tw="${CARGO_TARGET_DIR:-target}/release/tumbleweed"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
uptime
# STUDY_RUNS identical runs (default 20 000, about 12 s on one core): the study's fixed costs
# (start, reading, the Parquet footer, the thread pool) are then well under 1 % of its wall
# time, which 2 jobs cannot share. Four rounds, 1 job then 2 in odd rounds and 2 then 1 in even
# ones, so that a burst of load or a drift shows as one odd round rather than shifting every
# figure; each round prints its 2-job speed-up, and the median of the four is the figure.
runs_wanted=${STUDY_RUNS:-20000}
sed "s/^replicates = .*/replicates = $runs_wanted/" studies/bench-crater-runs.toml > "$tmp/study.toml"
speedups=()
for round in 1 2 3 4; do
  order="1 2"
  [ $((round % 2)) -eq 0 ] && order="2 1"
  for jobs in $order; do
    # Wall and CPU seconds of the study (CPU ÷ wall is how many cores it really had: with
    # 2 jobs it is below 2 when other work holds a core, and then the speed-up says nothing).
    /usr/bin/time -f "%e %U %S" -o "$tmp/t" \
      "$tw" study run "$tmp/study.toml" --out "$tmp/j$jobs" --jobs "$jobs" --quiet --no-report >/dev/null
    read -r wall user sys < "$tmp/t"
    cores=$(echo "($user + $sys) / $wall" | bc -l | cut -c1-4)
    eval "wall$jobs=$wall"
    # Mean integration time of a run (the rows' wall_time_s: Simulation stepping and metrics).
    mean=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "wall_time_s") c = i; next }
                    { s += $c; n++ } END { printf "%.6f", s / n }' "$tmp/j$jobs/results.csv")
    runs=$(($(wc -l < "$tmp/j$jobs/results.csv") - 1))
    echo "round=$round jobs=$jobs runs=$runs wall_s=$wall cores_used=$cores load=$(cut -d' ' -f1 /proc/loadavg) per_run_ms=$(echo "1000 * $wall * $jobs / $runs" | bc -l | cut -c1-6) mean_integration_ms=$(echo "1000 * $mean" | bc -l | cut -c1-6)"
    rm -rf "$tmp/j$jobs"
  done
  speedup=$(echo "$wall1 / $wall2" | bc -l | cut -c1-5)
  speedups+=("$speedup")
  echo "round=$round speed-up with 2 jobs: ${speedup}x"
done
echo "speed-up with 2 jobs, median of the rounds: $(printf '%s\n' "${speedups[@]}" | sort -n | awk '{ v[NR] = $1 } END { printf "%.3f", (v[2] + v[3]) / 2 }')x"
/usr/bin/time -v "$tw" study run studies/bench-100k.toml --out "$tmp/big" --jobs 2 --quiet --no-report \
  2> "$tmp/time.txt" >/dev/null
grep -E "Maximum resident set size|Elapsed \(wall clock\)" "$tmp/time.txt"
echo "rows: $(($(wc -l < "$tmp/big/results.csv") - 1)), results.parquet: $(stat -c %s "$tmp/big/results.parquet") bytes"
