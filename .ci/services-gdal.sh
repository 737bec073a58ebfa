#!/usr/bin/env bash
# GDAL for the terrain tests, from Debian's packages:
# - `gdal-bin` (gdal_translate) for tests/gdal.rs, which rewrites the shipped DEM in the
#   layouts and formats GDAL produces (GeoTIFF with each compression, tiled, int16/float32/
#   float64; ESRI ASCII grid) for the pure-Rust readers to agree on;
# - `libgdal-dev` (and pkg-config, which gdal-sys finds it with) for the optional in-process
#   `gdal` feature, which .ci/check-terrain builds and tests on its own small crate
#   (tumbleweed-terrain) after the workspace's tests.
# Nothing runs between tests, so `stop` only says so.
set -euo pipefail

case "${1:-}" in
start)
  if ! command -v gdal_translate >/dev/null 2>&1 || ! command -v pkg-config >/dev/null 2>&1 ||
    ! pkg-config --exists gdal; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      gdal-bin libgdal-dev pkg-config
  fi
  gdal_translate --version
  echo "libgdal $(pkg-config --modversion gdal)"
  ;;
stop)
  echo "gdal: nothing left running (the tests run gdal_translate and GDAL in process and wait for them)"
  ;;
*)
  echo "usage: $0 start|stop" >&2
  exit 2
  ;;
esac
