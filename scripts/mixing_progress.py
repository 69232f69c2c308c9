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


def end_values(path, window):
    rows = list(csv.DictReader(open(path)))
    t_end = max(float(r["time"]) for r in rows)
    sums = {}
    for r in rows:
        if float(r["time"]) >= t_end - window - 1e-9:
            key = (r["method"], r["axis"])
            s, n = sums.get(key, (0.0, 0))
            sums[key] = (s + float(r["index"]), n + 1)
    return t_end, {k: s / n for k, (s, n) in sums.items()}


def values_at(path, times, window):
    rows = list(csv.DictReader(open(path)))
    t_end = max(float(r["time"]) for r in rows)
    out = {}
    for t in times:
        if t > t_end + 1e-9:
            continue
        sums = {}
        for r in rows:
            if abs(float(r["time"]) - t) <= window / 2 + 1e-9:
                key = (r["method"], r["axis"])
                s, n = sums.get(key, (0.0, 0))
                sums[key] = (s + float(r["index"]), n + 1)
        out[t] = {k: s / n for k, (s, n) in sums.items()}
    return t_end, out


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
        keys = sorted({k for _, _, v in table for at in v.values() for k in at})
        short = {"average_height": "AH", "lacey": "L", "nearest_neighbours": "NN",
                 "neighbour_distance": "ND"}
        head = [f"{short.get(m, m)} {ax}" for m, ax in keys]
        print("| case | t end (s) | t (s) | " + " | ".join(head) + " |")
        print("|---|---|---|" + "---|" * len(head))
        for name, t_end, v in table:
            for t in times:
                cells = [f"{v[t][k]:.3f}" if t in v and k in v[t] else "" for k in keys]
                print(f"| {name} | {t_end:.2f} | {t:g} | " + " | ".join(cells) + " |")
        return
    table = [(p.parent.name, *end_values(p, a.window)) for p in cases]
    keys = sorted({k for _, _, v in table for k in v})
    short = {"average_height": "AH", "lacey": "L", "nearest_neighbours": "NN",
             "neighbour_distance": "ND"}
    head = [f"{short.get(m, m)} {ax}" for m, ax in keys]
    print("| case | t end (s) | " + " | ".join(head) + " |")
    print("|---|---|" + "---|" * len(head))
    for name, t_end, v in table:
        cells = [f"{v[k]:.3f}" if k in v else "" for k in keys]
        print(f"| {name} | {t_end:.2f} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
