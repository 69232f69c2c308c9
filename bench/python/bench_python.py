#!/usr/bin/env python3
"""The Python module against the CLI on the same frames, side by side in one run (results in
bench/results/python.md).

Frames as in bench/mixing/bench_mixing.cpp: N particles (default 10^6) of 1 mm uniformly random in a
0.0955 m cube, the second frame displaced by 2 mm Gaussian steps (clamped to the box), written as a
two-frame LAMMPS text dump. Measured, each as wall and process CPU time (all threads):

  cli          `bedmix mix DUMP`: read + the paper's four methods on three axes + fits + output files,
               plots made with gnuplot
  cli-noplot   the same with gnuplot off PATH (plot scripts written, not run): what the CLI computes
  read         bedmix.read_frames(DUMP): the reader alone (the same io::FrameReader as the CLI)
  mix          bedmix.mix(DUMP): the CLI's data flow (io::mix_files) called from Python
  hand-over    bedmix.Frame(positions, ids=...) for both frames: the copy of numpy arrays into frames
  analysis     bedmix.Analysis().add() of both frames + fit(): the analysis from arrays

The claim to check: hand-over + analysis (the module on arrays) <= cli-noplot - read (the CLI's analysis),
and mix ~ cli. Run (after `cmake --build --preset release`):

    PYTHONPATH=build/release/python python3 bench/python/bench_python.py [--particles N] [--repeat R]
"""
import argparse
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import bedmix

ROOT = Path(__file__).resolve().parents[2]
CLI = os.environ.get("BEDMIX_CLI", str(ROOT / "build" / "release" / "bin" / "bedmix"))
EDGE = 0.0955  # m: 10^6 particles of 1 mm at a solids fraction ~0.6


def frames(n, seed=20090101):
    rng = np.random.default_rng(seed)
    first = rng.uniform(0.0, EDGE, size=(n, 3))
    second = np.clip(first + 2e-3 * rng.standard_normal((n, 3)), 0.0, EDGE)
    return first, second


def write_dump(path, positions_by_frame, times):
    """A LAMMPS text dump (ITEM: TIME included, as bedmix's own writer), positions at 9 digits."""
    n = len(positions_by_frame[0])
    ids = np.arange(1, n + 1)
    with open(path, "w") as f:
        for step, (p, t) in enumerate(zip(positions_by_frame, times)):
            f.write(f"ITEM: TIME\n{t!r}\nITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{n}\n")
            f.write(f"ITEM: BOX BOUNDS ff ff ff\n0 {EDGE!r}\n0 {EDGE!r}\n0 {EDGE!r}\n")
            f.write("ITEM: ATOMS id type x y z radius\n")
            table = np.column_stack([ids, np.ones(n), p, np.full(n, 5e-4)])
            np.savetxt(f, table, fmt=["%d", "%d", "%.9g", "%.9g", "%.9g", "%g"])


def children_cpu():
    u = resource.getrusage(resource.RUSAGE_CHILDREN)
    return u.ru_utime + u.ru_stime


def timed(fn):
    """(result, wall s, process CPU s) of fn(); CPU includes every thread (and children for the CLI)."""
    w0, c0, k0 = time.perf_counter(), time.process_time(), children_cpu()
    result = fn()
    return result, time.perf_counter() - w0, (time.process_time() - c0) + (children_cpu() - k0)


def machine():
    model = next((l.split(":", 1)[1].strip() for l in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines()
                  if l.startswith("Model name")), platform.processor())
    return f"{model}, {os.cpu_count()} CPUs, Python {platform.python_version()}, bedmix {bedmix.__version__}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--particles", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=2, help="runs of each path; the table shows the fastest wall")
    args = parser.parse_args()

    first, second = frames(args.particles)
    ids = np.arange(1, args.particles + 1)
    times = [0.0, 0.05]
    rows = {}
    with tempfile.TemporaryDirectory(prefix="bench-python-") as tmp:
        dump = Path(tmp) / "frames.lammpstrj"
        write_dump(dump, [first, second], times)
        # the dump's positions as the reader sees them (9 digits), so that both paths analyse the same numbers
        read = bedmix.read_frames(dump)
        p0, p1 = np.array(read[0].positions), np.array(read[1].positions)
        del read

        def cli(plots=True):
            env = None if plots else {**os.environ, "PATH": "/nonexistent"}
            r = subprocess.run([CLI, "-q", "mix", str(dump), "--out", str(Path(tmp) / "cli")], capture_output=True, text=True,
                               env=env)
            if r.returncode != 0:
                sys.exit(f"bedmix mix failed: {r.stderr}")

        def hand_over():
            return [bedmix.Frame(p0, ids=ids, time=times[0], box=[[0] * 3, [EDGE] * 3]),
                    bedmix.Frame(p1, ids=ids, time=times[1], box=[[0] * 3, [EDGE] * 3])]

        def analysis(fr):
            a = bedmix.Analysis()
            for f in fr:
                a.add(f)
            return a.fit()

        load_before = os.getloadavg()
        for _ in range(args.repeat):
            for name, fn in [("cli", cli), ("cli-noplot", lambda: cli(plots=False)), ("read", lambda: bedmix.read_frames(dump)),
                             ("mix", lambda: bedmix.mix(dump).curves), ("hand-over", hand_over)]:
                result, wall, cpu = timed(fn)
                rows.setdefault(name, []).append((wall, cpu))
                if name == "hand-over":
                    made = result
                    py_curves, wall, cpu = timed(lambda: analysis(made))
                    rows.setdefault("analysis", []).append((wall, cpu))
                    del made
                if name == "mix":
                    mix_curves = result
        load_after = os.getloadavg()

    # the same numbers by both paths (the dump's 9 digits are what both analyse)
    for a, b in zip(py_curves, mix_curves):
        assert (a.method, a.axis) == (b.method, b.axis) and np.array_equal(a.index, b.index), (a, b)

    best = {k: min(v) for k, v in rows.items()}
    print(f"machine: {machine()}")
    print(f"date: {time.strftime('%Y-%m-%d %H:%M %Z')}; load average before {load_before[0]:.1f}, after {load_after[0]:.1f}")
    print(f"{args.particles} particles, 2 frames, the paper's four methods on x, y, z; fastest of {args.repeat} (wall, CPU s)")
    print(f"| path | wall (s) | CPU (s) |\n|---|---|---|")
    labels = {"cli": "CLI `bedmix mix DUMP` (read + analysis + fits + files + gnuplot plots)",
              "cli-noplot": "CLI `bedmix mix DUMP`, gnuplot not on PATH (read + analysis + fits + files)", "read": "bedmix.read_frames(DUMP) (the reader alone)",
              "mix": "bedmix.mix(DUMP) (the CLI's data flow from Python)",
              "hand-over": "bedmix.Frame() x 2 from numpy (the array hand-over)",
              "analysis": "bedmix.Analysis().add() x 2 + fit() (the analysis from arrays)"}
    for k in ["cli", "cli-noplot", "read", "mix", "hand-over", "analysis"]:
        print(f"| {labels[k]} | {best[k][0]:.3f} | {best[k][1]:.3f} |")
    cli_analysis = (best["cli-noplot"][0] - best["read"][0], best["cli-noplot"][1] - best["read"][1])
    module = (best["hand-over"][0] + best["analysis"][0], best["hand-over"][1] + best["analysis"][1])
    print(f"| CLI analysis = cli-noplot - read | {cli_analysis[0]:.3f} | {cli_analysis[1]:.3f} |")
    print(f"| module on arrays = hand-over + analysis | {module[0]:.3f} | {module[1]:.3f} |")


if __name__ == "__main__":
    main()
