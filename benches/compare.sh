#!/bin/sh
# This crate against the CasADi/SymPy C anchor (../shared/perf-anchor), side by side, in one
# command on one machine: the crate's criterion benches (benches/dynamics.rs), the anchor's own
# script (run.sh: gcc -O3 and -O3 -march=native builds, its harnesses' medians), then both
# sides again the same way — best of many short batches on the anchor's inputs (what an idle
# core does when the machine is shared) and callgrind instruction counts (repeatable under any
# load) — and the ratio table of issue 9 (this crate / anchor's gcc -O3 build).
#
#   sh benches/compare.sh            # from the root of the workspace; about 10 minutes
#
# Environment: TUMBLEWEED_ANCHOR (default ../shared/perf-anchor), COMPARE_QUICK=1 skips the
# criterion benches (run.sh's -march=native build output is still printed: it is run.sh's),
# COMPARE_ROUNDS (default 5) sets how many more alternating rounds of the whole runs to take,
# COMPARE_BIN names an already built compare bench binary (else cargo builds and finds it).
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
ANCHOR=$(cd "${TUMBLEWEED_ANCHOR:-$ROOT/../shared/perf-anchor}" && pwd)
G=$ANCHOR/gen
AB=${TMPDIR:-/tmp}/perf-anchor-build/O3
OUT=$(mktemp -d "${TMPDIR:-/tmp}/tumbleweed-compare.XXXXXX")
trap 'rm -rf "$OUT"' EXIT
cd "$ROOT"

echo "== machine"
date -u '+date: %Y-%m-%d %H:%M UTC'
echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), $(nproc) cores"
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
rustc --version
gcc --version | head -1
valgrind --version

if [ "${COMPARE_QUICK:-0}" != 1 ]; then
  echo "== cargo bench --bench dynamics (criterion)"
  cargo bench --bench dynamics -- --warm-up-time 1 --measurement-time 3 2>&1 |
    grep -E "^(rhs|run)/|time:|best of" || true
fi

echo "== sh $ANCHOR/run.sh"
sh "$ANCHOR/run.sh"

BIN=${COMPARE_BIN:-$(cargo bench --bench compare --no-run 2>&1 | sed -n 's/.*Executable.*(\(.*\))$/\1/p' | tail -1)}
case $BIN in /*) ;; *) BIN=$ROOT/$BIN ;; esac
[ -x "$BIN" ] || { echo "cannot find the compare bench binary" >&2; exit 1; }

echo "== agreement with the anchor's reference right-hand sides"
"$BIN" check crater "$G/states_crater.bin" "$G/rhsref_crater.bin"
"$BIN" check wavefield "$G/states_wavefield.bin" "$G/rhsref_wavefield.bin"

echo "== best of short batches (this crate: 400 batches of 1000 rhs / 5120 kernel calls, 101 runs;"
echo "   anchor: bench_rhs 5 64, bench_surface 65536 64, dopri_driver 101 — min and median)"
{
  "$BIN" time kernel crater
  "$BIN" time kernel wavefield
  "$BIN" time rhs crater "$G/states_crater.bin"
  "$BIN" time rhs wavefield "$G/states_wavefield.bin"
  "$BIN" time trial crater "$G/states_crater.bin"
  "$BIN" time trial wavefield "$G/states_wavefield.bin"
  "$BIN" time run
  "$BIN" time metrics
} | tee "$OUT/ours.txt"
gcc -O3 "$ROOT/benches/compare-chain.c" "$AB/rhsl_crater.o" -o "$OUT/compare-chain" -lm
(cd "$AB" && ./bench_rhs 5 64 && ./bench_surface 65536 64 && ./dopri_driver 101 1) > "$OUT/anchor.txt" 2>&1
grep -E "^(rhsl?_|cas_|sym_)(crater|wavefield) |wall_s|^steps" "$OUT/anchor.txt"

# The whole runs and the right-hand sides in chains (as a step's stages call them: each input
# depends on the last output; benches/compare-chain.c, `compare time chain`), several rounds
# alternating ours and the anchor, so that a burst of load on a shared machine does not land
# on one side only; the table takes the best of all rounds of each.
ROUNDS=${COMPARE_ROUNDS:-5}
echo "== $ROUNDS rounds alternating (best of each): run ours ms, driver ms, ratio; chained rhs ours ns, anchor ns"
r=1
while [ "$r" -le "$ROUNDS" ]; do
  o=$("$BIN" time run)
  a=$(cd "$AB" && ./dopri_driver 101 1 | grep wall_s)
  oc=$("$BIN" time chain crater "$G/states_crater.bin")
  ac=$("$OUT/compare-chain" "$G/states_crater.bin")
  printf '%s\n%s\n' "$o" "$oc" >> "$OUT/ours.txt"
  printf '%s\n%s\n' "$a" "$ac" >> "$OUT/anchor.txt"
  echo "$o $a $oc $ac" | awk -v r="$r" '{ printf "round %d: %.4f %.4f %.2f   %.1f %.1f\n", r, $4, $15 * 1e3, $4 / ($15 * 1e3), $21, $27 }'
  r=$((r + 1))
done

echo "== callgrind instruction counts"
# Collected instructions of one probe function (all its calls) in a run of a program.
collected() { # $1 = toggle pattern, rest = command
  pat=$1; shift
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "--toggle-collect=$pat" "$@" 2>&1 >/dev/null |
    sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
total() { valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" 2>&1 >/dev/null |
  sed -n 's/.*Collected : \([0-9]*\).*/\1/p'; }
{
  echo "ours kernel_crater $(collected '*tw_probe_kernel_crater*' "$BIN" kernel crater 10000) 10000"
  echo "ours kernel_wavefield $(collected '*tw_probe_kernel_wavefield*' "$BIN" kernel wavefield 10000) 10000"
  echo "ours rhs_crater $(collected '*tw_probe_rhs_crater*' "$BIN" rhs crater 1 "$G/states_crater.bin") 200"
  echo "ours rhs_wavefield $(collected '*tw_probe_rhs_wavefield*' "$BIN" rhs wavefield 1 "$G/states_wavefield.bin") 200"
  echo "ours trial_crater $(collected '*tw_probe_trial_crater*' "$BIN" trial crater 1 "$G/states_crater.bin") 200"
  echo "ours trial_wavefield $(collected '*tw_probe_trial_wavefield*' "$BIN" trial wavefield 1 "$G/states_wavefield.bin") 200"
  echo "ours run $(collected '*tw_probe_run_crater*' "$BIN" run 1) 1"
  echo "ours metrics $(collected '*tw_probe_metrics_crater*' "$BIN" metrics 1) 1"
  cd "$AB"
  # bench_surface checks every kernel on its 65536 points, then times NCALL x REPS calls.
  for k in sym_crater cas_crater sym_wavefield cas_wavefield; do
    echo "anchor kernel_${k} $(collected "$k" ./bench_surface 65536 1) 131072"
  done
  # bench_rhs checks every kernel on its 200 states, then times LOOPS x 200 x REPS calls.
  echo "anchor rhs_crater $(collected rhsl_crater ./bench_rhs 1 1) 400"
  echo "anchor rhs_wavefield $(collected rhsl_wavefield ./bench_rhs 1 1) 400"
  # One run = the difference of two and one runs (the setup and the final check cancel).
  echo "anchor run $(($(total ./dopri_driver 2 1) - $(total ./dopri_driver 1 1))) 1"
} > "$OUT/ir.txt"
cat "$OUT/ir.txt"

echo "== ratio table (this crate / anchor gcc -O3; time = best of short batches, Ir = instructions)"
cat "$OUT/ours.txt" "$OUT/anchor.txt" "$OUT/ir.txt" | awk '
  /^time kernel_/ { sub("kernel_", "", $2); tk[$2] = $4 }
  /^time rhs_/ { sub("rhs_", "", $2); tr[$2] = $4 }
  /^time trial_/ { sub("trial_", "", $2); tt[$2] = $4 }
  /^time run / { if (trun == "" || $4 < trun) trun = $4; ev = $8; st = $10 }
  /^time metrics / { tmet = $4 }
  /^time chain_crater / { if (tc == "" || $4 < tc) tc = $4 }
  /^chain rhsl_crater / { if (ac == "" || $4 < ac) ac = $4 }
  /^(cas|sym)_(crater|wavefield) / { ak[$1] = $3 }
  /^rhsl_(crater|wavefield) / { s = $1; sub("rhsl_", "", s); ar[s] = $3 }
  /^wall_s/ { if (arun == "" || $5 * 1e3 < arun) arun = $5 * 1e3 }
  /^steps accepted/ { aev = $7; ast = $3 + $5 }
  /^ours / { io[$2] = $3 / $4 }
  /^anchor / { ia[$2] = $3 / $4 }
  END {
    fmt = "| %-34s | %12s | %-30s | %6s | %9s | %9s | %6s |\n"
    printf fmt, "", "this crate", "anchor, gcc -O3", "ratio", "Ir ours", "Ir anchor", "ratio"
    printf fmt, "---", "---:", "---:", "---:", "---:", "---:", "---:"
    n = split("crater wavefield", S, " ")
    for (i = 1; i <= n; i++) {
      s = S[i]; best = (ak["sym_" s] < ak["cas_" s]) ? "sym_" s : "cas_" s
      ibest = (ia["kernel_sym_" s] < ia["kernel_cas_" s]) ? ia["kernel_sym_" s] : ia["kernel_cas_" s]
      printf fmt, "terrain kernel, " s, sprintf("%.1f ns", tk[s]), sprintf("%s %.1f ns", best, ak[best]),
        sprintf("%.2f", tk[s] / ak[best]), sprintf("%.0f", io["kernel_" s]), sprintf("%.0f", ibest),
        sprintf("%.2f", io["kernel_" s] / ibest)
    }
    for (i = 1; i <= n; i++) {
      s = S[i]
      printf fmt, "right-hand side, " s, sprintf("%.1f ns", tr[s]), sprintf("rhsl_%s %.1f ns", s, ar[s]),
        sprintf("%.2f", tr[s] / ar[s]), sprintf("%.0f", io["rhs_" s]), sprintf("%.0f", ia["rhs_" s]),
        sprintf("%.2f", io["rhs_" s] / ia["rhs_" s])
    }
    for (i = 1; i <= n; i++) {
      s = S[i]
      printf fmt, "— trial stage (no margin), " s, sprintf("%.1f ns", tt[s]), sprintf("rhsl_%s %.1f ns", s, ar[s]),
        sprintf("%.2f", tt[s] / ar[s]), sprintf("%.0f", io["trial_" s]), sprintf("%.0f", ia["rhs_" s]),
        sprintf("%.2f", io["trial_" s] / ia["rhs_" s])
    }
    printf fmt, "60 s crater at 1e-6 (run)", sprintf("%.3f ms", trun), sprintf("driver %.3f ms", arun),
      sprintf("%.2f", trun / arun), sprintf("%.0f", io["run"]), sprintf("%.0f", ia["run"]),
      sprintf("%.2f", io["run"] / ia["run"])
    printf fmt, "— evaluations, steps", ev ", " st, aev ", " ast, sprintf("%.2f", ev / aev), "", "", ""
    printf fmt, "the run with the lean metrics", sprintf("%.3f ms", tmet), sprintf("driver %.3f ms", arun),
      sprintf("%.2f", tmet / arun), sprintf("%.0f", io["metrics"]), sprintf("%.0f", ia["run"]),
      sprintf("%.2f", io["metrics"] / ia["run"])
    printf fmt, "— metrics vs our bare run", sprintf("%.3f ms", tmet), sprintf("(ours bare %.3f ms)", trun),
      sprintf("%.2f", tmet / trun), sprintf("%.0f", io["metrics"]), sprintf("%.0f", io["run"]),
      sprintf("%.2f", io["metrics"] / io["run"])
    # Our steps make 5 trial stages and one last stage (with the curvature margin) each.
    ot = (5 * tt["crater"] + tr["crater"]) / 6; oi = (5 * io["trial_crater"] + io["rhs_crater"]) / 6
    o_t = (trun * 1e6 - ev * ot) / st; a_t = (arun * 1e6 - aev * ar["crater"]) / ast
    o_i = (io["run"] - ev * oi) / st; a_i = (ia["run"] - aev * ia["rhs_crater"]) / ast
    # The anchor run minus its evaluations timed alone can come out negative on a noisy
    # machine (its right-hand side bench slower than the same evaluations inside its driver):
    # then there is no time figure for the overhead, and no verdict.
    ot_ratio = (a_t > 0 ? sprintf("%.2f", o_t / a_t) : "n/a")
    printf fmt, "integrator overhead per step", sprintf("%.0f ns", o_t), sprintf("%.0f ns", a_t),
      ot_ratio, sprintf("%.0f", o_i), sprintf("%.0f", a_i), sprintf("%.2f", o_i / a_i)
    # The same with the evaluations of both sides timed in chains, as the runs make them.
    oc_t = (trun * 1e6 - ev * tc) / st; ac_t = (arun * 1e6 - aev * ac) / ast
    printf fmt, "— evaluations timed in chains", sprintf("%.1f ns", tc), sprintf("rhsl_crater %.1f ns", ac),
      sprintf("%.2f", tc / ac), "", "", ""
    oc_ratio = (ac_t > 0 ? sprintf("%.2f", oc_t / ac_t) : "n/a")
    printf fmt, "integrator overhead per step (chains)", sprintf("%.0f ns", oc_t), sprintf("%.0f ns", ac_t),
      oc_ratio, sprintf("%.0f", o_i), sprintf("%.0f", a_i), sprintf("%.2f", o_i / a_i)
    # Issue 9 goals, each in time and in instructions.
    print ""
    print "== issue 9 goals (ratio to the anchor, gcc -O3; time and instructions)"
    gfmt = "%-44s %-8s time %5.2f %-4s  Ir %5.2f %-4s\n"
    for (i = 1; i <= n; i++) {
      s = S[i]; rt = tr[s] / ar[s]; ri = io["rhs_" s] / ia["rhs_" s]
      printf gfmt, "right-hand side, " s, "<= 0.70", rt, (rt <= 0.7 ? "met" : "not"), ri, (ri <= 0.7 ? "met" : "not")
    }
    rt = trun / arun; ri = io["run"] / ia["run"]
    printf gfmt, "60 s crater run at 1e-6", "<= 0.70", rt, (rt <= 0.7 ? "met" : "not"), ri, (ri <= 0.7 ? "met" : "not")
    # The time verdict takes the evaluations timed in chains (both sides alike, as the runs
    # call them); the isolated batches above can make the overhead of the anchor negative.
    ri = o_i / a_i
    if (ac_t > 0) {
      rt = oc_t / ac_t
      printf gfmt, "integrator overhead per step (chains)", "<= 1.00", rt, (rt <= 1 ? "met" : "not"), ri, (ri <= 1 ? "met" : "not")
    } else {
      printf "%-44s %-8s time   n/a (anchor overhead %.0f ns: not measurable)  Ir %5.2f %-4s\n", "integrator overhead per step (chains)", "<= 1.00", ac_t, ri, (ri <= 1 ? "met" : "not")
    }
  }'
echo "(run = 60 s crater, rtol = atol = 1e-6; ours with projection and the lost-contact event on,"
echo " the driver with neither; overhead per step = (run - evaluations x crater rhs) / steps, our rhs"
echo " taken as 5/6 trial stage + 1/6 with the margin; metrics = Simulation::run_observed, every"
echo " summary metric computed inside the run)"

# Why time and instructions disagree: the straight-line body of one trial-stage right-hand
# side on each side (up to its first return; branches, calls — the one exp each calls — and
# register saves left out), through llvm-mca's model of this machine's core (one call alone:
# "cycles" is its dependency-bound length, "resource bound" what the execution ports alone
# would allow). Skipped without llvm-mca (Debian's llvm package).
cd "$ROOT"
MCA=$(command -v llvm-mca || command -v llvm-mca-14 || true)
if [ -n "$MCA" ]; then
  echo "== llvm-mca $($MCA --version 2>/dev/null | sed -n 's/.*LLVM version \([0-9.]*\).*/\1/p'), -mcpu=${MCA_CPU:-znver3}: one call (instructions, cycles, resource bound)"
  body() { # $1 = object, $2 = function symbol
    objdump -d --no-show-raw-insn "$1" "--disassemble=$2" | awk -F'\t' 'NF >= 2 { print $2 }' |
      sed 's/#.*//; s/<[^>]*>//g' | awk '/^ret/ { exit } { print }' | grep -v -E '^(j|call|nop|push|pop|ud2)'
  }
  for side in "ours $BIN $(nm "$BIN" | sed -n 's/.* \(.*tw_probe_trial_crater.*\)$/\1/p' | head -1)" \
              "anchor $AB/rhsl_crater.o rhsl_crater"; do
    set -- $side
    body "$2" "$3" > "$OUT/$1.s"
    nd=$(grep -c -E '^(div|sqrt)' "$OUT/$1.s" || true)
    "$MCA" "-mcpu=${MCA_CPU:-znver3}" -iterations=1 "$OUT/$1.s" 2>/dev/null |
      awk -v s="$1" -v nd="$nd" '/^Instructions:/ { i = $2 } /^Total Cycles:/ { c = $3 } /^Block RThroughput:/ { b = $3 }
        END { printf "%-6s trial stage: %d instructions (%d divisions and square roots), %d cycles alone (IPC %.2f), resource bound %.0f cycles\n", s, i, nd, c, i / c, b }'
  done
else
  echo "== llvm-mca not found: no latency analysis"
fi
