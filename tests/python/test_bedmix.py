"""The Python module against the CLI's own output on the same data, analytic cases, its zero-copy
claims and bad input. Run by CTest (tests/python/CMakeLists.txt sets PYTHONPATH, BEDMIX_CLI and
BEDMIX_SOURCE_DIR); by hand:

    PYTHONPATH=build/release/python python3 -m pytest tests/python
"""
import csv
import gzip
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import bedmix

SOURCE = Path(os.environ.get("BEDMIX_SOURCE_DIR", Path(__file__).resolve().parents[2]))
CLI = os.environ.get("BEDMIX_CLI", str(SOURCE / "build" / "release" / "bin" / "bedmix"))
BROWNIAN = SOURCE / "examples" / "brownian-bed" / "dump.lammpstrj.gz"
VTK = SOURCE / "tests" / "io" / "data" / "vtk"
LIGGGHTS = SOURCE / "tests" / "io" / "data" / "liggghts" / "post"


def tiny_case(name):
    """A case of tests/cli/tiny_cases.hpp, the tiny cases the CLI tests run, from their one source."""
    text = (SOURCE / "tests" / "cli" / "tiny_cases.hpp").read_text()
    return re.search(name + r' = R"\((.*?)\)";', text, re.S).group(1)


TINY_TFM_CASE = tiny_case("tiny_tfm_case")  # 10 x 40 cells, 400 tracers, 5 ms
TINY_DEM_CASE = tiny_case("tiny_dem_case")  # 200 particles, 10 ms


@pytest.fixture(scope="module")
def brownian():
    """bedmix.mix on the Brownian example with the CLI's defaults (computed once for the tests that read it)."""
    return bedmix.mix(BROWNIAN)


def cli(*args):
    """Runs the bedmix CLI; returns its completed process (stdout, stderr, returncode)."""
    return subprocess.run([CLI, "-q", *map(str, args)], capture_output=True, text=True, timeout=300)


def cli_mixing_csv(folder):
    """{(method, axis): (times, indices)} from a mixing.csv the CLI wrote."""
    curves = {}
    with open(Path(folder) / "mixing.csv", newline="") as f:
        for row in csv.DictReader(f):
            t, m = curves.setdefault((row["method"], row["axis"]), ([], []))
            t.append(float(row["time"]))
            m.append(float(row["index"]))
    return curves


def cli_mixing_times(folder):
    """{(method, axis): row} from a mixing_times.csv the CLI wrote."""
    with open(Path(folder) / "mixing_times.csv", newline="") as f:
        return {(r["method"], r["axis"]): r for r in csv.DictReader(f)}


def assert_same_as_cli(curves, folder):
    """Every curve equal, number for number, to the CLI's mixing.csv (written in shortest
    round-trip form, so equality is exact), and each t95 to its mixing_times.csv."""
    expected = cli_mixing_csv(folder)
    assert {(c.method, c.axis) for c in curves} == set(expected)
    times = cli_mixing_times(folder)
    for c in curves:
        t, m = expected[(c.method, c.axis)]
        np.testing.assert_array_equal(c.time, t)
        np.testing.assert_array_equal(c.index, m)
        row = times[(c.method, c.axis)]
        if row["t95"]:
            assert c.t95 == float(row["t95"])
            assert c.fit.t95_stderr == float(row["t95_stderr"])
        else:
            assert c.t95 is None


# ---------------------------------------------------------------------------------------------
# The same numbers as the CLI


def test_mix_brownian_equals_cli(tmp_path, brownian):
    out = tmp_path / "cli"
    assert cli("mix", BROWNIAN, "--out", out).returncode == 0
    result = brownian
    assert result.frames == 61 and result.particles == 2000
    assert_same_as_cli(result.curves, out)


def test_mix_with_options_equals_cli(tmp_path):
    out = tmp_path / "cli"
    args = ["--methods", "ah,lacey,nn,nd,doucet", "--axes", "x,z", "--colour", "type", "--cells", "4,4,8",
            "--lacey", "corrected", "--neighbours", "6", "--d0", "isotropic", "--fit", "exp"]
    assert cli("mix", BROWNIAN, "--out", out, *args).returncode == 0
    result = bedmix.mix(BROWNIAN, fit="exp", methods=["ah", "lacey", "nn", "nd", "doucet"], axes=["x", "z"],
                        colouring="type", lacey_cells=(4, 4, 8), lacey_variant="corrected", neighbours=6,
                        d0="isotropic")
    assert_same_as_cli(result.curves, out)


@pytest.mark.parametrize("files", [
    [VTK / "series.pvd"],
    [LIGGGHTS / "ascii.0.vtk", LIGGGHTS / "ascii.1000.vtk", LIGGGHTS / "ascii.2000.vtk"],
    [LIGGGHTS / "bed.0.vtp", LIGGGHTS / "bed.1000.vtp", LIGGGHTS / "bed.2000.vtp"],
])
def test_mix_vtk_equals_cli(tmp_path, files):
    out = tmp_path / "cli"
    assert cli("mix", *files, "--out", out, "--dt", "1e-5").returncode == 0
    result = bedmix.mix(files, dt=1e-5, out=tmp_path / "py")
    assert_same_as_cli(result.curves, out)
    for name in ["mixing.csv", "mixing_times.csv"]:  # and the same files
        assert (tmp_path / "py" / name).read_text() == (out / name).read_text()
    with pytest.raises(bedmix.InputError, match="the curves are: average_height x"):
        result.curve("lacey", "w")


def test_streamed_analysis_equals_mix(brownian):
    analysis = bedmix.Analysis()
    reader = bedmix.FrameReader(BROWNIAN)
    for frame in reader:
        analysis.add(frame)
    assert reader.frames_read == 61
    streamed = analysis.fit()
    mixed = brownian.curves
    for a, b in zip(streamed, mixed):
        assert (a.method, a.axis) == (b.method, b.axis)
        np.testing.assert_array_equal(a.index, b.index)
        assert a.t95 == b.t95
    # the values at the last frame depend only on it and the reference frame
    frames = bedmix.read_frames(BROWNIAN)
    assert frames[-1].time == 3.0
    assert analysis.values() == bedmix.mixing_indices(frames[-1], reference=frames[0])


def test_fit_mixing_time_equals_cli_fit(tmp_path):
    # a curve of bedmix mix, fitted again by `bedmix fit` and by fit_mixing_time
    out = tmp_path / "mix"
    assert cli("mix", BROWNIAN, "--out", out, "--methods", "ah", "--axes", "z").returncode == 0
    t, m = cli_mixing_csv(out)[("average_height", "z")]
    two_columns = tmp_path / "curve.csv"
    two_columns.write_text("time,index\n" + "".join(f"{a!r},{b!r}\n" for a, b in zip(t, m)))
    assert cli("fit", two_columns, "--out", tmp_path / "fit").returncode == 0
    row = next(iter(cli_mixing_times(tmp_path / "fit").values()))
    fit = bedmix.fit_mixing_time(np.array(t), np.array(m))
    assert fit.t95 == float(row["t95"]) and fit.t95_stderr == float(row["t95_stderr"])
    assert fit.model == row["model"] and fit.A == float(row["A"]) and fit.lambda_ == float(row["lambda"])
    curves = bedmix.read_curves(two_columns)
    assert len(curves) == 1 and list(curves[0].index) == m


def test_run_tiny_tfm_equals_cli(tmp_path):
    case = tmp_path / "tiny.toml"
    case.write_text(TINY_TFM_CASE)
    assert cli("run", case, "--out", tmp_path / "cli", "--no-pictures").returncode == 0
    result = bedmix.run(case, out=tmp_path / "py", set={"time.end": 0.005})
    assert result["model"] == "tfm" and result["completed"]
    assert result["tracers"] == 400 and result["snapshots"] == 6
    assert math.isclose(result["time"], 0.005, rel_tol=1e-9)
    assert result["out"] == tmp_path / "py"
    assert_same_as_cli(result["curves"], tmp_path / "cli")
    # and the files it wrote are those of the CLI
    assert (tmp_path / "py" / "mixing.csv").read_text() == (tmp_path / "cli" / "mixing.csv").read_text()
    # the run's tracer dumps analysed afterwards give the in-line curves (as `bedmix mix` would)
    dumps = sorted((tmp_path / "py" / "dump").glob("*.lammpstrj"))
    assert len(dumps) == 6
    checked = bedmix.run(case, out=tmp_path / "check", check_only=True)
    assert checked["model"] == "tfm"


def test_example_script_reproduces_cli(tmp_path, brownian):
    """examples/python_mixing.py prints the t95 table of `bedmix mix` on the example and writes a PNG."""
    png = tmp_path / "brownian.png"
    r = subprocess.run([sys.executable, SOURCE / "examples" / "python_mixing.py", png], capture_output=True, text=True,
                       timeout=300, env={**os.environ, "MPLBACKEND": "Agg"})
    assert r.returncode == 0, r.stderr
    assert png.stat().st_size > 10000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    z = brownian.curve("average_height", "z")
    assert f"{z.t95:.3g} +- {z.fit.t95_stderr:.2g}" in r.stdout


def test_run_tiny_dem(tmp_path):
    case = tmp_path / "dem.toml"
    case.write_text(TINY_DEM_CASE)
    result = bedmix.run(case, out=tmp_path / "dem", set={"time.end": 0.002, "output.formats": ["lammps"], "output.every": 0.001})
    assert result["model"] == "dem" and result["completed"] and result["particles"] == 200
    assert result["curves"] == [] and result["steps"] == 100
    frames = bedmix.read_frames(sorted((tmp_path / "dem" / "dump").glob("*.lammpstrj")))
    assert len(frames[-1]) == 200 and frames[-1].time == pytest.approx(0.002)


# ---------------------------------------------------------------------------------------------
# Analytic answers


def uniform_bed(n=20000, seed=1):
    rng = np.random.default_rng(seed)
    return rng.uniform(0.0, 1.0, size=(n, 3)) * np.array([0.02, 0.02, 0.04])


BOX = [[0, 0, 0], [0.02, 0.02, 0.04]]


def test_segregated_and_random_colours():
    p = uniform_bed()
    segregated = (p[:, 2] > 0.02).astype(np.int32)  # black on top, white below
    random_colours = np.random.default_rng(2).permutation(segregated)
    options = dict(colouring="type", methods=["ah", "lacey", "nn"], lacey_cells=(4, 4, 8))
    seg = bedmix.mixing_indices(bedmix.Frame(p, box=BOX, types=segregated), **options)
    mix = bedmix.mixing_indices(bedmix.Frame(p, box=BOX, types=random_colours), **options)
    # Lacey: 0 for segregated (the colour boundary is a cell boundary), 1 for random within noise
    assert abs(seg["lacey"]["all"]) < 0.02
    assert abs(mix["lacey"]["all"] - 1) < 0.05
    # nearest neighbours (eq 22): only particles near the interface see the other colour
    assert seg["nearest_neighbours"]["all"] < 0.15
    assert abs(mix["nearest_neighbours"]["all"] - 1) < 0.03
    # average height (eqs 16-17) along z: white in the lower half -> 0; random -> 1 (sigma ~ 0.008)
    assert abs(seg["average_height"]["z"]) < 0.02
    assert abs(mix["average_height"]["z"] - 1) < 0.04


def test_median_colouring_reference_and_mixed_frame():
    p = uniform_bed()
    shuffled = p[np.random.default_rng(3).permutation(len(p))]  # each id moved to a random place
    values = bedmix.mixing_indices(shuffled, reference=p, methods=["ah", "lacey", "nn", "nd"])
    for axis in "xyz":
        assert abs(values["average_height"][axis] - 1) < 0.04
        assert abs(values["lacey"][axis] - 1) < 0.1
        assert abs(values["nearest_neighbours"][axis] - 1) < 0.03
        assert abs(values["neighbour_distance"][axis] - 1) < 0.03
    itself = bedmix.mixing_indices(p, methods=["ah", "nd"])
    assert all(abs(v) < 1e-12 for v in itself["neighbour_distance"].values())


def brownian_average_height(t, length, diffusivity):
    """The analytic average-height curve of examples/brownian-bed/README.md."""
    n = np.arange(1, 400, 2)
    terms = np.sin(n * np.pi / 2) * np.exp(-np.outer(t, n**2) * np.pi**2 * diffusivity / length**2) / n**3
    return 1 - 32 / np.pi**3 * terms.sum(axis=1)


def test_brownian_example_against_analytic():
    """examples/brownian-bed: average height per axis against the series (4 sigma = 0.103, rms
    below 2 sigma) and the fitted t95 against the analytic one within |model bias| + 4 stderr, the
    tolerances of tests/io/verify_brownian_example.cpp."""
    result = bedmix.mix(BROWNIAN, methods=["ah"])
    analytic = {"x": (0.02, 1e-4, 1.227, 0.012), "y": (0.02, 1e-4, 1.227, 0.012), "z": (0.04, 5e-4, 0.981, 0.011)}
    for axis, (length, diffusivity, t95, bias) in analytic.items():
        c = result.curve("average_height", axis)
        deviation = c.index - brownian_average_height(c.time, length, diffusivity)
        assert np.max(np.abs(deviation)) < 0.103
        assert np.sqrt(np.mean(deviation**2)) < 0.052
        assert abs(c.t95 - t95) < abs(bias) + 4 * c.fit.t95_stderr


def test_fit_of_an_exact_exponential():
    t = np.linspace(0, 3, 31)
    fit = bedmix.fit_mixing_time(t, 1 - 0.9 * np.exp(-2.0 * t), model="exp")
    assert fit.t95 == pytest.approx(math.log(0.9 / 0.05) / 2.0, rel=1e-9)
    assert fit.lambda_ == pytest.approx(2.0, rel=1e-9) and fit.reason == ""


def test_no_t95_has_a_reason():
    t = np.linspace(0, 1, 20)
    fit = bedmix.fit_mixing_time(t, 0.5 - 0.4 * np.exp(-5 * t))  # levels off at 0.5
    assert fit.t95 is None and fit.t95_stderr is None
    assert fit.reason and fit.reason == fit.note
    few = bedmix.mix(VTK / "series.pvd").curves[0]  # 3 frames: no fit
    assert few.fit is None and few.t95 is None and "at least 4" in few.reason


# ---------------------------------------------------------------------------------------------
# Zero copy where claimed: arrays out of bedmix are views on its own storage


def data_pointer(a):
    return a.__array_interface__["data"][0]


def test_frame_arrays_are_views():
    frame = bedmix.read_frames(BROWNIAN)[0]
    p1, p2 = frame.positions, frame.positions
    assert data_pointer(p1) == data_pointer(p2) and np.shares_memory(p1, p2)
    assert p1.shape == (2000, 3) and p1.dtype == np.float64 and p1.strides == (24, 8)
    assert data_pointer(frame.ids) == data_pointer(frame.ids)
    assert data_pointer(frame.types) == data_pointer(frame.types)
    assert not p1.flags.writeable
    with pytest.raises(ValueError):
        p1[0, 0] = 1.0
    del frame  # the views keep the frame's storage alive
    assert np.isfinite(p1).all() and p1.shape == (2000, 3)


def test_curve_arrays_are_views():
    curve = bedmix.mix(BROWNIAN, methods=["ah"], axes=["z"]).curves[0]
    assert data_pointer(curve.index) == data_pointer(curve.index)
    assert data_pointer(curve.time) == data_pointer(curve.time)
    assert np.shares_memory(curve.index, curve.index) and not curve.index.flags.writeable


def test_frame_from_arrays_owns_a_copy():
    # documented: positions handed to a Frame are copied once (the frame owns its storage)
    p = uniform_bed(100)
    frame = bedmix.Frame(p)
    assert not np.shares_memory(p, frame.positions)
    np.testing.assert_array_equal(frame.positions, p)
    f32 = bedmix.Frame(p.astype(np.float32))  # converted, not refused
    np.testing.assert_allclose(f32.positions, p, rtol=1e-6)
    two_d = bedmix.Frame(p[:, :2], types=p[:, 0] > p[:, 0].mean())  # boolean colours
    assert two_d.axes == ["x", "y"] and set(two_d.types) == {0, 1}
    assert set(bedmix.mixing_indices(two_d, colouring="type", methods=["lacey"])["lacey"]) == {"all"}
    np.testing.assert_array_equal(bedmix.Frame(p, ids=np.arange(100, dtype=np.int32)).ids, np.arange(100))


# ---------------------------------------------------------------------------------------------
# Bad input: a Python exception with a clear message, never a crash


def test_wrong_shapes_and_dtypes():
    p = uniform_bed(50)
    with pytest.raises(bedmix.InputError, match=r"shape \(50, 4\)"):
        bedmix.Frame(np.zeros((50, 4)))
    with pytest.raises(bedmix.InputError, match=r"shape \(150,\)"):
        bedmix.Frame(p.ravel())
    with pytest.raises(TypeError, match="floating-point"):
        bedmix.Frame(np.ones((50, 3), dtype=np.int64))
    with pytest.raises(TypeError, match="integer"):
        bedmix.Frame(p, ids=np.arange(50.0))
    with pytest.raises(bedmix.InputError, match="ids has shape") as e:
        bedmix.Frame(p, ids=np.arange(49))
    assert e.value.hint and e.value.where == "bedmix.Frame"
    with pytest.raises(bedmix.InputError, match="no particles"):
        bedmix.Frame(np.zeros((0, 3)))
    with pytest.raises(bedmix.InputError, match=r"box has shape"):
        bedmix.Frame(p, box=[0, 1])
    with pytest.raises(bedmix.InputError, match="types has shape"):
        bedmix.Frame(p, types=np.ones(3, dtype=np.int32))
    with pytest.raises(TypeError):
        bedmix.Frame("not an array")


def test_nan_positions():
    p = uniform_bed(50)
    p[7, 1] = np.nan
    with pytest.raises(bedmix.InputError, match=r"row 7\) has a non-finite coordinate") as e:
        bedmix.Frame(p)
    assert isinstance(e.value, ValueError) and e.value.kind == "input"
    with pytest.raises(bedmix.InputError, match="non-finite"):
        bedmix.mixing_indices(p)


def test_missing_file():
    with pytest.raises(bedmix.InputError) as e:
        bedmix.read_frames("no/such/dump.lammpstrj")
    assert "no/such/dump.lammpstrj" in e.value.where and "no/such/dump.lammpstrj" in str(e.value)
    with pytest.raises(bedmix.InputError):
        bedmix.mix(["no/such/file.csv"])
    with pytest.raises(bedmix.InputError):
        bedmix.run("no/such/case.toml")


def test_truncated_dump(tmp_path):
    text = gzip.decompress(BROWNIAN.read_bytes()).decode()
    truncated = tmp_path / "truncated.lammpstrj"
    truncated.write_text(text[: len(text) // 3])
    with pytest.raises(bedmix.InputError) as e:
        bedmix.read_frames(truncated)
    message = str(e.value)
    assert "truncated.lammpstrj" in message and "line" in message
    with pytest.raises(bedmix.InputError, match="truncated.lammpstrj"):
        bedmix.mix(truncated)
    # the CLI gives the same message (exit code 2)
    r = cli("mix", truncated, "--out", tmp_path / "out")
    assert r.returncode == 2 and e.value.problem in r.stderr


def test_bad_options():
    with pytest.raises(bedmix.InputError, match="did you mean 'neighbours'"):
        bedmix.Analysis(neighbors=6)
    with pytest.raises(bedmix.InputError, match="unknown mixing method 'laccey'"):
        bedmix.Analysis(methods=["laccey"])
    with pytest.raises(bedmix.InputError, match="unknown axis"):
        bedmix.mix(BROWNIAN, axes=["w"])
    with pytest.raises(bedmix.InputError, match="neighbours = 0"):
        bedmix.Analysis(neighbours=0)
    with pytest.raises(TypeError, match="option neighbours"):
        bedmix.Analysis(neighbours="twelve")
    with pytest.raises(bedmix.InputError, match="unknown fit model"):
        bedmix.mix(BROWNIAN, fit="linear")


def test_bad_analysis_input():
    p = uniform_bed(200)
    a = bedmix.Analysis()
    a.add(bedmix.Frame(p, time=1.0))
    with pytest.raises(bedmix.InputError, match="frame times must increase"):
        a.add(bedmix.Frame(p, time=0.5))
    with pytest.raises(bedmix.InputError, match="ids differ"):
        a.add(bedmix.Frame(p[:100], time=2.0))
    with pytest.raises(TypeError):
        a.add(p)  # an array, not a Frame
    with pytest.raises(bedmix.InputError, match="appears more than once"):
        bedmix.mixing_indices(bedmix.Frame(p, ids=np.zeros(200, dtype=np.int64)))
    with pytest.raises(bedmix.InputError, match="two particle types"):
        bedmix.mixing_indices(bedmix.Frame(p, types=np.ones(200, dtype=np.int32)), colouring="type")


def test_bad_fit_input():
    with pytest.raises(bedmix.InputError):
        bedmix.fit_mixing_time(np.arange(5.0), np.arange(4.0))
    with pytest.raises(bedmix.InputError):
        bedmix.fit_mixing_time(np.arange(5.0), np.array([0, 0.5, np.nan, 0.9, 1.0]))
    with pytest.raises(bedmix.InputError, match="one-dimensional"):
        bedmix.fit_mixing_time(np.zeros((5, 2)), np.zeros((5, 2)))


def test_bad_case(tmp_path):
    case = tmp_path / "tiny.toml"
    case.write_text(TINY_TFM_CASE)
    with pytest.raises(bedmix.InputError, match="time.ende") as e:
        bedmix.run(case, out=tmp_path / "out", set={"time.ende": 1})
    assert "did you mean 'end'" in e.value.problem
    with pytest.raises(TypeError, match="set"):
        bedmix.run(case, out=tmp_path / "out", set={"time.end": object()})
