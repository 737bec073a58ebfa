#!/bin/sh
# Issue 7's speed bar, side by side in one command on one machine: a full 60 s crater run
# inside a study (`tumbleweed study run`, one job, every metric) against
#   - one bare integration of the same run (`Simulation::run_to_end`, the compare bench's probe:
#     `studies/bench-crater-runs.toml` turns the at-rest rule off so that the runs are the same,
#     which the step and evaluation counts below confirm), and
#   - the perf anchor's C driver (`sh ../shared/perf-anchor/run.sh`, its gcc -O3 build),
# in time and in instructions (callgrind, repeatable on a loaded machine). Bar: ≤ 1.25× both.
#
# A study run's time is the difference of two studies, ROUNDS times: (wall of K runs − wall of
# one run) / (K − 1), so the process start and the study's setup cancel and what is left is the
# cost of a run in a study — loading it, the integration with every metric, its row, its share
# of writing results.parquet and results.csv. In each round the bare run and the run with every
# metric alone are timed over K runs too (`compare time run|metrics K`): the bar compares like
# with like, the mean of K runs in a study against the mean of K bare runs of the same round
# (the lowest and the median round of each). A mean over K runs takes in this VM's slow spells,
# which the best single run of the bench leaves out, so a mean is never set against a best. The
# best and median single runs of the bench are printed beside it.
#
#   sh benches/study-bar.sh      # from the workspace root, after `cargo build --release`; ~5 min
#
# Environment: TUMBLEWEED_ANCHOR (default ../shared/perf-anchor), STUDY_BAR_RUNS (K, 1000),
# STUDY_BAR_ROUNDS (3), STUDY_BAR_SKIP_ANCHOR_BUILD=1 reuses an anchor already built by run.sh.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
ANCHOR=$(cd "${TUMBLEWEED_ANCHOR:-$ROOT/../shared/perf-anchor}" && pwd)
AB=${TMPDIR:-/tmp}/perf-anchor-build/O3
cd "$ROOT"
tw=${CARGO_TARGET_DIR:-target}/release/tumbleweed
BIN=${COMPARE_BIN:-$(cargo bench --bench compare --no-run 2>&1 | sed -n 's/.*Executable.*(\(.*\))$/\1/p' | tail -1)}
[ -x "$BIN" ] && [ -x "$tw" ] || { echo "build first: cargo build --release; cargo bench --bench compare --no-run" >&2; exit 1; }
K=${STUDY_BAR_RUNS:-1000}
ROUNDS=${STUDY_BAR_ROUNDS:-5}
OUT=$(mktemp -d "${TMPDIR:-/tmp}/tumbleweed-study-bar.XXXXXX")
trap 'rm -rf "$OUT"' EXIT

echo "== machine"
date -u '+date: %Y-%m-%d %H:%M UTC'
echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), $(nproc) cores"
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "main at: $(git rev-parse --short HEAD 2>/dev/null || echo '?')"

if [ "${STUDY_BAR_SKIP_ANCHOR_BUILD:-0}" != 1 ]; then
  echo "== sh $ANCHOR/run.sh"
  sh "$ANCHOR/run.sh"
fi
[ -x "$AB/dopri_driver" ] || { echo "no anchor driver in $AB: run $ANCHOR/run.sh" >&2; exit 1; }

echo "== time (load average: $(cut -d' ' -f1-3 /proc/loadavg))"
# The C driver: median and best of 101 runs (the same count as ours).
(cd "$AB" && ./dopri_driver 101 1) > "$OUT/driver.txt" 2>&1
grep -E "wall_s|^steps" "$OUT/driver.txt"
studies() { # $1 = runs: wall seconds of one study with that many runs, one job
  sed -e "s/^replicates = .*/replicates = $1/" studies/bench-crater-runs.toml > "$OUT/s$1.toml"
  start=$(date +%s.%N)
  "$tw" study run "$OUT/s$1.toml" --out "$OUT/o$1" --jobs 1 --quiet --no-report >/dev/null
  end=$(date +%s.%N)
  echo "$end - $start" | bc -l
}
: > "$OUT/study.txt"
: > "$OUT/rows.txt"
round=1
while [ "$round" -le "$ROUNDS" ]; do
  "$BIN" time run "$K" | tee -a "$OUT/ours.txt"
  "$BIN" time metrics "$K" | tee -a "$OUT/ours.txt"
  w1=$(studies 1)
  w2=$(studies "$K")
  per=$(echo "1000 * ($w2 - $w1) / ($K - 1)" | bc -l)
  echo "study round $round: 1 run $w1 s, $K runs $w2 s: per_run_ms $(printf '%.4f' "$per")"
  echo "$per" >> "$OUT/study.txt"
  [ "$round" = 1 ] && awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
    NR == 2 { print "study run: finish " $c["finish"] ", steps accepted " $c["steps_accepted"] ", evaluations " $c["evaluations"] }' \
    "$OUT/o$K/results.csv"
  # The rows' own integration times (wall_time_s: the run with every metric inside the study).
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "wall_time_s") c = i; next } { print 1000 * $c }' \
    "$OUT/o$K/results.csv" >> "$OUT/rows.txt"
  rm -rf "$OUT/o1" "$OUT/o$K"
  round=$((round + 1))
done

echo "== instructions (callgrind)"
COMPARE_BIN=$BIN sh benches/study-callgrind.sh | tee "$OUT/ir.txt"
total() { valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" 2>&1 >/dev/null |
  sed -n 's/.*Collected : \([0-9]*\).*/\1/p'; }
# One driver run = the difference of two runs and one (the setup and the final check cancel).
driver_ir=$(cd "$AB" && echo $(($(total ./dopri_driver 2 1) - $(total ./dopri_driver 1 1))))
echo "anchor C driver, one run: $driver_ir Ir"

echo "== the bar (≤ 1.25x): a study run against the bare run and against the C driver"
sort -n "$OUT/study.txt" > "$OUT/study.sorted"
sort -n "$OUT/rows.txt" > "$OUT/rows.sorted"
awk -v driver_ir="$driver_ir" -v rounds="$ROUNDS" -v K="$K" '
  FILENAME ~ /ours/ && /^time run / { n++; rb[n] = $4; rm[n] = $6; ra[n] = $12 }
  FILENAME ~ /ours/ && /^time metrics / { m++; mb[m] = $4; mm[m] = $6; ma[m] = $12 }
  FILENAME ~ /driver/ && /^wall_s/ { dmed = $3 * 1e3; dmin = $5 * 1e3 }
  FILENAME ~ /study.sorted/ { s++; st[s] = $1 }
  FILENAME ~ /rows.sorted/ { r++; rw[r] = $1 }
  FILENAME ~ /ir/ && /^bare run/ { ib = $(NF - 1) }
  FILENAME ~ /ir/ && /^run with every metric/ { im = $(NF - 3) }
  FILENAME ~ /ir/ && /^run inside a study/ { is = $(NF - 3) }
  FILENAME ~ /ir/ && /^whole study process/ { iw = $(NF - 3) }
  function med(a, k,   i, j, t, b) { for (i = 1; i <= k; i++) b[i] = a[i]
    for (i = 1; i <= k; i++) for (j = i + 1; j <= k; j++) if (b[j] < b[i]) { t = b[i]; b[i] = b[j]; b[j] = t }
    return b[int((k + 1) / 2)] }
  function lo(a, k,   i, v) { v = a[1]; for (i = 2; i <= k; i++) if (a[i] < v) v = a[i]; return v }
  END {
    bare_b = lo(rb, n); bare_m = med(rm, n); met_b = lo(mb, m); met_m = med(mm, m)
    bare_a = lo(ra, n); bare_am = med(ra, n); met_a = lo(ma, m); met_am = med(ma, m)
    st_b = st[1]; st_m = st[int((s + 1) / 2)]
    afmt = "| %-44s | %14s | %14s |\n"
    printf "the bar, like with like: per-run mean of %d runs, lowest and median of %d rounds\n", K, rounds
    printf afmt, "", "lowest mean", "median mean"
    printf afmt, "---", "---:", "---:"
    printf afmt, "bare run, Simulation::run_to_end", sprintf("%.4f ms", bare_a), sprintf("%.4f ms", bare_am)
    printf afmt, "run with every metric, run_observed", sprintf("%.4f ms", met_a), sprintf("%.4f ms", met_am)
    printf afmt, "a run inside a study", sprintf("%.4f ms", st_b), sprintf("%.4f ms", st_m)
    printf afmt, "metrics / bare", sprintf("%.3fx", met_a / bare_a), sprintf("%.3fx", met_am / bare_am)
    printf afmt, "**study run / bare run**", sprintf("%.3fx", st_b / bare_a), sprintf("%.3fx", st_m / bare_am)
    printf "in instructions, the whole study process per run: %d Ir = %.3fx the bare run\n", iw, iw / ib
    printf "\nsingle runs (the bench: best and median of %d; a study run: its per-run means as above)\n", K
    fmt = "| %-44s | %10s | %10s | %10s |\n"
    printf fmt, "", "best", "median", "Ir"
    printf fmt, "---", "---:", "---:", "---:"
    printf fmt, "bare run, Simulation::run_to_end", sprintf("%.4f ms", bare_b), sprintf("%.4f ms", bare_m), ib
    printf fmt, "run with every metric, run_observed", sprintf("%.4f ms", met_b), sprintf("%.4f ms", met_m), im
    printf fmt, "a run inside a study (per run)", sprintf("%.4f ms", st_b), sprintf("%.4f ms", st_m), is
    printf fmt, "  its integration (rows: wall_time_s)", sprintf("%.4f ms", rw[1]), sprintf("%.4f ms", rw[int((r + 1) / 2)]), ""
    printf fmt, "anchor C driver (gcc -O3)", sprintf("%.4f ms", dmin), sprintf("%.4f ms", dmed), driver_ir
    printf fmt, "metrics / bare", sprintf("%.3fx", met_b / bare_b), sprintf("%.3fx", met_m / bare_m), sprintf("%.3fx", im / ib)
    printf fmt, "**study run / bare run**", sprintf("%.3fx", st_b / bare_b), sprintf("%.3fx", st_m / bare_m), sprintf("%.3fx", is / ib)
    printf fmt, "**study run / C driver**", sprintf("%.3fx", st_b / dmin), sprintf("%.3fx", st_m / dmed), sprintf("%.3fx", is / driver_ir)
    printf fmt, "  rows wall_time_s / bare run", sprintf("%.3fx", rw[1] / bare_b), sprintf("%.3fx", rw[int((r + 1) / 2)] / bare_m), ""
    printf fmt, "  rows wall_time_s / C driver", sprintf("%.3fx", rw[1] / dmin), sprintf("%.3fx", rw[int((r + 1) / 2)] / dmed), ""
    printf "(best: for a study run the lowest of %d per-run means, for its rows the fastest of\n", rounds
    printf " %d rows, for the others the best single run of %d; median: the median of the same)\n", r, K
  }' "$OUT/ours.txt" "$OUT/driver.txt" "$OUT/study.sorted" "$OUT/rows.sorted" "$OUT/ir.txt"
