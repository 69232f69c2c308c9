#!/usr/bin/env python3
"""The mixing analysis of `bedmix mix examples/brownian-bed/dump.lammpstrj.gz` (what scripts/demo.sh
runs) from Python, plotted with matplotlib.

It streams the example's 61 frames into a bedmix.Analysis (the same code as the CLI), fits the
mixing times, prints the CLI's table of t95 values, and draws each method's curve per axis with its
fit and, for the average-height method, the analytic curve of examples/brownian-bed/README.md.

    cmake --preset release && cmake --build --preset release
    PYTHONPATH=build/release/python python3 examples/python_mixing.py [OUT.png]

Writes brownian_mixing.png (or OUT.png) in the current folder. Compare the table with
`build/release/bin/bedmix mix examples/brownian-bed/dump.lammpstrj.gz --out out/demo-brownian`:
the numbers are the same.
"""
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt
import numpy as np

import bedmix

DATA = Path(__file__).resolve().parent / "brownian-bed" / "dump.lammpstrj.gz"
# Box lengths (m) and diffusivities (m2/s) per axis of the example (examples/brownian-bed/README.md).
LENGTH = {"x": 0.02, "y": 0.02, "z": 0.04}
DIFFUSIVITY = {"x": 1e-4, "y": 1e-4, "z": 5e-4}


def analytic_average_height(t, axis):
    """M_AH(t) = 1 - (32/pi^3) sum_{n odd} sin(n pi/2) exp(-n^2 pi^2 D t / L^2) / n^3."""
    n = np.arange(1, 400, 2)
    rate = np.pi**2 * DIFFUSIVITY[axis] / LENGTH[axis] ** 2
    terms = np.sin(n * np.pi / 2) * np.exp(-np.outer(t, n**2) * rate) / n**3
    return 1 - 32 / np.pi**3 * terms.sum(axis=1)


def fitted(curve, t):
    f = curve.fit
    return 1 - f.A * np.exp(-f.lambda_ * (t - curve.time[0])) * np.cos(f.omega * (t - curve.time[0]))


def main(out_png="brownian_mixing.png"):
    analysis = bedmix.Analysis()  # the paper's four methods on every axis, median colouring
    for frame in bedmix.FrameReader(DATA):
        analysis.add(frame)
    curves = analysis.fit("auto")

    print(f"{'method':<20} {'axis':<4} {'t95 (s)':>18}   analytic (average height)")
    for c in curves:
        t95 = f"{c.t95:.3g} +- {c.fit.t95_stderr:.2g}" if c.t95 is not None else f"none: {c.reason}"
        exact = ""
        if c.method == "average_height":
            exact = f"{np.log(32 / np.pi**3 / 0.05) * LENGTH[c.axis] ** 2 / (np.pi**2 * DIFFUSIVITY[c.axis]):.3f} s"
        print(f"{c.method:<20} {c.axis:<4} {t95:>18}   {exact}")

    methods = list(dict.fromkeys(c.method for c in curves))
    fig, axes = plt.subplots(1, len(methods), figsize=(4 * len(methods), 3.6), sharey=True)
    colours = {"x": "tab:blue", "y": "tab:orange", "z": "tab:green", "all": "black"}
    t_smooth = np.linspace(0, 3, 300)
    for ax, method in zip(axes, methods):
        for c in (c for c in curves if c.method == method):
            ax.plot(c.time, c.index, "o", ms=3, color=colours[c.axis], label=f"{c.axis}")
            if c.fit is not None:
                label = f"fit {c.axis}: t95 = {c.t95:.2f} s" if c.t95 is not None else None
                ax.plot(t_smooth, fitted(c, t_smooth), "-", lw=1, color=colours[c.axis], label=label)
            if method == "average_height":
                ax.plot(t_smooth, analytic_average_height(t_smooth, c.axis), ":", lw=1.5, color=colours[c.axis])
        ax.axhline(0.95, color="grey", lw=0.5)
        ax.set_title(method.replace("_", " ") + (" (dotted: analytic)" if method == "average_height" else ""))
        ax.set_xlabel("t (s)")
        ax.legend(fontsize=7)
    axes[0].set_ylabel("mixing index")
    fig.suptitle("examples/brownian-bed from Python (bedmix.Analysis), as `bedmix mix` computes it")
    fig.tight_layout()
    fig.savefig(out_png, dpi=120)
    print(f"wrote {out_png}")


if __name__ == "__main__":
    main(*sys.argv[1:2])
