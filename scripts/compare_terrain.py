#!/usr/bin/python3
"""Where the fragments came to rest, on flat ground against a DEM (docs/gis.md sec. 5.4).

Usage: scripts/compare_terrain.py ZONE.h5 [ZONE.h5 ...] [--axis x|y | --bearing DEG]

For each zone file, from its ground density of every fragment (/grids/cartesian/density_all,
fragments per m^2 per event): the mean position of the rest points along the axis (local x or
y, metres from the burst), the share that came to rest on the axis's positive side, and the
radius (horizontal, from the burst) within which 99 % of them lie on each side. On a slope
rising along +axis, the rest points move to the negative side: the downhill shift. --bearing
takes the axis as a direction on the map instead, a true bearing (clockwise from true north),
turned to the grid through /site's grid_convergence_deg (docs/gis.md sec. 1).

With --p-hit LEVEL[,LEVEL...] a second table, from the polar hit probability
(/grids/polar/p_hit): for the sectors whose centre lies within 30 degrees of the axis's +
and - directions, the outermost ring centre where p_hit >= LEVEL, and the area of the cells
there that reach it (ring-sector areas): how far a standing target is at risk up and down
the slope.

With --first R, a third table from the per-fragment records (a run with --fragments): of the
fragments whose launch direction is within 60 degrees of the axis's + and - directions, the
weighted share whose first ground contact is within R metres of the burst: the near ground a
slope puts in the spray's way uphill and takes away downhill.
"""
import argparse

import h5py
import numpy as np


def q_radius(d, r, mask, q=0.99):
    w = (d * mask).ravel()
    o = np.argsort(r.ravel())
    c = np.cumsum(w[o])
    return r.ravel()[o][np.searchsorted(c, q * c[-1])]


def p_hit_reach(f, g, level):
    """For the +axis and -axis directions (grid azimuth from +x: g_az and g_az + pi), the outermost
    ring centre with p_hit >= level in the sectors whose centre is within 30 degrees, and the
    area of the ring-sector cells there that reach it."""
    ph = f["grids/polar/p_hit"][()]
    phi = f["grids/polar/phi"][()]
    re = f["grids/polar/r_edges"][()]
    pe = f["grids/polar/phi_edges"][()]
    rc = 0.5 * (re[:-1] + re[1:])
    area = 0.5 * np.outer(re[1:] ** 2 - re[:-1] ** 2, np.diff(pe))
    out = []
    for az in (g, g + np.pi):
        near = np.abs((phi - az + np.pi) % (2 * np.pi) - np.pi) <= np.radians(30.0)
        hit = (ph >= level) & near[None, :]
        rows = np.nonzero(hit.any(axis=1))[0]
        out.append((rc[rows[-1]] if rows.size else 0.0, area[hit].sum()))
    return out


def first_share(g, gaz, radius, bx, by):
    """The weighted share of first impacts within radius of the burst (bx, by), of the
    fragments whose launch direction is within 60 degrees (cosine > 0.5) of the horizontal
    direction at grid azimuth gaz, and of gaz + pi."""
    along = g["dir_x"][()] * np.cos(gaz) + g["dir_y"][()] * np.sin(gaz)
    w = g["weight"][()]
    near = np.hypot(g["first_x"][()] - bx, g["first_y"][()] - by) < radius
    return [w[m & near].sum() / w[m].sum() for m in (along > 0.5, along < -0.5)]


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("zones", nargs="+")
    ap.add_argument("--axis", choices=("x", "y"), default="y")
    ap.add_argument("--bearing", type=float, default=None,
                    help="the axis as a true bearing on the map, degrees (needs /site)")
    ap.add_argument("--p-hit", default=None, metavar="LEVELS",
                    help="comma-separated p_hit levels for the second table")
    ap.add_argument("--first", type=float, default=None, metavar="R",
                    help="share of first impacts within R m, up and down the axis (--fragments)")
    a = ap.parse_args()
    levels = [float(v) for v in a.p_hit.split(",")] if a.p_hit else []
    name = a.axis if a.bearing is None else f"s (bearing {a.bearing:g})"
    reach, first = [], []
    print(f"| zone file | mean {name} [m] | share at {name} > 0 | q99 radius, {name} > 0 [m] "
          f"| q99 radius, {name} < 0 [m] |")
    print("|---|---|---|---|---|")
    for p in a.zones:
        with h5py.File(p, "r") as f:
            d = f["grids/cartesian/density_all"][()]
            # cell centres from the burst (the zone's centre, munition.burst's x, y)
            site = f["site"].attrs if "site" in f else {}
            x = f["grids/cartesian/x"][()] - site.get("burst_x_m", 0.0)
            y = f["grids/cartesian/y"][()] - site.get("burst_y_m", 0.0)
            if a.bearing is None:
                gaz = 0.0 if a.axis == "x" else np.pi / 2
            elif "site" not in f:
                raise SystemExit(f"{p}: --bearing needs a zone file with /site")
            else:  # the grid bearing, then the grid azimuth from +x toward +y
                gaz = np.pi / 2 - np.radians(a.bearing - float(site["grid_convergence_deg"][0]))
            reach.append([p_hit_reach(f, gaz, lv) for lv in levels])
            if a.first is not None:
                if "fragments" not in f:
                    raise SystemExit(f"{p}: --first needs a run with --fragments")
                first.append(first_share(f["fragments"], gaz, a.first, site.get("burst_x_m", 0.0),
                                         site.get("burst_y_m", 0.0)))
        X, Y = np.meshgrid(x, y)
        s = X * np.cos(gaz) + Y * np.sin(gaz)
        r = np.hypot(X, Y)
        w = d.sum()
        print(f"| {p} | {(d * s).sum() / w:.2f} | {d[s > 0].sum() / w:.3f} | "
              f"{q_radius(d, r, s > 0):.1f} | {q_radius(d, r, s < 0):.1f} |")
    if levels:
        print(f"\n| zone file | p_hit >= | {name} > 0: outermost ring [m] | area [m^2] "
              f"| {name} < 0: outermost ring [m] | area [m^2] |")
        print("|---|---|---|---|---|---|")
        for p, rr in zip(a.zones, reach):
            for lv, ((r1, a1), (r2, a2)) in zip(levels, rr):
                print(f"| {p} | {lv:g} | {r1:.0f} | {a1:.0f} | {r2:.0f} | {a2:.0f} |")
    if a.first is not None:
        print(f"\n| zone file | first impact within {a.first:g} m, launched {name} > 0 "
              f"| launched {name} < 0 |")
        print("|---|---|---|")
        for p, (up, down) in zip(a.zones, first):
            print(f"| {p} | {up:.3f} | {down:.3f} |")


if __name__ == "__main__":
    main()
