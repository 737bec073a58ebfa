#!/usr/bin/env bash
# The C compiler for capi/tests/c_program.rs: Debian's `gcc`, which compiles
# capi/tests/c/crater.c against the committed (cbindgen-generated) header and the static
# library with -Wall -Wextra -Werror -pedantic. Rust's linker usually brings a `cc` along,
# but not necessarily gcc itself. Nothing runs between tests, so `stop` only says so.
set -euo pipefail

case "${1:-}" in
start)
  if ! command -v gcc >/dev/null 2>&1; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends gcc libc6-dev
  fi
  gcc --version | head -n 1
  ;;
stop)
  echo "capi: nothing left running (the test runs gcc and the C program and waits for them)"
  ;;
*)
  echo "usage: $0 start|stop" >&2
  exit 2
  ;;
esac
