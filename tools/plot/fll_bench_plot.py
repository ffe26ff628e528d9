#!/usr/bin/python3
"""Figure of `drivebench fll-bench --plot`, in the layout of thesis Fig 4.10.

    fll_bench_plot.py DATA.csv OUT.png [--t-step S] [--title TEXT]

DATA.csv is written by `drivebench fll-bench`: a header `t,f_in,RUN/input,
RUN/alpha,RUN/beta,RUN/f,...` (one group of four columns per run, RUN being
e.g. `case1 sogi-fll`) and one row per sample. One row of axes per run: on
the left the estimated frequency with the input frequency, on the right the
input, i_alpha and i_beta around the frequency step. Uses Debian's
python3-matplotlib and numpy, like drivebench_plot.py. Exit codes: 0 ok,
2 bad input (unreadable or malformed data, unwritable output).
"""
import argparse
import os
import sys


class BadInput(Exception):
    pass


def load(path):
    import numpy as np

    try:
        with open(path) as f:
            header = f.readline().strip().split(",")
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    except (OSError, ValueError) as e:
        raise BadInput(f"{path}: cannot read the bench data ({e})")
    if len(header) < 6 or header[:2] != ["t", "f_in"] or (len(header) - 2) % 4 != 0 or data.shape[1] != len(header):
        raise BadInput(f"{path}: not fll-bench data (header {','.join(header[:6])}...)")
    runs = []
    for j in range(2, len(header), 4):
        label = header[j].rsplit("/", 1)[0]
        runs.append((label, data[:, j], data[:, j + 1], data[:, j + 2], data[:, j + 3]))
    return data[:, 0], data[:, 1], runs


def main():
    p = argparse.ArgumentParser(prog="fll_bench_plot.py", description=__doc__.splitlines()[0])
    p.add_argument("data")
    p.add_argument("out")
    p.add_argument("--t-step", type=float, default=1.0, help="time of the frequency step, s")
    p.add_argument("--title", default="SOGI-FLL / MESOGI-FLL frequency step (thesis Fig 4.10)")
    a = p.parse_args()
    try:
        out_dir = os.path.dirname(os.path.abspath(a.out))
        if not os.path.isdir(out_dir):
            raise BadInput(f"{a.out}: directory {out_dir} does not exist")
        t, f_in, runs = load(a.data)
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(len(runs), 2, figsize=(12, 2.6 * len(runs)), squeeze=False)
        zoom = (t >= a.t_step - 0.04) & (t <= a.t_step + 0.06)
        for row, (label, x, alpha, beta, f) in zip(axes, runs):
            row[0].plot(t, f_in, "k--", lw=1.0, label="input")
            row[0].plot(t, f, lw=0.8, label="estimated")
            row[0].set_ylabel("f [Hz]")
            row[0].set_title(label, fontsize="small", loc="left")
            row[0].legend(loc="lower right", fontsize="x-small")
            row[1].plot(t[zoom], x[zoom], lw=0.6, color="0.6", label="input")
            row[1].plot(t[zoom], alpha[zoom], lw=0.9, label="i_alpha")
            row[1].plot(t[zoom], beta[zoom], lw=0.9, label="i_beta")
            row[1].set_ylabel("current [p.u.]")
            row[1].legend(loc="lower right", fontsize="x-small", ncol=3)
            for ax in row:
                ax.grid(True, lw=0.3)
        axes[-1][0].set_xlabel("time [s]")
        axes[-1][1].set_xlabel("time [s]")
        fig.suptitle(a.title)
        fig.tight_layout()
        try:
            fig.savefig(a.out, dpi=100, format="png")
        except OSError as e:
            raise BadInput(f"{a.out}: cannot write the figure ({e.strerror or e})")
        plt.close(fig)
        print(f"plot: {a.out}")
    except BadInput as e:
        print(f"drivebench fll-bench: {e}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
