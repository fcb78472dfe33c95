#!/usr/bin/python3
"""Plot the source paper's trajectory figures 6 to 16 from fragzone sweep files.

Usage:
  scripts/plot_trajectory.py ELEVATION.h5 [--speed SPEED.h5] [-o OUTDIR]

ELEVATION.h5 is the output of `fragzone sweep configs/paper-elevation-sweep.cfg -o ...`
(figures 6-14: 3D, x-z, x-y drift, pitch angle beta, |omega|, |v|, translational kinetic
energy linear and log, rotational kinetic energy, each against the distance x).
SPEED.h5 (optional) is the output of the speed sweep (figures 15 and 16: trajectories
and translational kinetic energy up to 50 m). A single `fragzone trajectory` file is
accepted too and plotted as one curve.
"""
import argparse
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def attr_text(obj, name, default=""):
    v = obj.attrs.get(name, default)
    return v.decode() if isinstance(v, bytes) else str(v)


def load_runs(path):
    """Return (parameter name, [(value, {column: array})]) from a sweep or trajectory file."""
    with h5py.File(path, "r") as f:
        runs = []
        if "runs" in f:
            param = attr_text(f, "sweep_parameter", "value")
            for name in sorted(f["runs"].keys()):
                g = f["runs"][name]
                if "trajectory" not in g:
                    sys.exit(f"{path}: /runs/{name} has no trajectory (save_series = false?)")
                tr = g["trajectory"]
                runs.append((float(g.attrs["value"]), {k: tr[k][()] for k in tr.keys()}))
        elif "trajectory" in f:
            param = "run"
            tr = f["trajectory"]
            runs.append((0.0, {k: tr[k][()] for k in tr.keys()}))
        else:
            sys.exit(f"{path}: neither /runs nor /trajectory: not a fragzone trajectory file")
    return param, runs


def label(param, value):
    if param.endswith("elevation_deg"):
        return f"{value:g} deg"
    if param.endswith("speed"):
        return f"{value:g} m/s"
    return f"{param} = {value:g}"


def save(fig, outdir, name):
    path = os.path.join(outdir, name)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    print(path)


def curves(ax, param, runs, xkey, ykey, scale=1.0, xmax=None):
    for value, d in runs:
        x, y = d[xkey], d[ykey] * scale
        if xmax is not None:
            keep = x <= xmax
            x, y = x[keep], y[keep]
        ax.plot(x, y, lw=1.0, label=label(param, value))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=2)


def elevation_figures(path, outdir):
    param, runs = load_runs(path)
    fig = plt.figure(figsize=(7, 5.5))
    ax = fig.add_subplot(projection="3d")
    for value, d in runs:
        ax.plot(d["x"], d["y"], d["z"], lw=1.0, label=label(param, value))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title("Fig. 6: 3D trajectories")
    ax.legend(fontsize=7, ncol=2)
    save(fig, outdir, "fig06_trajectories_3d.png")

    specs = [
        ("fig07_trajectories_xz.png", "z", 1.0, "z [m]", "Fig. 7: trajectories in the x-z plane", None),
        ("fig08_drift_xy.png", "y", 1.0, "y [m]", "Fig. 8: lateral drift in the x-y plane", None),
        ("fig09_pitch_beta.png", "beta", 180 / np.pi, "pitch angle beta [deg] (unwrapped)",
         "Fig. 9: pitch angle beta", None),
        ("fig10_omega.png", "omega", 1.0, "|omega| [rad/s]", "Fig. 10: angular speed", None),
        ("fig11_speed.png", "speed", 1.0, "|v| [m/s]", "Fig. 11: speed", None),
        ("fig12_ke_trans.png", "ke_trans", 1.0, "translational KE [J]",
         "Fig. 12: translational kinetic energy", None),
        ("fig13_ke_trans_log.png", "ke_trans", 1.0, "translational KE [J]",
         "Fig. 13: translational kinetic energy (log)", "log"),
        ("fig14_ke_rot.png", "ke_rot", 1.0, "rotational KE [J]", "Fig. 14: rotational kinetic energy",
         None),
    ]
    for name, key, scale, ylabel, title, yscale in specs:
        fig, ax = plt.subplots(figsize=(7, 4.5))
        curves(ax, param, runs, "x", key, scale)
        ax.set_xlabel("x [m]")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        if yscale:
            ax.set_yscale(yscale)
        save(fig, outdir, name)


def speed_figures(path, outdir):
    param, runs = load_runs(path)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    curves(ax, param, runs, "x", "z")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_title("Fig. 15: trajectories for several initial speeds")
    save(fig, outdir, "fig15_speed_trajectories.png")
    fig, ax = plt.subplots(figsize=(7, 4.5))
    curves(ax, param, runs, "x", "ke_trans", 1e-3, xmax=50.0)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("translational KE [kJ]")
    ax.set_title("Fig. 16: kinetic energy up to 50 m")
    save(fig, outdir, "fig16_speed_ke_50m.png")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("elevation", help="sweep (or trajectory) HDF5 file for figures 6-14")
    ap.add_argument("--speed", help="speed-sweep HDF5 file for figures 15-16")
    ap.add_argument("-o", "--outdir", default=".", help="folder for the PNG files")
    a = ap.parse_args()
    os.makedirs(a.outdir, exist_ok=True)
    elevation_figures(a.elevation, a.outdir)
    if a.speed:
        speed_figures(a.speed, a.outdir)


if __name__ == "__main__":
    main()
