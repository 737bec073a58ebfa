#!/usr/bin/env bash
# Chromium for tests/replay_browser.rs: Debian's `chromium` package and node's
# `playwright-core` (pinned) installed into target/replay-node, which the test finds there.
# Nothing runs between tests (the test launches and closes its own headless browser), so
# `stop` only says so.
set -euo pipefail
cd "$(dirname "$0")/.."
PLAYWRIGHT_VERSION=1.66.0
dir=target/replay-node

case "${1:-}" in
start)
  if ! command -v chromium >/dev/null 2>&1; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends chromium
  fi
  if ! command -v node >/dev/null 2>&1; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends nodejs npm
  fi
  have=$(node -p "require('./$dir/node_modules/playwright-core/package.json').version" 2>/dev/null || true)
  if [ "$have" != "$PLAYWRIGHT_VERSION" ]; then
    mkdir -p "$dir"
    npm install --prefix "$dir" --no-save --no-audit --no-fund --loglevel=error \
      "playwright-core@$PLAYWRIGHT_VERSION"
  fi
  chromium --version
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
