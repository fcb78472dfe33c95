#!/usr/bin/python3
"""make_dem.py -- a small synthetic DEM (GeoTIFF) for the terrain tests and docs (docs/gis.md
sec. 5): a plane of height H + sx (E - E0) + sy (N - N0) in a projected CRS, north up, square
pixels, optionally with a nodata hole, without a CRS, or a hill (a Gaussian bump) on the plane.

    scripts/make_dem.py OUT.tif --crs EPSG:32633 --centre E0 N0 --half 600 --pixel 10 \\
        --height 312 --slope 0.2 0 [--hill H SIGMA DE DN] [--nodata-at DE DN] [--no-crs]

The slope is dz/dE, dz/dN (0.2 0: rising 1 in 5 to the east). The raster spans E0 +- half and
N0 +- half; heights are sampled at the pixel centres. Made by GDAL's Python bindings
(Debian's python3-gdal).
"""
import argparse

import numpy as np
from osgeo import gdal, osr


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("out")
    p.add_argument("--crs", default="EPSG:32633")
    p.add_argument("--centre", nargs=2, type=float, required=True, metavar=("E0", "N0"))
    p.add_argument("--half", type=float, default=600.0)
    p.add_argument("--pixel", type=float, default=10.0)
    p.add_argument("--height", type=float, default=0.0)
    p.add_argument("--slope", nargs=2, type=float, default=(0.0, 0.0), metavar=("SX", "SY"))
    p.add_argument("--hill", nargs=4, type=float, metavar=("H", "SIGMA", "DE", "DN"))
    p.add_argument("--nodata-at", nargs=2, type=float, metavar=("DE", "DN"))
    p.add_argument("--no-crs", action="store_true")
    a = p.parse_args()
    e0, n0 = a.centre
    n = int(round(2 * a.half / a.pixel))
    west, north = e0 - a.half, n0 + a.half
    de = west + (np.arange(n) + 0.5) * a.pixel - e0  # pixel centres, east of E0
    dn = north - (np.arange(n) + 0.5) * a.pixel - n0  # rows north to south
    DE, DN = np.meshgrid(de, dn)
    z = a.height + a.slope[0] * DE + a.slope[1] * DN
    if a.hill:
        h, s, he, hn = a.hill
        z += h * np.exp(-((DE - he) ** 2 + (DN - hn) ** 2) / (2 * s * s))
    nodata = -9999.0
    if a.nodata_at:
        i = int((a.nodata_at[0] + a.half) // a.pixel)
        j = int((a.half - a.nodata_at[1]) // a.pixel)
        z[j, i] = nodata
    ds = gdal.GetDriverByName("GTiff").Create(a.out, n, n, 1, gdal.GDT_Float64,
                                              ["COMPRESS=DEFLATE", "PREDICTOR=3"])
    ds.SetGeoTransform((west, a.pixel, 0.0, north, 0.0, -a.pixel))
    if not a.no_crs:
        srs = osr.SpatialReference()
        srs.SetFromUserInput(a.crs)
        ds.SetProjection(srs.ExportToWkt())
    b = ds.GetRasterBand(1)
    b.SetNoDataValue(nodata)
    b.WriteArray(z)
    b.SetDescription("ground height")
    b.SetUnitType("m")
    ds = None


if __name__ == "__main__":
    main()
