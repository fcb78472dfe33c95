#!/usr/bin/python3
"""Where the fragments came to rest, on flat ground against a DEM (docs/gis.md sec. 5.4).

Usage: scripts/compare_terrain.py ZONE.h5 [ZONE.h5 ...] [--axis x|y]

For each zone file, from its ground density of every fragment (/grids/cartesian/density_all,
fragments per m^2 per event): the mean position of the rest points along the axis (local x or
y, metres from the burst), the share that came to rest on the axis's positive side, and the
radius (horizontal, from the burst) within which 99 % of them lie on each side. On a slope
rising along +axis, the rest points move to the negative side: the downhill shift.
"""
import argparse

import h5py
import numpy as np


def q_radius(d, r, mask, q=0.99):
    w = (d * mask).ravel()
    o = np.argsort(r.ravel())
    c = np.cumsum(w[o])
    return r.ravel()[o][np.searchsorted(c, q * c[-1])]


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("zones", nargs="+")
    ap.add_argument("--axis", choices=("x", "y"), default="y")
    a = ap.parse_args()
    print(f"| zone file | mean {a.axis} [m] | share at {a.axis} > 0 | q99 radius, {a.axis} > 0 [m] "
          f"| q99 radius, {a.axis} < 0 [m] |")
    print("|---|---|---|---|---|")
    for p in a.zones:
        with h5py.File(p, "r") as f:
            d = f["grids/cartesian/density_all"][()]
            # cell centres from the burst (the zone's centre, munition.burst's x, y)
            site = f["site"].attrs if "site" in f else {}
            x = f["grids/cartesian/x"][()] - site.get("burst_x_m", 0.0)
            y = f["grids/cartesian/y"][()] - site.get("burst_y_m", 0.0)
        X, Y = np.meshgrid(x, y)
        s = X if a.axis == "x" else Y
        r = np.hypot(X, Y)
        w = d.sum()
        print(f"| {p} | {(d * s).sum() / w:.2f} | {d[s > 0].sum() / w:.3f} | "
              f"{q_radius(d, r, s > 0):.1f} | {q_radius(d, r, s < 0):.1f} |")


if __name__ == "__main__":
    main()
