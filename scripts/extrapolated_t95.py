#!/usr/bin/env python3
"""Extrapolated 95% mixing times: eq. (25) fitted to the whole run, as the paper does.

bedmix's own fits (`bedmix run`, `bedmix fit`, `bedmix report`) refuse a t95 that the data do not
support: a curve still rising at its last point, or a t95 more than twice the span of the data
(docs/mixing.md). The paper gives no such rule: it fits M = 1 - A exp(-lambda t) (eq. 25) and
reports t95 = ln(A / 0.05) / lambda (eq. 26) whatever the span. This script does the same for every
case of one or more study folders (DIR/<case>/mixing.csv), so that runs too short for a t95 can still
be set beside the paper's numbers, with the extrapolation stated: each value is printed with the
ratio t95 / (span of the data). Values far above 1 are extrapolations, not measurements.

It calls `bedmix fit CASE/mixing.csv --fit exp` (eq. 25 for every curve) into a temporary folder and
reads A and lambda (with their standard errors) from its mixing_times.csv; the standard error of
t95 is propagated from those of A and lambda (their covariance neglected). The averages per case are
over the four methods (AH, Lacey, NN, ND), vertical (z) and horizontal (x, y; ND `all` excluded), as
in the paper's Tables 1-2. Usage:

    scripts/extrapolated_t95.py DIR... [--bedmix build/release/bin/bedmix]
"""
import argparse
import csv
import math
import pathlib
import re
import subprocess
import sys
import tempfile

SHORT = {"average_height": "AH", "lacey": "L", "nearest_neighbours": "NN", "neighbour_distance": "ND"}


def case_key(path):
    values = re.findall(r"=([^,]+)", path.name)
    out = []
    for v in values:
        try:
            out.append(float(v))
        except ValueError:
            out.append(0.0)
    return out or [0.0]


def fit_case(bedmix, mixing_csv):
    with tempfile.TemporaryDirectory() as tmp:
        r = subprocess.run([bedmix, "-q", "fit", str(mixing_csv), "--fit", "exp", "--out", tmp],
                           capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"bedmix fit failed on {mixing_csv}:\n{r.stderr}")
        rows = list(csv.DictReader(open(pathlib.Path(tmp) / "mixing_times.csv")))
    times = [float(row["time"]) for row in csv.DictReader(open(mixing_csv))]
    span = max(times) - min(times)
    out = {}
    for row in rows:
        try:
            a, lam = float(row["A"]), float(row["lambda"])
            sa, sl = float(row["A_stderr"] or 0.0), float(row["lambda_stderr"] or 0.0)
        except ValueError:
            continue
        if not (lam > 0.0 and a > 0.05):
            continue
        t = math.log(a / 0.05) / lam
        st = math.hypot(sa / (a * lam), t * sl / lam)
        out[(row["method"], row["axis"])] = (t, st)
    return span, out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dirs", nargs="+")
    ap.add_argument("--bedmix", default=str(pathlib.Path(__file__).resolve().parent.parent / "build/release/bin/bedmix"))
    a = ap.parse_args()
    cases = []
    for d in map(pathlib.Path, a.dirs):
        found = sorted((p.parent for p in d.glob("*/mixing.csv")), key=case_key)
        if (d / "mixing.csv").exists():
            found = [d]
        cases += [(d, c) for c in found]
    if not cases:
        sys.exit("no */mixing.csv in " + " ".join(a.dirs))
    results = [(d, c, *fit_case(a.bedmix, c / "mixing.csv")) for d, c in cases]
    keys = sorted({k for *_, v in results for k in v}, key=lambda k: (list(SHORT).index(k[0]) if k[0] in SHORT else 9, k[1] != "z", k[1]))
    print("Eq. (25) fitted to the whole run, t95 = ln(A/0.05)/lambda (s), +- the standard error; "
          "in brackets t95 over the span of the data (above 1: extrapolated).\n")
    print("| study | case | span (s) | " + " | ".join(f"{SHORT.get(m, m)} {ax}" for m, ax in keys) +
          " | vertical mean | horizontal mean |")
    print("|---|---|---|" + "---|" * (len(keys) + 2))
    for d, c, span, v in results:
        cells = []
        for k in keys:
            if k in v:
                t, st = v[k]
                cells.append(f"{t:.3g} +- {st:.2g} ({t / span:.1f})")
            else:
                cells.append("-")
        vert = [v[k][0] for k in v if k[1] == "z"]
        hori = [v[k][0] for k in v if k[1] in ("x", "y")]
        mean = lambda xs: f"{sum(xs) / len(xs):.3g} ({len(xs)})" if xs else "-"
        print(f"| {d.name} | {c.name} | {span:.2f} | " + " | ".join(cells) + f" | {mean(vert)} | {mean(hori)} |")


if __name__ == "__main__":
    main()
