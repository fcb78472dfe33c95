#!/bin/sh
# test_plot_export.sh -- the map of `fragzone export`'s output over a DEM's hillshade
# (scripts/plot_export.py --hillshade, --dem; docs/gis.md sec. 3.1), run by `make test`:
#   1. over a hillshade the map is drawn on grey: inside the axes, the share of grey pixels
#      (R = G = B, neither white nor black) is far above the same map's without it;
#   2. a hillshade in another CRS is refused: exit 2, naming the file, and no figure written;
#   3. --dem draws the DEM's contour lines: the map differs from the one without them.
# Usage: FZ_PROG=bin/fragzone FZ_ROOT=. sh tests/test_plot_export.sh
set -u
ROOT=${FZ_ROOT:-$(cd "$(dirname "$0")/.." && pwd)}
PROG=${FZ_PROG:-$ROOT/bin/fragzone}
PY=/usr/bin/python3
fail=0
ok() { echo "ok - $1"; }
bad() {
  echo "not ok - $1"
  fail=1
}
command -v gdaldem >/dev/null 2>&1 || {
  echo "not ok - test_plot_export.sh needs gdaldem: apt-get install gdal-bin"
  exit 1
}

T=$(mktemp -d /tmp/fz_plotexp_XXXXXX)
trap 'rm -rf "$T"' EXIT INT TERM

# the demo on a hill at a site (40 fragments a segment: the figure, not the physics, is tested)
E0=500000
N0=5000000
if $PY "$ROOT/scripts/make_dem.py" "$T/dem.tif" --centre $E0 $N0 --half 500 --height 300 \
  --hill 80 200 -100 100 2>"$T/err" &&
  gdaldem hillshade -q "$T/dem.tif" "$T/hs.tif" 2>>"$T/err" &&
  "$PROG" hazard "$ROOT/configs/demo.cfg" --samples 40 --set "site.origin=[$E0,$N0]" \
    --set 'site.crs="EPSG:32633"' --set "site.dem=\"$T/dem.tif\"" -o "$T/z.h5" 2>>"$T/err" &&
  "$PROG" export "$T/z.h5" --dir "$T/x" >/dev/null 2>>"$T/err" &&
  $PY "$ROOT/scripts/plot_export.py" "$T/z.h5" "$T/x" -o "$T/plain.png" 2>>"$T/err" &&
  $PY "$ROOT/scripts/plot_export.py" "$T/z.h5" "$T/x" -o "$T/hs.png" --hillshade "$T/hs.tif" \
    2>>"$T/err" &&
  $PY "$ROOT/scripts/plot_export.py" "$T/z.h5" "$T/x" -o "$T/dem.png" --hillshade "$T/hs.tif" \
    --dem "$T/dem.tif" 2>>"$T/err"; then
  ok "the maps of a zone on a DEM build, with and without --hillshade and --dem"
else
  cat "$T/err"
  bad "the maps of a zone on a DEM build, with and without --hillshade and --dem"
  exit 1
fi

# 1 and 3. The axes' interior is the central part of the figure (matplotlib's default margins
# leave it between 20 % and 70 % of the width, 20 % and 80 % of the height here). Without a
# hillshade the demo's sparse zone leaves most of it white; the hillshade of a hill on flat ground
# is grey nearly everywhere (gdaldem's flat-ground shade is 181 of 255). Measured: 0 % grey
# without, 95 % with; the threshold of 30 % is far from both.
$PY - "$T/plain.png" "$T/hs.png" "$T/dem.png" <<'EOF' || fail=1
import sys
import matplotlib.image as mpimg
import numpy as np


def grey_share(path):
    img = mpimg.imread(path)[..., :3]
    h, w = img.shape[:2]
    c = img[int(0.2 * h):int(0.8 * h), int(0.2 * w):int(0.7 * w)]
    grey = (np.ptp(c, axis=2) < 1e-3) & (c[..., 0] > 0.2) & (c[..., 0] < 0.9)
    return float(grey.mean())


plain, hs = grey_share(sys.argv[1]), grey_share(sys.argv[2])
bad = 0
if plain < 0.05 and hs > 0.30:
    print(f"ok - over a hillshade the map is on grey ({100 * hs:.0f} % of the axes, "
          f"{100 * plain:.0f} % without)")
else:
    print(f"not ok - over a hillshade the map is on grey: {100 * hs:.1f} % with, "
          f"{100 * plain:.1f} % without")
    bad = 1
a, b = mpimg.imread(sys.argv[2]), mpimg.imread(sys.argv[3])
if a.shape == b.shape and np.abs(a - b).max() > 0.1:
    print("ok - --dem draws the contour lines")
else:
    print("not ok - --dem draws the contour lines: the map is unchanged")
    bad = 1
sys.exit(bad)
EOF

# 2. a hillshade in EPSG:32634 (the same numbers, another zone) is refused before anything is drawn
$PY "$ROOT/scripts/make_dem.py" "$T/dem34.tif" --crs EPSG:32634 --centre $E0 $N0 --half 500 \
  --height 300 --hill 80 200 -100 100 && gdaldem hillshade -q "$T/dem34.tif" "$T/hs34.tif"
$PY "$ROOT/scripts/plot_export.py" "$T/z.h5" "$T/x" -o "$T/no.png" --hillshade "$T/hs34.tif" \
  2>"$T/err34"
rc=$?
if [ $rc = 2 ] && [ ! -e "$T/no.png" ] && grep -q "hs34.tif: not in the site's CRS" "$T/err34"; then
  ok "a hillshade in another CRS is refused (exit 2, named, no figure)"
else
  cat "$T/err34"
  bad "a hillshade in another CRS is refused (exit 2, named, no figure; exit $rc)"
fi
exit $fail
