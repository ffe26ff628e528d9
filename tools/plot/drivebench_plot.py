#!/usr/bin/python3
"""Standard figures of a drivebench run file, in the style of the thesis figures.

    drivebench plot RUN.h5 [--figure overview|speed|torque|currents|flux|estimator] [--out FILE.png]

Reads the layout of components/common/record/LAYOUT.md with h5py and draws
with matplotlib (Debian: python3-h5py, python3-matplotlib). SI inside the file;
the figures show rpm for speeds, as the thesis does. Exit codes: 0 ok, 2 bad
input (missing or foreign file, unknown figure, a table the figure needs is
missing or empty).
"""
import argparse
import math
import os
import sys

FIGURES = ("overview", "speed", "torque", "currents", "flux", "estimator")
RPM = 60.0 / (2.0 * math.pi)


class BadInput(Exception):
    pass


def load(path):
    import h5py  # imported here so that `--help` works without it

    if not os.path.isfile(path):
        raise BadInput(f"{path}: no such file")
    try:
        f = h5py.File(path, "r", swmr=True)
    except OSError as e:
        raise BadInput(f"{path}: not a readable HDF5 file ({e})")
    if "drivebench_layout" not in f.attrs:
        f.close()
        raise BadInput(f"{path}: not a drivebench run file (no drivebench_layout attribute)")
    drive = f.attrs.get("drive", "drive0")
    if isinstance(drive, bytes):
        drive = drive.decode()
    return f, drive


def column(f, drive, table, field):
    path = f"{drive}/{table}"
    if path not in f or field not in f[path]:
        raise BadInput(f"{f.filename}: table {path} has no field '{field}'")
    data = f[path][field][()]
    if len(data) == 0:
        raise BadInput(f"{f.filename}: table {path} is empty")
    return data


def has(f, drive, table):
    path = f"{drive}/{table}"
    return path in f and "seq" in f[path] and len(f[path]["seq"]) > 0


def speed(ax, f, d):
    # Drawn under the true speed: the estimate, then the encoder.
    if has(f, d, "estimate"):
        ax.plot(column(f, d, "estimate", "sim_time"), column(f, d, "estimate", "omega_m") * RPM, label="estimated", lw=0.8)
    ax.plot(column(f, d, "measurements", "sim_time"), column(f, d, "measurements", "encoder_speed") * RPM, label="encoder", lw=0.8)
    ax.plot(column(f, d, "plant_truth", "sim_time"), column(f, d, "plant_truth", "omega_m") * RPM, label="true", lw=1.2)
    if has(f, d, "reference"):
        ax.plot(column(f, d, "reference", "sim_time"), column(f, d, "reference", "speed") * RPM, "k--", label="reference", lw=1.0)
    ax.set_ylabel("speed [rpm]")
    ax.legend(loc="best", fontsize="small")


def torque(ax, f, d):
    t = column(f, d, "plant_truth", "sim_time")
    ax.plot(t, column(f, d, "plant_truth", "te"), label="electromagnetic", lw=0.8)
    ax.plot(t, column(f, d, "plant_truth", "t_load"), label="load", lw=1.2)
    ax.set_ylabel("torque [N m]")
    ax.legend(loc="best", fontsize="small")


def currents(ax, f, d):
    t = column(f, d, "measurements", "sim_time")
    for phase in "abc":
        ax.plot(t, column(f, d, "measurements", f"i_{phase}"), label=f"i_{phase}", lw=0.6)
    ax.set_ylabel("phase current [A]")
    ax.legend(loc="best", fontsize="small")


def flux(ax, f, d):
    ax.plot(column(f, d, "plant_truth", "psi_s_alpha"), column(f, d, "plant_truth", "psi_s_beta"), lw=0.5)
    ax.set_xlabel("psi_s alpha [Wb]")
    ax.set_ylabel("psi_s beta [Wb]")
    ax.set_aspect("equal", adjustable="datalim")


def estimator(ax, f, d):
    if not has(f, d, "estimate"):
        raise BadInput(f"{f.filename}: no estimator in this run ({d}/estimate is empty)")
    import numpy as np

    te, we = column(f, d, "estimate", "sim_time"), column(f, d, "estimate", "omega_m")
    tt, wt = column(f, d, "plant_truth", "sim_time"), column(f, d, "plant_truth", "omega_m")
    # Tables may be decimated differently: compare at the estimate's instants.
    ax.plot(te, (we - np.interp(te, tt, wt)) * RPM, lw=0.6)
    ax.set_ylabel("estimate - true [rpm]")


def draw(f, drive, figure, out, title):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if figure == "overview":
        fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
        speed(axes[0], f, drive)
        torque(axes[1], f, drive)
        currents(axes[2], f, drive)
        axes[2].set_xlabel("time [s]")
    else:
        fig, ax = plt.subplots(1, 1, figsize=(9, 4.5) if figure != "flux" else (6, 6))
        {"speed": speed, "torque": torque, "currents": currents, "flux": flux, "estimator": estimator}[figure](ax, f, drive)
        if figure != "flux":
            ax.set_xlabel("time [s]")
    for ax in fig.axes:
        ax.grid(True, lw=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main():
    p = argparse.ArgumentParser(prog="drivebench plot", description=__doc__.splitlines()[0])
    p.add_argument("file")
    p.add_argument("--figure", default="overview", help="one of: " + ", ".join(FIGURES))
    p.add_argument("--out", help="PNG file (default: FILE without .h5 + '-FIGURE.png')")
    a = p.parse_args()
    try:
        if a.figure not in FIGURES:
            raise BadInput(f"unknown figure '{a.figure}' (known: {', '.join(FIGURES)})")
        f, drive = load(a.file)
        with f:
            scenario = f.attrs.get("scenario", "")
            if isinstance(scenario, bytes):
                scenario = scenario.decode()
            out = a.out or os.path.splitext(a.file)[0] + f"-{a.figure}.png"
            draw(f, drive, a.figure, out, f"{scenario} ({os.path.basename(a.file)})")
        print(f"plot: {out}")
    except BadInput as e:
        print(f"drivebench plot: {e}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
