#!/usr/bin/python3
"""Standard figures of a drivebench run file, in the style of the thesis figures.

    drivebench plot RUN.h5 [--figure overview|speed|torque|currents|flux|estimator|thesis] [--out FILE.png]

Reads the layout of components/common/record/LAYOUT.md with h5py and draws
with matplotlib (Debian: python3-h5py, python3-matplotlib). SI inside the file;
the figures show rpm for speeds, as the thesis does. Exit codes: 0 ok, 2 bad
input (missing or foreign file, unknown figure, a table the figure needs is
missing or empty).

The "thesis" figure is the layout of the thesis' experiment figures (e.g. Fig 4.13-4.15), one
panel each: speed (reference, encoder, estimate, true), stator frequency, slip, torque, phase
currents and the stator flux locus; `drivebench reproduce` draws it for every experiment. Long
runs are thinned to at most MAX_POINTS points per line (every Nth sample) so a 20-minute NEDC
run still draws in seconds.
"""
import argparse
import math
import os
import sys

FIGURES = ("overview", "speed", "torque", "currents", "flux", "estimator", "thesis")
MAX_POINTS = 40000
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


def thinned(f, d, table, *fields):
    """Columns of a table, every Nth row so that at most MAX_POINTS remain."""
    path = f"{d}/{table}"
    n = len(f[path]["seq"])
    step = max(1, -(-n // MAX_POINTS))
    return [column(f, d, table, x)[::step] for x in fields]


def thesis_speed(ax, f, d):
    if has(f, d, "reference"):
        t, w = thinned(f, d, "reference", "sim_time", "speed")
        ax.plot(t, w * RPM, "k--", label="reference", lw=1.0)
    t, w = thinned(f, d, "measurements", "sim_time", "encoder_speed")
    ax.plot(t, w * RPM, label="measured (encoder)", lw=0.8)
    if has(f, d, "estimate"):
        t, w = thinned(f, d, "estimate", "sim_time", "omega_m")
        ax.plot(t, w * RPM, label="estimated", lw=0.8)
    t, w = thinned(f, d, "plant_truth", "sim_time", "omega_m")
    ax.plot(t, w * RPM, label="true", lw=0.6, alpha=0.7)
    ax.set_ylabel("speed [rpm]")
    ax.set_title("(a) speed", fontsize="medium")
    ax.legend(loc="best", fontsize="x-small")


def thesis_frequency(ax, f, d):
    if has(f, d, "estimate"):
        t, fr = thinned(f, d, "estimate", "sim_time", "frequency")
        ax.plot(t, fr, label="estimated (FLL)", lw=0.8)
    if has(f, d, "inverter_command"):
        t, ws = thinned(f, d, "inverter_command", "sim_time", "omega_s")
        if (ws != 0).any():
            ax.plot(t, ws / (2 * math.pi), label="commanded", lw=0.8)
    ax.set_ylabel("stator frequency [Hz]")
    ax.set_title("(b) frequency", fontsize="medium")
    ax.legend(loc="best", fontsize="x-small")


def thesis_slip(ax, f, d):
    import numpy as np

    if has(f, d, "estimate"):
        t, sl = thinned(f, d, "estimate", "sim_time", "slip")
        ax.plot(t, 100 * sl, label="estimated", lw=0.8)
    if has(f, d, "inverter_command"):
        t, wsl, ws = thinned(f, d, "inverter_command", "sim_time", "slip_pulsation", "omega_s")
        if (wsl != 0).any():
            with np.errstate(divide="ignore", invalid="ignore"):
                # Below ~2 Hz the ratio is meaningless (start-up, reversal through zero).
                slip = np.where(np.abs(ws) > 4 * math.pi, wsl / ws, np.nan)
            ax.plot(t, 100 * slip, label="commanded", lw=0.8)
    ax.set_ylabel("slip [%]")
    ax.set_title("(c) slip", fontsize="medium")
    ax.legend(loc="best", fontsize="x-small")


def thesis_torque(ax, f, d):
    t, te, tl = thinned(f, d, "plant_truth", "sim_time", "te", "t_load")
    ax.plot(t, te, label="electromagnetic (true)", lw=0.5)
    if has(f, d, "estimate"):
        t2, tee = thinned(f, d, "estimate", "sim_time", "te")
        if (tee != 0).any():
            ax.plot(t2, tee, label="estimated", lw=0.5)
    ax.plot(t, tl, label="load", lw=1.2)
    ax.set_ylabel("torque [N m]")
    ax.set_title("(d) torque", fontsize="medium")
    ax.legend(loc="best", fontsize="x-small")


def thesis_currents(ax, f, d):
    cols = thinned(f, d, "measurements", "sim_time", "i_a", "i_b", "i_c")
    for phase, i in zip("abc", cols[1:]):
        ax.plot(cols[0], i, label=f"i_{phase}", lw=0.4)
    ax.set_ylabel("phase current [A]")
    ax.set_title("(e) currents", fontsize="medium")
    ax.legend(loc="best", fontsize="x-small")


def thesis_flux(ax, f, d):
    a, b = thinned(f, d, "plant_truth", "psi_s_alpha", "psi_s_beta")
    ax.plot(a, b, lw=0.4, label="true")
    if has(f, d, "estimate"):
        ea, eb = thinned(f, d, "estimate", "psi_s_alpha", "psi_s_beta")
        if (ea != 0).any():
            ax.plot(ea, eb, lw=0.4, label="estimated")
    ax.set_xlabel("psi_s alpha [Wb]")
    ax.set_ylabel("psi_s beta [Wb]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title("(f) stator flux locus", fontsize="medium")
    ax.legend(loc="best", fontsize="x-small")


def draw(f, drive, figure, out, title):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if figure == "thesis":
        fig, axes = plt.subplots(3, 2, figsize=(12, 10))
        panels = (thesis_speed, thesis_frequency, thesis_slip, thesis_torque, thesis_currents, thesis_flux)
        for ax, panel in zip(axes.flat, panels):
            panel(ax, f, drive)
            if panel is not thesis_flux:
                ax.set_xlabel("time [s]")
    elif figure == "overview":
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
    p.add_argument("--title", help="figure title (default: the scenario name and file)")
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
            title = f"{scenario} ({os.path.basename(a.file)})"
            if a.title:
                title = a.title
            draw(f, drive, a.figure, out, title)
        print(f"plot: {out}")
    except BadInput as e:
        print(f"drivebench plot: {e}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
