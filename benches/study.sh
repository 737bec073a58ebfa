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
# STUDY_FILE (default studies/bench-crater-runs.toml: identical full 60 s crater runs, five
# columns) with `replicates = STUDY_RUNS` (default 5000: 5000 runs, about 3 s on one core); for
# a study with every metric and runs of different lengths,
# `STUDY_FILE=studies/crater-payload-damping.toml STUDY_RUNS=160` (42 design points × 160 =
# 6720 runs). The study's fixed costs (start, reading, the thread pool: a few ms) are then
# under 1 % of its wall time, which 2 jobs cannot share. STUDY_ROUNDS rounds (default 12), 1
# job then 2 in odd rounds and 2 then 1 in even ones; each round prints its 2-job speed-up, and
# the median of the rounds is the figure. Short rounds, many of them: this VM's speed swings
# by 10–40 % over seconds (the same 1-job study of 1000 runs took 0.53–0.78 ms a run in
# consecutive tries), so a long round's two sides often see different spells; the median of
# many short rounds is the estimate that such spells move least.
study_file=${STUDY_FILE:-studies/bench-crater-runs.toml}
runs_wanted=${STUDY_RUNS:-5000}
rounds=${STUDY_ROUNDS:-12}
echo "study: $study_file with replicates = $runs_wanted"
sed "s/^replicates = .*/replicates = $runs_wanted/" "$study_file" > "$tmp/study.toml"
# The machine's reference, in the same rounds: two independent 1-job studies of half the
# runs each, started together, against the 1-job study of all of them — what 2 cores give two
# runs that share nothing (no pool, no writer, no rows). It is not a strict ceiling (it starts
# twice and waits for the slower half), but a 2-job speed-up below 2 that it shares is the
# VM's (its cores slow each other: frequency, shared caches, the host), not the study's.
sed "s/^replicates = .*/replicates = $((runs_wanted / 2))/" "$study_file" > "$tmp/half.toml"
median() { sort -n | awk '{ v[NR] = $1 } END { printf "%.3f", (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
speedups=()
references=()
for round in $(seq 1 "$rounds"); do
  order="1 pair 2"
  [ $((round % 2)) -eq 0 ] && order="2 pair 1"
  for jobs in $order; do
    if [ "$jobs" = pair ]; then
      start=$(date +%s.%N)
      "$tw" study run "$tmp/half.toml" --out "$tmp/ha" --jobs 1 --quiet --no-report >/dev/null &
      "$tw" study run "$tmp/half.toml" --out "$tmp/hb" --jobs 1 --quiet --no-report >/dev/null
      wait
      wallpair=$(echo "$(date +%s.%N) - $start" | bc -l | cut -c1-6)
      echo "round=$round two 1-job studies of half the runs side by side: wall_s=$wallpair"
      rm -rf "$tmp/ha" "$tmp/hb"
      continue
    fi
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
  reference=$(echo "$wall1 / $wallpair" | bc -l | cut -c1-5)
  speedups+=("$speedup")
  references+=("$reference")
  echo "round=$round speed-up with 2 jobs: ${speedup}x (two independent halves: ${reference}x)"
done
echo "speed-up with 2 jobs, median of the rounds: $(printf '%s\n' "${speedups[@]}" | median)x"
echo "two independent 1-job studies of half the runs (the machine's reference), median of the rounds: $(printf '%s\n' "${references[@]}" | median)x"
/usr/bin/time -v "$tw" study run studies/bench-100k.toml --out "$tmp/big" --jobs 2 --quiet --no-report \
  2> "$tmp/time.txt" >/dev/null
grep -E "Maximum resident set size|Elapsed \(wall clock\)" "$tmp/time.txt"
echo "rows: $(($(wc -l < "$tmp/big/results.csv") - 1)), results.parquet: $(stat -c %s "$tmp/big/results.parquet") bytes"
