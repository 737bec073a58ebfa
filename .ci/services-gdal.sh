#!/usr/bin/env bash
# GDAL's command-line tools for tests/gdal.rs: Debian's `gdal-bin` (gdal_translate), which
# writes the shipped DEM in the layouts and formats GDAL produces (GeoTIFF with each
# compression, tiled, int16/float32/float64; ESRI ASCII grid) for our readers to agree on.
# GDAL is a converter here, not a dependency of the build: nothing is compiled against it,
# so CI still builds the workspace once. Nothing runs between tests, so `stop` only says so.
set -euo pipefail

case "${1:-}" in
start)
  if ! command -v gdal_translate >/dev/null 2>&1; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends gdal-bin
  fi
  gdal_translate --version
  ;;
stop)
  echo "gdal: nothing left running (the test runs gdal_translate and waits for it)"
  ;;
*)
  echo "usage: $0 start|stop" >&2
  exit 2
  ;;
esac
