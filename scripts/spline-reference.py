#!/usr/bin/env python3
"""Reference values of the interpolating bicubic spline with not-a-knot ends, from SciPy.

Writes runtime/tests/data/scipy_spline.txt, which runtime/tests/terrain_scipy.rs compares the
runtime's spline against (values, first and second derivatives, to 1e-9 relative).

For each grid: deterministic rough heights (a smooth field plus pseudo-random noise), the
spline `scipy.interpolate.RectBivariateSpline(x, y, h, kx=3, ky=3, s=0)`, evaluated at every
node and at random points inside the grid (ends and cell edges included).

Format (whitespace separated, one record per line):
  grid NX NY DX DY
  h H_00 H_10 ... (NX*NY heights, row j from the south, column i from the west: H[j*NX+i])
  p X Y H HX HY HXX HXY HYY   (one line per point)

Run: pip install numpy scipy; python3 scripts/spline-reference.py
"""
import pathlib

import numpy as np
import scipy
from scipy.interpolate import RectBivariateSpline

OUT = pathlib.Path(__file__).resolve().parent.parent / "runtime/tests/data/scipy_spline.txt"


def grid_case(rng, nx, ny, dx, dy, n_points):
    x = np.arange(nx) * dx
    y = np.arange(ny) * dy
    X, Y = np.meshgrid(x, y, indexing="ij")
    h = np.sin(X / 3.0) * np.cos(Y / 2.0) * 4.0 + rng.uniform(-1.0, 1.0, size=(nx, ny))
    spline = RectBivariateSpline(x, y, h, kx=3, ky=3, s=0)
    px = np.concatenate([X.ravel(), rng.uniform(0.0, x[-1], n_points), [0.0, x[-1], x[-1] * 0.5]])
    py = np.concatenate([Y.ravel(), rng.uniform(0.0, y[-1], n_points), [y[-1], 0.0, y[-1]]])
    lines = [f"grid {nx} {ny} {dx!r} {dy!r}"]
    # h[i, j] is at (x_i, y_j); the file lists row j (south to north), column i within it.
    lines.append("h " + " ".join(repr(float(h[i, j])) for j in range(ny) for i in range(nx)))
    derivs = [(0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2)]
    values = [spline.ev(px, py, dx=a, dy=b) for a, b in derivs]
    for k in range(len(px)):
        row = [px[k], py[k]] + [v[k] for v in values]
        lines.append("p " + " ".join(repr(float(v)) for v in row))
    return lines


def main():
    rng = np.random.default_rng(20261216)
    lines = [f"# scipy {scipy.__version__}, numpy {np.__version__}; made by scripts/spline-reference.py"]
    lines += grid_case(rng, 13, 9, 0.7, 1.3, 800)
    lines += grid_case(rng, 4, 5, 2.0, 0.5, 150)
    lines += grid_case(rng, 6, 4, 1.0, 1.0, 150)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text("\n".join(lines) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
