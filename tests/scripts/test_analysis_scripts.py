#!/usr/bin/env python3
"""The study analysis scripts (scripts/*.py) on constructed inputs with known answers.

- mixing_progress.py: a linear curve M = t/10 sampled every 0.01 s; the window means are exact.
- bubble_stats.py: a 10 x 1 x 20 field frame of 1 mm cells (the appended-raw .vtr layout bedmix
  writes) with a bed of solids fraction 0.5 up to row 12, one void of 2 x 2 cells and one of 1 cell:
  bed height, void fraction, count and equivalent diameters by hand, the two-phase value from them.
- extrapolated_t95.py: an exact M = 1 - 0.8 exp(-2 t) over 3 s; eq. 26 gives ln(16)/2 = 1.386 s.
- merge_reports.py: two hand-written reports (cases 2e5, 32e5 and 32e5, 64e5): the merged tables
  hold each case once, sorted by pressure, the repeated case from the second report.

Usage: test_analysis_scripts.py SCRIPTS_DIR BEDMIX_BINARY (exit 0 pass, 1 fail, 77 skip).
"""
import math
import pathlib
import re
import struct
import subprocess
import sys
import tempfile

scripts, bedmix = pathlib.Path(sys.argv[1]), sys.argv[2]
failures = []


def check(what, got, want, tol):
    try:
        got = float(got)
    except ValueError:
        failures.append(f"{what}: {got!r} instead of {want}")
        return
    if not abs(got - want) <= tol:
        failures.append(f"{what}: {got} instead of {want} (tolerance {tol})")


def run(*args):
    r = subprocess.run([sys.executable, *map(str, args)], capture_output=True, text=True)
    if r.returncode != 0:
        failures.append(f"{args[0]} failed: {r.stderr}")
    return r.stdout


def row_of(out, case):
    for line in out.splitlines():
        if f"| {case} |" in line:
            return [c.strip() for c in line.strip("|").split("|")]
    failures.append(f"no row for {case} in:\n{out}")
    return []


with tempfile.TemporaryDirectory() as tmp:
    study = pathlib.Path(tmp) / "study"
    case = study / "gas.pressure=1e5"
    (case / "vtk").mkdir(parents=True)

    # mixing_progress.py
    with open(case / "mixing.csv", "w") as f:
        f.write("time,method,axis,index\n")
        for i in range(101):
            f.write(f"{i * 0.01},lacey,z,{i * 0.01 / 10}\n")
    end = row_of(run(scripts / "mixing_progress.py", study), "gas.pressure=1e5")
    if end:
        check("end time", end[1], 1.0, 1e-9)
        check("mean over the last 0.05 s", end[2], 0.0975, 5.01e-4)  # times 0.95 ... 1.00; 3 decimals printed
    at = run(scripts / "mixing_progress.py", study, "--at", "0.5,2")
    rows = [l for l in at.splitlines() if l.startswith("| gas.pressure=1e5 |")]
    if len(rows) != 2:
        failures.append(f"--at 0.5,2: {len(rows)} rows instead of 2:\n{at}")
    else:
        cells = [c.strip() for c in rows[0].strip("|").split("|")]
        check("mean over 0.475-0.525 s", cells[3], 0.05, 5.01e-4)
        if [c.strip() for c in rows[1].strip("|").split("|")][3] != "":
            failures.append("a time after the end of the run has a value")

    # bubble_stats.py
    nx, nz, h = 10, 20, 1e-3
    es = [0.5 if k < 12 else 0.0 for k in range(nz) for i in range(nx)]
    for i, k in [(3, 5), (4, 5), (3, 6), (4, 6), (8, 9)]:
        es[k * nx + i] = 0.05
    arrays = [("solids_fraction", es), ("x", [i * h for i in range(nx + 1)]), ("y", [0.0, h]),
              ("z", [k * h for k in range(nz + 1)])]
    head, blob = [], b""
    for name, values in arrays:
        head.append(f'<DataArray type="Float64" Name="{name}" NumberOfComponents="1" format="appended" offset="{len(blob)}"/>')
        blob += struct.pack("<Q", 8 * len(values)) + struct.pack(f"<{len(values)}d", *values)
    (case / "vtk/fields_000000.vtr").write_bytes(
        (f'<VTKFile type="RectilinearGrid"><RectilinearGrid WholeExtent="0 {nx} 0 1 0 {nz}">'
         + "".join(head) + '</RectilinearGrid>\n  <AppendedData encoding="raw">\n   _').encode() + blob)
    (case / "fields.pvd").write_text('<VTKFile><Collection><DataSet timestep="1" file="vtk/fields_000000.vtr"/>'
                                     '</Collection></VTKFile>\n')
    (case / "case.toml").write_text("[gas]\nexcess_velocity = 0.177\n")
    row = row_of(run(scripts / "bubble_stats.py", study, "--from", "0"), "gas.pressure=1e5")
    if row:
        d_big, d_small = math.sqrt(4 * 4 * h * h / math.pi), math.sqrt(4 * h * h / math.pi)
        mean_d = (d_big + d_small) / 2
        check("frames", row[1], 1, 0)
        check("bed height (mm)", row[2], 12.0, 0.05)
        check("void fraction", row[3], 5 / 120, 5e-5)
        check("voids per frame", row[4], 2, 0)
        check("mean void diameter (mm)", row[5], 1e3 * mean_d, 0.005)
        check("largest (mm)", row[6], 1e3 * d_big, 0.005)
        check("two-phase theory", row[7], 0.177 / (0.177 + 0.5 * math.sqrt(9.81 * mean_d)), 5e-4)

    # extrapolated_t95.py
    with open(case / "mixing.csv", "w") as f:
        f.write("time,method,axis,index\n")
        for i in range(61):
            f.write(f"{i * 0.05},lacey,z,{1 - 0.8 * math.exp(-2 * i * 0.05)}\n")
    row = row_of(run(scripts / "extrapolated_t95.py", study, "--bedmix", bedmix), "gas.pressure=1e5")
    if row:
        m = re.match(r"([\d.eE+-]+) \+- ([\d.eE+-]+) \(([\d.]+)\)", row[3])
        if not m:
            failures.append(f"no t95 in {row}")
        else:
            check("t95 (s)", float(m.group(1)), math.log(16) / 2, 0.005)
            check("t95 / span", float(m.group(3)), math.log(16) / 2 / 3, 0.05)

    # merge_reports.py
    def report(name, rows):
        folder = pathlib.Path(tmp) / name
        folder.mkdir()
        with open(folder / "mixing_times.csv", "w") as f:
            f.write("case,gas.pressure,method,axis,variant,model,t95_s,t95_stderr_s,note\n")
            for p, t in rows:
                f.write(f"gas.pressure={p},{p},lacey,z,,exp,{t},0.1,\n")
        with open(folder / "average_mixing_times.csv", "w") as f:
            f.write("case,gas.pressure,vertical_t95_s,vertical_methods,horizontal_t95_s,horizontal_methods\n")
            for p, t in rows:
                f.write(f"gas.pressure={p},{p},{t},1,,0\n")
        with open(folder / "bed.csv", "w") as f:
            f.write("case,gas.pressure,mean_bed_height_m,mean_bed_solids_fraction,mean_pressure_drop_Pa,"
                    "mean_particle_height_m,source,rows\n")
            for p, t in rows:
                f.write(f"gas.pressure={p},{p},0.03,0.45,131,,timeseries.csv,10\n")
        return folder
    first = report("part1", [("32e5", 5.0), ("2e5", 9.0)])
    second = report("part2", [("64e5", 7.0), ("32e5", 4.5)])
    merged = pathlib.Path(tmp) / "merged"
    run(scripts / "merge_reports.py", first, second, "--out", merged)
    if (merged / "average_mixing_times.csv").exists():
        lines = (merged / "average_mixing_times.csv").read_text().splitlines()[1:]
        got = [(l.split(",")[1], l.split(",")[2]) for l in lines]
        if got != [("2e5", "9.0"), ("32e5", "4.5"), ("64e5", "7.0")]:
            failures.append(f"merged means {got} instead of 2e5 9.0, 32e5 4.5 (second report), 64e5 7.0")
        summary = (merged / "summary.md").read_text()
        if "| 32e5 | 4.5 (1) | none (0) |" not in summary:
            failures.append(f"no merged row for 32e5 in summary.md:\n{summary}")
        if not (merged / "figures/t95_vertical.gp").exists():
            failures.append("no figure script")
    else:
        failures.append("merge_reports.py wrote no average_mixing_times.csv")

for f in failures:
    print("FAIL:", f)
print("pass" if not failures else f"{len(failures)} failure(s)")
sys.exit(1 if failures else 0)
