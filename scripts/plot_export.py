#!/usr/bin/python3
"""plot_export.py -- a map of `fragzone export`'s output (docs/gis.md sec. 3), read back with GDAL:
p_hit.tif in the site's CRS with the criterion polygons of criteria.gpkg, the burst, the
munition axis (site.bearing_deg, turned to the grid through /site's grid convergence) and true
north.

usage: /usr/bin/python3 scripts/plot_export.py ZONE.h5 EXPORT_DIR -o map.png [--half W]
"""
import argparse
import math
import os

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402
from osgeo import gdal, ogr  # noqa: E402

gdal.UseExceptions()
ogr.UseExceptions()

COLOURS = {"hfd": "black", "hfd_target": "tab:purple", "hfd_ground": "tab:brown",
           "p_lethal_0.5": "tab:red", "p_lethal_0.01": "tab:orange",
           "range_q99": "tab:blue", "range_q999": "tab:cyan", "max_range": "tab:gray"}


def rings(geom):
    """The rings of a (Multi)Polygon as arrays of x, y."""
    out = []
    for i in range(geom.GetGeometryCount()):
        g = geom.GetGeometryRef(i)
        if g.GetGeometryType() in (ogr.wkbPolygon, ogr.wkbPolygon25D):
            out += rings(g)
        else:
            pts = np.array(g.GetPoints())
            out.append((pts[:, 0], pts[:, 1]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("zone")
    ap.add_argument("dir")
    ap.add_argument("-o", "--out", required=True)
    ap.add_argument("--half", type=float, default=None,
                    help="half width of the map about the burst, m (default: the q99.9 range)")
    a = ap.parse_args()
    with h5py.File(a.zone, "r") as f:
        s = f["site"].attrs
        e0, n0 = float(s["easting_m"][0]), float(s["northing_m"][0])
        conv, bearing = float(s["grid_convergence_deg"][0]), float(s["bearing_deg"][0])
        crs = s["crs"].decode() if isinstance(s["crs"], bytes) else str(s["crs"])
    ds = gdal.Open(os.path.join(a.dir, "p_hit.tif"))
    gt = ds.GetGeoTransform()
    v = ds.GetRasterBand(1).ReadAsArray()
    ext = [gt[0], gt[0] + gt[1] * ds.RasterXSize, gt[3] + gt[5] * ds.RasterYSize, gt[3]]
    fig, ax = plt.subplots(figsize=(8, 7.5))
    vm = np.where(v > 0, v, np.nan)
    im = ax.imshow(vm, extent=ext, origin="upper", norm=LogNorm(vmin=1e-5, vmax=1), cmap="YlOrRd")
    fig.colorbar(im, ax=ax, shrink=0.8, label="P(hazardous hit), p_hit.tif")
    vec = ogr.Open(os.path.join(a.dir, "criteria.gpkg"))
    lay = vec.GetLayer(0)
    half = a.half
    for feat in lay:
        name, geom = feat.GetField("name"), feat.GetGeometryRef()
        if name == "range_q999" and half is None:
            half = 1.15 * feat.GetField("value")
        if geom is None:
            continue
        val, se = feat.GetField("value"), feat.GetField("se")
        label = name if val is None else f"{name}: {val:.0f} m" + ("" if se is None else f" +- {se:.0f}")
        for k, (x, y) in enumerate(rings(geom)):
            ax.plot(x, y, color=COLOURS.get(name, "k"), lw=0.9, label=label if k == 0 else None)
    half = half or 500.0
    ax.plot([e0], [n0], "k+", ms=12, mew=2)
    g = math.radians(bearing - conv)  # the grid bearing of the munition axis
    L = 0.35 * half
    ax.annotate("", xy=(e0 + L * math.sin(g), n0 + L * math.cos(g)), xytext=(e0, n0),
                arrowprops=dict(arrowstyle="->", lw=2, color="navy"))
    ax.text(e0 + 1.05 * L * math.sin(g), n0 + 1.05 * L * math.cos(g),
            f"axis {bearing:g} deg true", color="navy")
    tn = math.radians(-conv)  # true north's grid bearing
    xs, ys = e0 - 0.85 * half, n0 + 0.55 * half
    ax.annotate("", xy=(xs + 0.25 * half * math.sin(tn), ys + 0.25 * half * math.cos(tn)),
                xytext=(xs, ys), arrowprops=dict(arrowstyle="->", lw=1.5, color="k"))
    ax.text(xs, ys + 0.28 * half, f"true N\n(grid N {conv:+.2f} deg)", ha="center", fontsize=8)
    ax.set_xlim(e0 - half, e0 + half)
    ax.set_ylim(n0 - half, n0 + half)
    ax.set_aspect("equal")
    ax.set_xlabel(f"easting, m ({crs})")
    ax.set_ylabel("northing, m")
    ax.ticklabel_format(useOffset=False, style="plain")
    ax.legend(loc="lower right", fontsize=7)
    ax.set_title(os.path.basename(a.zone) + ": criterion regions and circles on p_hit")
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)


if __name__ == "__main__":
    main()
