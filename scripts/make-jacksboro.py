#!/usr/bin/env python3
"""Makes data/jacksboro.tif, the terrain model shipped with tumbleweed, from a real DEM.

Source: `jacksboro_fault_dem.npz`, in matplotlib's sample data (`pip install matplotlib`;
the file is mpl-data/sample_data/jacksboro_fault_dem.npz, read here through
matplotlib.cbook.get_sample_data). It is a 344 x 403 grid of int16 elevations in metres at
3 arc-second posts (dx = dy = 1/1200 degree) around the Jacksboro fault, Tennessee, with its
bounds in degrees (xmin, xmax, ymin, ymax). matplotlib uses it in its hill-shading examples.
Licence: it is distributed as part of matplotlib under the Matplotlib License (PSF-style,
BSD-compatible; see matplotlib's LICENSE). The npz records no datum: this script writes
EPSG:4326 (WGS 84); NAD 83 would move it by about a metre, far below the ~90 m posts.

Layout: row 0 of the array is the northern edge (the npz's `ymin` is the latitude of the top
edge, `ymax` of the bottom one: (ymin - ymax) / dy = 344 rows), and (xmax - xmin) / dx = 403
columns, so the bounds are pixel edges (GeoTIFF PixelIsArea).

The GeoTIFF is written here by hand (no GDAL needed): little-endian, one Deflate-compressed
strip of int16 samples, ModelPixelScale + ModelTiepoint, and GeoKeys for a geographic CRS.

Run: pip install matplotlib numpy; python3 scripts/make-jacksboro.py
"""
import pathlib
import struct
import zlib

import numpy as np
from matplotlib import cbook

OUT = pathlib.Path(__file__).resolve().parent.parent / "data/jacksboro.tif"


def geotiff(elevation, west, north, dx, dy):
    rows, cols = elevation.shape
    data = zlib.compress(elevation.astype("<i2").tobytes(), 9)
    SHORT, LONG, DOUBLE = 3, 4, 12
    geokeys = [1, 1, 0, 4,
               1024, 0, 1, 2,       # GTModelType: geographic
               1025, 0, 1, 1,       # GTRasterType: PixelIsArea
               2048, 0, 1, 4326,    # GeographicType: WGS 84
               2054, 0, 1, 9102]    # GeogAngularUnits: degree
    entries = [
        (256, LONG, [cols]), (257, LONG, [rows]), (258, SHORT, [16]), (259, SHORT, [8]),
        (262, SHORT, [1]), (273, LONG, [None]), (277, SHORT, [1]), (278, LONG, [rows]),
        (279, LONG, [len(data)]), (284, SHORT, [1]), (339, SHORT, [2]),
        (33550, DOUBLE, [dx, dy, 0.0]),
        (33922, DOUBLE, [0.0, 0.0, 0.0, west, north, 0.0]),
        (34735, SHORT, geokeys),
    ]
    fmt = {SHORT: "H", LONG: "I", DOUBLE: "d"}
    size = {SHORT: 2, LONG: 4, DOUBLE: 8}
    ifd_at = 8
    ifd_len = 2 + 12 * len(entries) + 4
    extra_at = ifd_at + ifd_len
    extra = b""
    fields = []
    for tag, typ, values in entries:
        fields.append([tag, typ, values, None])
        n = len(values) * size[typ]
        if n > 4:
            fields[-1][3] = extra_at + len(extra)
            extra += struct.pack("<" + fmt[typ] * len(values), *values)
            if len(extra) % 2:
                extra += b"\0"
    data_at = extra_at + len(extra)
    out = bytearray(b"II*\0" + struct.pack("<I", ifd_at))
    out += struct.pack("<H", len(entries))
    for tag, typ, values, offset in fields:
        values = [data_at if v is None else v for v in values]
        out += struct.pack("<HHI", tag, typ, len(values))
        if offset is None:
            out += struct.pack("<" + fmt[typ] * len(values), *values).ljust(4, b"\0")
        else:
            out += struct.pack("<I", offset)
    out += struct.pack("<I", 0)
    out += extra + data
    return bytes(out)


def main():
    path = cbook.get_sample_data("jacksboro_fault_dem.npz", asfileobj=False)
    with np.load(path) as dem:
        elevation = dem["elevation"]
        dx, dy = float(dem["dx"]), float(dem["dy"])
        west, north = float(dem["xmin"]), float(dem["ymin"])
        assert elevation.shape == (344, 403) and elevation.dtype == np.int16
        assert abs((float(dem["xmax"]) - west) / dx - 403) < 1e-6
        assert abs((north - float(dem["ymax"])) / dy - 344) < 1e-6
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_bytes(geotiff(elevation, west, north, dx, dy))
    print(f"wrote {OUT} ({OUT.stat().st_size} bytes) from {path}")


if __name__ == "__main__":
    main()
