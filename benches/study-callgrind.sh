#!/bin/sh
# Issue 7's speed bar in instructions (callgrind, repeatable on a loaded machine): a full 60 s
# crater run inside a study — `tumbleweed study run` with one job, per run: loading the scenario
# with the run's overrides, resolving it, the integration with every metric, the row — against
# one bare integration of the same run (`Simulation::run_to_end`, the compare bench's probe),
# and the run with every metric alone (`Simulation::run_observed`). Bar: ≤ 1.25× the bare run.
#
#   sh benches/study-callgrind.sh     # root of the workspace, after `cargo build --release`
set -eu
cd "$(dirname "$0")/.."
tw=${CARGO_TARGET_DIR:-target}/release/tumbleweed
BIN=${COMPARE_BIN:-$(cargo bench --bench compare --no-run 2>&1 | sed -n 's/.*Executable.*(\(.*\))$/\1/p' | tail -1)}
[ -x "$BIN" ] && [ -x "$tw" ] || { echo "build first: cargo build --release; cargo bench --bench compare --no-run" >&2; exit 1; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/tumbleweed-study-ir.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
runs=20
sed "s/^replicates = .*/replicates = $runs/" studies/bench-crater-runs.toml > "$tmp/study.toml"
collected() { # $1 = toggle pattern, rest = command
  pat=$1; shift
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "--toggle-collect=$pat" "$@" 2>&1 >/dev/null |
    sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
study=$(collected '*StudyRunner as tumbleweed::study::exec::Runner>::run' \
  "$tw" study run "$tmp/study.toml" --out "$tmp/out" --jobs 1 --quiet --no-report)
bare=$(collected '*tw_probe_run_crater*' "$BIN" run 1)
metrics=$(collected '*tw_probe_metrics_crater*' "$BIN" metrics 1)
per_run=$((study / runs))
# Everything a study run costs, not only `Runner::run`: the whole process of a study with
# runs + 1 runs less that of a study with one run (its overrides, its row's cells, the writer's
# share), per run.
whole() { valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" 2>&1 >/dev/null |
  sed -n 's/.*Collected : \([0-9]*\).*/\1/p'; }
sed "s/^replicates = .*/replicates = 1/" studies/bench-crater-runs.toml > "$tmp/one.toml"
sed "s/^replicates = .*/replicates = $((runs + 1))/" studies/bench-crater-runs.toml > "$tmp/more.toml"
w1=$(whole "$tw" study run "$tmp/one.toml" --out "$tmp/o1" --jobs 1 --quiet --no-report)
w2=$(whole "$tw" study run "$tmp/more.toml" --out "$tmp/o2" --jobs 1 --quiet --no-report)
whole_run=$(((w2 - w1) / runs))
echo "bare run (run_to_end): $bare Ir"
echo "run with every metric (run_observed): $metrics Ir = $(echo "$metrics / $bare" | bc -l | cut -c1-5)x"
echo "run inside a study ($runs runs, per run): $per_run Ir = $(echo "$per_run / $bare" | bc -l | cut -c1-5)x"
echo "whole study process per run ($((runs + 1)) runs less 1): $whole_run Ir = $(echo "$whole_run / $bare" | bc -l | cut -c1-5)x"
