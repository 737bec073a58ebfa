#!/usr/bin/env bash
# The C interface's test compiles a C program: gcc and the C library headers, from Debian's
# packages when missing. Nothing runs in the background, so `stop` has nothing to do.
set -euo pipefail
case "${1:-}" in
  start)
    if ! command -v gcc >/dev/null 2>&1 || ! printf '#include <stdio.h>\n' | gcc -E - >/dev/null 2>&1; then
      SUDO=""
      [ "$(id -u)" -eq 0 ] || SUDO="sudo"
      $SUDO apt-get update
      $SUDO apt-get install -y --no-install-recommends gcc libc6-dev
    fi
    gcc --version | head -1
    ;;
  stop) ;;
  *) echo "usage: $0 start|stop" >&2; exit 2 ;;
esac
