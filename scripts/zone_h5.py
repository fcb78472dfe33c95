"""Opening a fragzone zone file (the output of `fragzone hazard`) from the scripts: the checks
that plot_zone.py and report.py share. Debian's /usr/bin/python3 with python3-h5py."""
import math
import os

import h5py


def open_zone(path, required, fail):
    """path opened read-only, after checking it is an HDF5 file holding every dataset of
    required; otherwise fail(message) (which exits), the message naming the file and what is
    missing."""
    if not os.path.isfile(path):
        fail(f"{path}: no such file")
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        fail(f"{path}: not an HDF5 file ({e})")
    for name in required:
        if name not in f or not isinstance(f[name], h5py.Dataset):
            f.close()
            fail(f"{path}: not a fragzone hazard file: missing dataset /{name}")
    return f


def nice_length(span):
    """A round scale-bar length (1, 2 or 5 x 10^k m) near a fifth of span."""
    target = span / 5.0
    k = 10 ** math.floor(math.log10(target))
    for m in (5, 2, 1):
        if m * k <= target:
            return m * k
    return k
