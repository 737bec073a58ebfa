#!/bin/sh
# Deterministic cost of the C interface: instructions per fixed RK4 step on the crater (1 ms
# steps, the paper's rover starting at (-40, 40) at 7 rad/s), in double and float, one
# `tw_model_step(model, 1)` call per step as a fixed-rate loop makes them. Counted by callgrind
# as the difference between runs of N and 2N steps, divided by N, so that process start,
# model creation and release cancel. Prints one line per precision.
#
#   sh capi/bench-callgrind.sh [N]      (N = 1000 by default; from the repository root or not)
#
# Uses the static library of the workspace's release build (`cargo build --release
# --workspace --all-targets`, the build `cargo test --workspace --release` makes, so nothing
# is compiled a second time with other features).
set -eu
cd "$(dirname "$0")/.."
n="${1:-1000}"
command -v valgrind >/dev/null || { echo "valgrind is not installed (apt-get install valgrind)" >&2; exit 1; }
CARGO_BUILD_JOBS="${CARGO_BUILD_JOBS:-1}" cargo build --release --workspace --all-targets >&2
lib=target/release/libtumbleweed_capi.a
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
gcc -std=c99 -O2 -Wall -Wextra -Werror -pedantic -I capi/include capi/tests/c/crater.c "$lib" \
  -lm -lpthread -ldl -o "$dir/crater"
count() {
  valgrind --tool=callgrind --callgrind-out-file="$dir/out" "$dir/crater" "$1" "$2" 2>"$dir/log" || {
    cat "$dir/log" >&2
    exit 1
  }
  sed -n 's/.*Collected : \([0-9]*\).*/\1/p' "$dir/log"
}
echo "capi RK4 step, crater, 1 ms: $(valgrind --version), gcc $(gcc -dumpversion), $(rustc --version)"
for p in 64 32; do
  a="$(count "bench$p" "$n")"
  b="$(count "bench$p" "$((2 * n))")"
  echo "f$p: $(((b - a) / n)) instructions per RK4 step ($a for $n steps, $b for $((2 * n)))"
done
