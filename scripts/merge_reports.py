#!/usr/bin/env python3
"""Merge the reports of studies that ran the same case in parts into one set of tables and figures.

`bedmix report DIR` needs the raw output of every case of one study folder. A series run in parts
(say 1, 2, 4 and 32 bar in one study, 8, 16 and 64 bar in others, possibly on other days, with the
raw output since removed) still has each part's report: DIR/report/{mixing_times.csv,
average_mixing_times.csv, bed.csv}. This script concatenates those tables (one row per case; a case
that appears in several reports is taken from the last one given, with a warning), sorts the cases
by their varied values, and writes to --out:

- mixing_times.csv, average_mixing_times.csv, bed.csv: the merged tables, with a `report` column
  naming the report each row came from;
- summary.md: the mean vertical and horizontal t95 per case (with how many methods gave one), the
  t95 per method and axis, and the bed height, solids fraction and pressure drop;
- figures/t95_vertical.gp, figures/t95_horizontal.gp (and their .png if gnuplot is installed): t95
  per method against the first varied key, log scale when its values span more than a factor of
  ten, as the paper's Figures 5 and 6.

Usage:

    scripts/merge_reports.py REPORT_DIR... --out DIR

where each REPORT_DIR is a `bedmix report` output folder (DIR/report) or a copy of one (e.g.
docs/paper/tfm_series_4s). Every report must vary the same keys.
"""
import argparse
import csv
import math
import pathlib
import shutil
import subprocess
import sys

SHORT = {"average_height": "AH", "lacey": "L", "nearest_neighbours": "NN", "neighbour_distance": "ND"}
METRICS = {"method", "vertical_t95_s", "mean_bed_height_m"}  # the first column after the keys


def read_table(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
        header = list(rows[0].keys()) if rows else []
    return header, rows


def keys_of(header):
    out = []
    for name in header[1:]:
        if name in METRICS:
            break
        out.append(name)
    return out


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def sort_key(keys):
    def key(row):
        return [number(row[k]) if not math.isnan(number(row[k])) else math.inf for k in keys] + [row["case"]]
    return key


def merge(reports, name, warn=True):
    """The rows of table `name` of every report, one per case (the last report wins)."""
    header, keys, by_case, order = None, None, {}, []
    for report in reports:
        path = report / name
        if not path.exists():
            sys.exit(f"merge_reports: {path} does not exist (is {report} a `bedmix report` folder?)")
        h, rows = read_table(path)
        k = keys_of(h)
        if header is None:
            header, keys = h, k
        elif k != keys:
            sys.exit(f"merge_reports: {path} varies {k}, the first report varies {keys}: merge reports of one series")
        seen = {}
        for row in rows:
            row["report"] = str(report)
            seen.setdefault(row["case"], []).append(row)
        for case, case_rows in seen.items():
            if case in by_case and warn:
                print(f"merge_reports: {name}: case {case} is in {by_case[case][0]['report']} and {report}; "
                      f"taking {report}", file=sys.stderr)
            if case not in by_case:
                order.append(case)
            by_case[case] = case_rows
    rows = [r for case in order for r in by_case[case]]
    rows.sort(key=sort_key(keys))
    return header + ["report"], keys, rows


def write_table(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=header, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)


def fmt(value, digits=3):
    v = number(value)
    return "none" if math.isnan(v) else f"{v:.{digits}g}"


def figure(out, axis_name, axes, rows, key):
    """A gnuplot script of t95 per method against `key` for the given axes; its PNG if possible."""
    figures = out / "figures"
    figures.mkdir(exist_ok=True)
    series = {}
    for row in rows:
        if row["axis"] not in axes or math.isnan(number(row["t95_s"])) or math.isnan(number(row[key])):
            continue
        label = f"{SHORT.get(row['method'], row['method'])} {row['axis']}"
        series.setdefault(label, []).append((number(row[key]), number(row["t95_s"]), number(row["t95_stderr_s"])))
    stem = f"t95_{axis_name}"
    values = [number(r[key]) for r in rows if not math.isnan(number(r[key]))]
    log = bool(values) and min(values) > 0 and max(values) / min(values) > 10
    with open(figures / f"{stem}.dat", "w") as f:
        for label, points in series.items():
            f.write(f'"{label}"\n')
            for x, t, e in sorted(points):
                f.write(f"{x} {t} {0.0 if math.isnan(e) else e}\n")
            f.write("\n\n")
    plots = ", ".join(f"'{stem}.dat' index {i} using 1:2:3 with yerrorlines title '{label}'"
                      for i, label in enumerate(series))
    with open(figures / f"{stem}.gp", "w") as f:
        f.write(f"# {axis_name} t95 per method against {key} (scripts/merge_reports.py). Run `gnuplot {stem}.gp` here.\n")
        f.write(f"set terminal pngcairo size 800,560\nset output '{stem}.png'\n")
        f.write(f"set xlabel '{key}'\nset ylabel 't95 (s)'\nset key outside right\nset grid\n")
        if log:
            f.write("set logscale x\n")
        f.write(f"set title '{axis_name} mixing time'\n")
        f.write(f"plot {plots}\n" if plots else "set label 'no t95 in these reports' at graph 0.3, 0.5\nplot [0:1] NaN notitle\n")
    if shutil.which("gnuplot"):
        r = subprocess.run(["gnuplot", f"{stem}.gp"], cwd=figures, capture_output=True, text=True)
        if r.returncode != 0:
            print(f"merge_reports: gnuplot failed on {stem}.gp: {r.stderr.strip()}", file=sys.stderr)
    else:
        print(f"merge_reports: gnuplot not installed; the scripts are in {figures}", file=sys.stderr)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("reports", nargs="+", type=pathlib.Path, help="bedmix report folders")
    parser.add_argument("--out", type=pathlib.Path, required=True, help="folder for the merged tables and figures")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    times_header, keys, times = merge(args.reports, "mixing_times.csv")
    mean_header, _, means = merge(args.reports, "average_mixing_times.csv", warn=False)
    bed_header, _, bed = merge(args.reports, "bed.csv", warn=False)
    write_table(args.out / "mixing_times.csv", times_header, times)
    write_table(args.out / "average_mixing_times.csv", mean_header, means)
    write_table(args.out / "bed.csv", bed_header, bed)

    lines = [f"# Merged study reports ({len(args.reports)})", "",
             "Reports: " + ", ".join(f"`{r}`" for r in args.reports) + ".", "",
             "## Mean t95 over the methods (s)", "",
             "| " + " | ".join(keys) + " | vertical (n) | horizontal (n) |",
             "|" + "---|" * (len(keys) + 2)]
    for row in means:
        lines.append("| " + " | ".join(row[k] for k in keys) +
                     f" | {fmt(row['vertical_t95_s'])} ({row['vertical_methods']}) | "
                     f"{fmt(row['horizontal_t95_s'])} ({row['horizontal_methods']}) |")
    columns = sorted({(r["method"], r["axis"]) for r in times},
                     key=lambda c: (list(SHORT).index(c[0]) if c[0] in SHORT else 9, c[1]))
    lines += ["", "## t95 per method and axis (s)", "",
              "| " + " | ".join(keys) + " | " + " | ".join(f"{SHORT.get(m, m)} {a}" for m, a in columns) + " |",
              "|" + "---|" * (len(keys) + len(columns))]
    cases = []
    for r in times:
        if r["case"] not in cases:
            cases.append(r["case"])
    for case in cases:
        rows = {(r["method"], r["axis"]): r for r in times if r["case"] == case}
        first = next(iter(rows.values()))
        lines.append("| " + " | ".join(first[k] for k in keys) + " | " +
                     " | ".join(fmt(rows[c]["t95_s"]) if c in rows else "-" for c in columns) + " |")
    lines += ["", "## Bed", "",
              "| " + " | ".join(keys) + " | bed height (mm) | solids fraction | pressure drop (Pa) |",
              "|" + "---|" * (len(keys) + 3)]
    for row in bed:
        height = number(row["mean_bed_height_m"]) * 1e3
        lines.append("| " + " | ".join(row[k] for k in keys) + f" | {fmt(height)} | "
                     f"{fmt(row['mean_bed_solids_fraction'])} | {fmt(row['mean_pressure_drop_Pa'], 4)} |")
    (args.out / "summary.md").write_text("\n".join(lines) + "\n")

    if keys:
        figure(args.out, "vertical", {"z"}, times, keys[0])
        figure(args.out, "horizontal", {"x", "y"}, times, keys[0])
    print(f"merge_reports: {len(means)} cases from {len(args.reports)} reports into {args.out}")


if __name__ == "__main__":
    main()
