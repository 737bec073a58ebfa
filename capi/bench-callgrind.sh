#!/bin/sh
# Deterministic cost of the C interface: instructions per fixed RK4 step (four right-hand
# sides, the projection check and the C call) on the crater, in double and float, counted by
# callgrind as the difference between runs of 2000 and 1000 steps (so model creation and
# process start cancel). Prints one line per precision.
set -eu
cd "$(dirname "$0")/.."
cargo build --release -p tumbleweed-capi >&2
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
gcc -std=c99 -O2 -I capi/include capi/tests/c/crater.c target/release/libtumbleweed_capi.a \
  -lm -lpthread -ldl -o "$dir/crater"
count() {
  valgrind --tool=callgrind --callgrind-out-file="$dir/out" "$dir/crater" "$1" "$2" 2>&1 \
    | sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
for p in 64 32; do
  a="$(count "bench$p" 1000)"
  b="$(count "bench$p" 2000)"
  echo "f$p: $(( (b - a) / 1000 )) instructions per RK4 step (crater; $a for 1000 steps, $b for 2000)"
done
