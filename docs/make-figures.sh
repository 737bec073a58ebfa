#!/usr/bin/env bash
# Regenerates the README's figures: runs the paper's scenarios with the release build and
# copies the plots the README shows into docs/img/. The printed reports are what the README quotes.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
for scenario in crater wavefield wavefield-no-annulus; do
  echo "== $scenario"
  "${CARGO_TARGET_DIR:-target}/release/tumbleweed" simulate "$scenario" --out "out/$scenario" --quiet
  for plot in trajectory_3d attitude; do
    cp "out/$scenario/$plot.png" "docs/img/${scenario}_$plot.png"
  done
done
# The replay page's screenshot: headless Chromium (bash .ci/services-chromium.sh start first)
# opens out/…/replay.html of the crater at #t=30 in tests/replay_browser.rs.
echo "== replay (headless chromium)"
TUMBLEWEED_REQUIRE_SERVICES=1 cargo test --release --quiet --test replay_browser replay_page_in_headless_chromium
cp "${CARGO_TARGET_DIR:-target}/ci-artifacts/replay-t30.png" docs/img/replay_crater_t30.png
