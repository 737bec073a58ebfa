#!/usr/bin/env bash
# Chromium for tests/replay_browser.rs (and ffmpeg for the MP4 video in tests/replay_view.rs):
# Debian's `chromium` and `ffmpeg` packages and node's
# `playwright-core` (pinned) installed into target/replay-node, which the test finds there.
# Nothing runs between tests (the test launches and closes its own headless browser), so
# `stop` only says so.
set -euo pipefail
cd "$(dirname "$0")/.."
PLAYWRIGHT_VERSION=1.66.0
dir=target/replay-node

case "${1:-}" in
start)
  # Debian packages still missing (the package lists are fetched once, only if needed).
  missing=()
  command -v chromium >/dev/null 2>&1 || missing+=(chromium)
  command -v ffmpeg >/dev/null 2>&1 || missing+=(ffmpeg) # `view --video replay.mp4`
  command -v node >/dev/null 2>&1 || missing+=(nodejs npm)
  if [ "${#missing[@]}" -gt 0 ]; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
  fi
  have=$(node -p "require('./$dir/node_modules/playwright-core/package.json').version" 2>/dev/null || true)
  if [ "$have" != "$PLAYWRIGHT_VERSION" ]; then
    mkdir -p "$dir"
    npm install --prefix "$dir" --no-save --no-audit --no-fund --loglevel=error \
      "playwright-core@$PLAYWRIGHT_VERSION"
  fi
  chromium --version
  ffmpeg -version | sed -n 1p
  echo "playwright-core $PLAYWRIGHT_VERSION in $dir"
  ;;
stop)
  echo "chromium: nothing left running (each test closes its browser)"
  ;;
*)
  echo "usage: $0 start|stop" >&2
  exit 2
  ;;
esac
