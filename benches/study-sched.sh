#!/usr/bin/env bash
# BENCHMARKS.md, "Design studies": where a 2-job study's wall time goes. `perf stat` gives
# the CPUs used and the task clock with 1 job and with 2; `perf sched` gives, for one 2-job
# study, each thread's run time and each CPU's idle time. A worker that finishes long before
# the other, or a long main thread after the runs, is time that 2 jobs cannot share. Run from
# the repository root after `cargo build --release`; needs `perf` (Debian: linux-perf) and
# the right to trace the scheduler (root, or kernel.perf_event_paranoid ≤ 1).
#
# STUDY_FILE (default studies/bench-crater-runs.toml) with `replicates = STUDY_RUNS` (default
# 5000), as in benches/study.sh. TW=path runs another build of the program, e.g. one made
# from an older commit, for a before-and-after.
set -euo pipefail
cd "$(dirname "$0")/.."
tw="${TW:-${CARGO_TARGET_DIR:-target}/release/tumbleweed}"
if ! command -v perf >/dev/null 2>&1; then
  echo "study-sched.sh: perf is not installed (Debian: apt-get install linux-perf)" >&2
  exit 1
fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
study_file=${STUDY_FILE:-studies/bench-crater-runs.toml}
runs_wanted=${STUDY_RUNS:-5000}
sed "s/^replicates = .*/replicates = $runs_wanted/" "$study_file" > "$tmp/study.toml"
echo "$(uptime)"
echo "study: $study_file with replicates = $runs_wanted; program: $tw"
for jobs in 1 2; do
  perf stat -e task-clock -o "$tmp/stat" \
    "$tw" study run "$tmp/study.toml" --out "$tmp/o" --jobs "$jobs" --quiet --no-report >/dev/null
  rm -rf "$tmp/o"
  clock=$(awk '/task-clock/ { print $1 }' "$tmp/stat")
  cpus=$(awk '/CPUs utilized/ { print $(NF - 2) }' "$tmp/stat")
  wall=$(awk '/seconds time elapsed/ { print $1 }' "$tmp/stat")
  echo "jobs=$jobs task_clock_ms=$clock cpus_used=$cpus wall_s=$wall"
done
perf sched record -q -o "$tmp/sched.data" \
  "$tw" study run "$tmp/study.toml" --out "$tmp/o" --jobs 2 --quiet --no-report >/dev/null 2>&1
echo "one 2-job study, per thread (run time in ms; tw-run-N: the workers, tw-rows: the row"
echo "writer, the bare name: the main thread; a build from before the threads were named shows"
echo "every thread as tumbleweed):"
perf sched timehist -i "$tmp/sched.data" -s 2>/dev/null |
  awk '/Terminated tasks/ { on = 1; next } on && /tw-|tumbleweed/ { printf "  %-34s run_ms=%s\n", $1, $4 }'
perf sched timehist -i "$tmp/sched.data" -s 2>/dev/null |
  awk '/Idle stats/ { on = 1; next } on && /CPU/ { printf "  CPU %s idle_ms=%s\n", $2, $5 } on && /^$/ { exit }'
