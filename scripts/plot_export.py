#!/usr/bin/python3
"""plot_export.py -- a map of `fragzone export`'s output (docs/gis.md sec. 3), read back with GDAL:
p_hit.tif in the site's CRS with the criterion polygons of criteria.gpkg, the burst, the
munition axis (site.bearing_deg, turned to the grid through /site's grid convergence) and true
north. With --hillshade (a relief shading of the site's DEM, `gdaldem hillshade DEM.tif HS.tif`,
in the site's CRS) the map is drawn over it in grey, p_hit half transparent; with --dem, the DEM's
contour lines (every --contour-step metres, labelled) on top (docs/gis.md sec. 3.1).

usage: /usr/bin/python3 scripts/plot_export.py ZONE.h5 EXPORT_DIR -o map.png [--half W]
           [--hillshade HS.tif] [--dem DEM.tif [--contour-step 10]]
"""
import argparse
import math
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402
from osgeo import gdal, ogr, osr  # noqa: E402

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


def read_site_raster(option, path, ref):
    """Band 1 of the raster at path (nodata as NaN) and its extent; refused (exit 2) unless north
    up and in the CRS of ref, the exported p_hit.tif."""
    try:
        ds = gdal.Open(path)
    except RuntimeError as e:
        print(f"plot_export.py: {option} {path}: {e}", file=sys.stderr)
        sys.exit(2)
    a, b = osr.SpatialReference(), osr.SpatialReference()
    b.ImportFromWkt(ref.GetProjection())
    if not ds.GetProjection() or a.ImportFromWkt(ds.GetProjection()) != 0 or not a.IsSame(b):
        print(f"plot_export.py: {option} {path}: not in the site's CRS "
              f"({b.GetAuthorityName(None)}:{b.GetAuthorityCode(None)}); "
              "make it from a DEM in that CRS (gdalwarp -t_srs)", file=sys.stderr)
        sys.exit(2)
    gt = ds.GetGeoTransform()
    if gt[2] != 0 or gt[4] != 0 or gt[1] <= 0 or gt[5] >= 0:
        print(f"plot_export.py: {option} {path}: not north up (geotransform {gt})",
              file=sys.stderr)
        sys.exit(2)
    band = ds.GetRasterBand(1)
    h = band.ReadAsArray().astype(float)
    nd = band.GetNoDataValue()
    if nd is not None:  # gdaldem hillshade writes 0, its nodata, on the edge it cannot shade
        h[h == nd] = np.nan
    ext = [gt[0], gt[0] + gt[1] * ds.RasterXSize, gt[3] + gt[5] * ds.RasterYSize, gt[3]]
    return h, ext


def draw_contours(ax, path, ref, step):
    """The DEM's contour lines every step metres, every fifth labelled."""
    z, ext = read_site_raster("--dem", path, ref)
    nx, ny = z.shape[1], z.shape[0]
    x = ext[0] + (np.arange(nx) + 0.5) * (ext[1] - ext[0]) / nx
    y = ext[3] - (np.arange(ny) + 0.5) * (ext[3] - ext[2]) / ny
    lo, hi = np.nanmin(z), np.nanmax(z)
    if not hi > lo:
        return
    levels = np.arange(np.ceil(lo / step) * step, hi + step / 2, step)
    cs = ax.contour(x, y, z, levels=levels, colors="dimgray", linewidths=0.4, zorder=2)
    major = [lv for lv in levels if abs(lv / (5 * step) - round(lv / (5 * step))) < 1e-9]
    if major:
        ax.clabel(cs, levels=major, fontsize=7, fmt="%.0f m", colors="black")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("zone")
    ap.add_argument("dir")
    ap.add_argument("-o", "--out", required=True)
    ap.add_argument("--half", type=float, default=None,
                    help="half width of the map about the burst, m (default: the q99.9 range)")
    ap.add_argument("--hillshade", default=None,
                    help="a hillshade GeoTIFF in the site's CRS (gdaldem hillshade), drawn in grey")
    ap.add_argument("--dem", default=None, help="the DEM (site.dem): its contour lines")
    ap.add_argument("--contour-step", type=float, default=10.0, help="m (default 10)")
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
    alpha = 1.0
    if a.hillshade:
        h, hext = read_site_raster("--hillshade", a.hillshade, ds)
        ax.imshow(h, extent=hext, origin="upper", cmap="gray", vmin=0, vmax=255,
                  interpolation="bilinear")
        alpha = 0.6
    vm = np.where(v > 0, v, np.nan)
    im = ax.imshow(vm, extent=ext, origin="upper", norm=LogNorm(vmin=1e-5, vmax=1), cmap="YlOrRd",
                   alpha=alpha)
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
            # the HFD region is close to P = 0.01's (p_hit >= A_T / hazard_area = 0.0104 for the
            # 155 mm shell): drawn thicker and above it, P = 0.01 dashed, so both stay visible
            ax.plot(x, y, color=COLOURS.get(name, "k"), lw=1.5 if name == "hfd" else 0.9,
                    ls="--" if name == "p_lethal_0.01" else "-", zorder=4 if name == "hfd" else 3,
                    label=label if k == 0 else None)
    half = half or 500.0
    if a.dem:
        if not a.contour_step > 0:
            print("plot_export.py: --contour-step must be > 0", file=sys.stderr)
            sys.exit(2)
        draw_contours(ax, a.dem, ds, a.contour_step)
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
    ax.legend(loc="upper right", fontsize=7)  # across the axis: the side spray is not there
    ax.set_title(os.path.basename(a.zone) + ": criterion regions and circles on p_hit")
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)


if __name__ == "__main__":
    main()
