#!/usr/bin/env python3
"""Mixing progress of a bedmix study whose runs are too short for a t95.

For each case folder of a study (DIR/<key>=<value>/mixing.csv, as `bedmix run` writes it) print
one Markdown row per case: the mean mixing index over the last `--window` seconds of the run, per
method and axis. A curve that is far from 1 at the end of the run gives no t95 (the fit would be an
extrapolation); its end value still ranks the cases. With `--at T1,T2,...` the rows are instead
the means over [T - window/2, T + window/2] at each of those times (cases that end earlier get
empty cells), so runs of different lengths compare at the same times. Usage:

    scripts/mixing_progress.py DIR [--window 0.05] [--at 0.5,1.0,1.5]
"""
import argparse
import csv
import pathlib
import sys


SHORT = {"average_height": "AH", "lacey": "L", "nearest_neighbours": "NN", "neighbour_distance": "ND"}


def window_means(rows, lo, hi):
    """The mean index per (method, axis) over the rows with lo <= time <= hi."""
    sums = {}
    for r in rows:
        if lo - 1e-9 <= float(r["time"]) <= hi + 1e-9:
            key = (r["method"], r["axis"])
            s, n = sums.get(key, (0.0, 0))
            sums[key] = (s + float(r["index"]), n + 1)
    return {k: s / n for k, (s, n) in sums.items()}


def end_values(path, window):
    rows = list(csv.DictReader(open(path)))
    t_end = max(float(r["time"]) for r in rows)
    return t_end, window_means(rows, t_end - window, t_end)


def values_at(path, times, window):
    rows = list(csv.DictReader(open(path)))
    t_end = max(float(r["time"]) for r in rows)
    return t_end, {t: window_means(rows, t - window / 2, t + window / 2) for t in times if t <= t_end + 1e-9}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("study")
    ap.add_argument("--window", type=float, default=0.05)
    ap.add_argument("--at", default="", help="comma-separated times, s")
    a = ap.parse_args()
    cases = sorted(pathlib.Path(a.study).glob("*/mixing.csv"),
                   key=lambda p: float(p.parent.name.split("=")[-1]))
    if not cases:
        sys.exit(f"no */mixing.csv in {a.study}")
    if a.at:
        times = [float(t) for t in a.at.split(",")]
        table = [(p.parent.name, *values_at(p, times, a.window)) for p in cases]
        rows = [(name, t_end, f"{t:g}", v.get(t, {})) for name, t_end, v in table for t in times]
    else:
        rows = [(p.parent.name, *end_values(p, a.window)) for p in cases]
        rows = [(name, t_end, None, v) for name, t_end, v in rows]
    keys = sorted({k for *_, v in rows for k in v})
    head = [f"{SHORT.get(m, m)} {ax}" for m, ax in keys]
    at = " t (s) |" if a.at else ""
    print(f"| case | t end (s) |{at} " + " | ".join(head) + " |")
    print("|---|---|" + ("---|" if a.at else "") + "---|" * len(head))
    for name, t_end, t, v in rows:
        cells = [f"{v[k]:.3f}" if k in v else "" for k in keys]
        print(f"| {name} | {t_end:.2f} |" + (f" {t} |" if t else "") + " " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
