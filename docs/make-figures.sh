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
# The design-study example (README, "Design studies").
echo "== studies/crater-payload-damping.toml"
rm -rf out/crater-payload-damping
"${CARGO_TARGET_DIR:-target}/release/tumbleweed" study run studies/crater-payload-damping.toml \
  --out out/crater-payload-damping --quiet
for plot in heatmap_not_failed heatmap_harvested_energy scatter_harvested_energy; do
  cp "out/crater-payload-damping/report/$plot.png" "docs/img/study_$plot.png"
done
# The replay page's screenshot: headless Chromium (bash .ci/services-chromium.sh start first)
# opens the crater's replay.html at #t=30 in tests/replay_browser.rs.
echo "== replay (headless chromium)"
TUMBLEWEED_REQUIRE_SERVICES=1 cargo test --release --quiet --test replay_browser replay_page_in_headless_chromium
cp "${CARGO_TARGET_DIR:-target}/ci-artifacts/replay-t30.png" docs/img/replay_crater_t30.png
