"""The Python module against the CLI: the same numbers, the same errors."""

import pathlib
import pickle
import threading
import time

import numpy as np
import pytest

import myoinverse as mi
from conftest import PLANAR, ROOT, read_csv, run_cli

# The CLI writes 12 significant digits, so a value read back from its CSV differs from the
# double it came from by at most half a unit in the 12th digit: 5e-12 relative.
REL = 1e-11


def assert_columns_match(solution, csv_path):
    """Every column of the CLI's CSV equals the Python solution's (text columns exactly), and
    the CSV text the module writes is the CLI's byte for byte."""
    names, cli = read_csv(csv_path)
    assert names == solution.names
    for name in names:
        ours = solution[name]
        if isinstance(cli[name], list):
            assert ours == cli[name], name
            continue
        theirs = cli[name]
        assert ours.shape == theirs.shape, name
        same_nan = np.isnan(ours) == np.isnan(theirs)
        assert same_nan.all(), name
        ok = ~np.isnan(theirs)
        np.testing.assert_allclose(ours[ok], theirs[ok], rtol=REL, atol=1e-12, err_msg=name)
    assert solution.to_csv() == pathlib.Path(csv_path).read_text()


def test_paper_arm_equals_cli(arm, reference_motion_csv, tmp_path):
    out = tmp_path / "solution.csv"
    run_cli("solve", "happee1994_arm", reference_motion_csv, "-o", out)
    motion = mi.Motion.from_file(reference_motion_csv, arm)
    solution = mi.solve(arm, motion)
    assert_columns_match(solution, out)
    assert solution.force.shape == (motion.samples, 2)
    np.testing.assert_array_equal(solution.force[:, 0], solution["anteflexor.force"])
    np.testing.assert_array_equal(solution.force[:, 1], solution["retroflexor.force"])
    assert solution.status == read_csv(out)[1]["status"]
    d = solution.diagnostics
    assert d["limb_evaluations"] == motion.samples and d["infeasible"] == [] and d["faults"] == []
    assert d["max_residual"] < 1e-9


def test_paper_arm_from_arrays_equals_cli(arm, reference_motion_csv, tmp_path):
    """A Motion made from numpy arrays (the CSV's numbers) solves as the CLI solves the file."""
    out = tmp_path / "solution.csv"
    run_cli("solve", "happee1994_arm", reference_motion_csv, "-o", out)
    _, m = read_csv(reference_motion_csv)
    motion = mi.Motion(arm, m["time"], m["shoulder"], m["shoulder.vel"], m["shoulder.acc"])
    assert_columns_match(mi.solve(arm, motion), out)


def test_paper_arm_options_equal_cli(arm, reference_motion_csv, tmp_path):
    """criterion, dt and static mode mean what the CLI's options mean."""
    cases = [
        (["--criterion", "power(p: 3.0)"], dict(criterion="power(p: 3.0)")),
        (["--dt", "0.02"], dict(dt=0.02)),
        (["--static"], dict(static=True)),
    ]
    motion = mi.Motion.from_file(reference_motion_csv, arm)
    for flags, kwargs in cases:
        out = tmp_path / "solution.csv"
        run_cli("solve", "happee1994_arm", reference_motion_csv, "-o", out, *flags)
        assert_columns_match(mi.solve(arm, motion, **kwargs), out)


def test_simulate_equals_cli(arm, reference_motion_csv):
    _, inputs = read_csv(ROOT / "models" / "happee1994_arm.reference_inputs.csv")
    u = np.column_stack([inputs[m] for m in arm.muscles])
    sim = mi.simulate(arm, inputs["time"], u, dt=0.01)
    assert sim.to_csv() == pathlib.Path(reference_motion_csv).read_text()
    assert sim.force.shape == (sim.samples, 2)
    # the simulated motion solves back: its residual is tiny
    assert mi.solve(arm, sim.motion).diagnostics["max_residual"] < 1e-9


def test_planar_arm_equals_cli(planar, planar_motion_csv, tmp_path):
    out = tmp_path / "solution.csv"
    run_cli("solve", PLANAR, planar_motion_csv, "-o", out)
    solution = mi.solve(planar, mi.Motion.from_file(planar_motion_csv, planar))
    assert_columns_match(solution, out)
    assert solution.force.shape == (81, 6)
    assert solution.muscles == planar.muscles


def test_planar_geometry_equals_cli(planar, planar_motion_csv, tmp_path):
    out = tmp_path / "geometry.csv"
    run_cli("geometry", PLANAR, planar_motion_csv, "-o", out)
    g = mi.geometry(planar, mi.Motion.from_file(planar_motion_csv, planar, coordinates_only=True))
    assert_columns_match(g, out)
    assert g.lengths.shape == (81, 6)


def test_smoothing_equals_cli(planar, planar_motion_csv, tmp_path):
    """Positions only, smoothed in the solve: as `solve --smooth spline` and `--lowpass 6`."""
    positions = tmp_path / "angles.csv"
    _, m = read_csv(planar_motion_csv)
    lines = ["time," + ",".join(planar.dofs)]
    lines += [",".join(repr(float(x)) for x in row)
              for row in zip(m["time"], *(m[d] for d in planar.dofs))]
    positions.write_text("\n".join(lines) + "\n")
    q = np.column_stack([m[d] for d in planar.dofs])
    for flags, kwargs in [(["--smooth", "spline"], dict(smooth="spline")), (["--lowpass", "6"], dict(lowpass=6.0))]:
        out = tmp_path / "solution.csv"
        run_cli("solve", PLANAR, positions, "-o", out, *flags)
        from_file = mi.Motion.from_file(positions, planar, **kwargs)
        assert_columns_match(mi.solve(planar, from_file), out)
        from_arrays = mi.Motion(planar, m["time"], q, **kwargs)
        assert_columns_match(mi.solve(planar, from_arrays), out)


def test_model_api(arm, planar):
    assert arm.dofs == ["shoulder"]
    assert arm.muscles == ["anteflexor", "retroflexor"]
    p = planar.muscle_parameters("biceps")
    assert p["fmax"] == 600.0
    assert p["spanned_dofs"] == ["shoulder_flexion", "elbow_flexion"]
    assert p["states"] == ["excitation", "active_state", "lce"]
    with pytest.raises(mi.Error, match="no muscle `bicep`"):
        planar.muscle_parameters("bicep")
    with pytest.raises(mi.Error, match="no bundled model"):
        mi.Model.bundled("nope")


def test_misspelt_field_raises_with_location(tmp_path):
    """A model file with a misspelt field: the CLI's message, file:line:column included."""
    text = (ROOT / "models" / "happee1994_arm.ron").read_text()
    assert "fmax:" in text
    bad = tmp_path / "bad.ron"
    bad.write_text(text.replace("fmax:", "fmaxx:", 1))
    with pytest.raises(mi.Error) as caught:
        mi.Model.from_file(bad)
    message = str(caught.value)
    line = next(i + 1 for i, l in enumerate(bad.read_text().splitlines()) if "fmaxx" in l)
    assert message.startswith(f"{bad}:{line}:"), message
    assert "fmaxx" in message
    assert caught.value.file == str(bad) and caught.value.line == line and caught.value.column > 0
    cli = run_cli_failing("solve", bad, "x.csv", "-o", tmp_path / "s.csv")
    assert message in cli


def run_cli_failing(*args):
    import subprocess

    from conftest import cli_binary

    p = subprocess.run([str(cli_binary()), *map(str, args)], capture_output=True, text=True)
    assert p.returncode == 3, p.stderr
    return p.stderr


def test_bad_inputs_raise(arm, planar, tmp_path):
    with pytest.raises(mi.Error, match="no such file|No such file"):
        mi.Model.from_file(tmp_path / "missing.ron")
    t = np.linspace(0, 1, 11)
    with pytest.raises(mi.Error, match="positions only"):
        mi.Motion(arm, t, np.zeros(11))
    with pytest.raises(mi.Error, match="not both"):
        mi.Motion(arm, t, np.zeros(11), smooth="spline", lowpass=6.0)
    with pytest.raises(mi.Error, match="22 values for 11 samples"):
        mi.Motion(arm, t, np.zeros(22), np.zeros(22), np.zeros(22))
    with pytest.raises(mi.Error, match="strictly increasing"):
        mi.Motion(arm, t[::-1], np.zeros(11), np.zeros(11), np.zeros(11))
    with pytest.raises(mi.Error, match="coordinates only"):
        mi.solve(planar, mi.Motion.coordinates(planar, t, np.zeros((11, 2))))
    bad = tmp_path / "motion.csv"
    bad.write_text("time,elbow\n0,0\n0.01,0\n")
    with pytest.raises(mi.Error, match="no column for the model's DOF"):
        mi.Motion.from_file(bad, arm)
    with pytest.raises(mi.Error, match=r"\[0, 1\]|0 and 1|in \[0"):
        mi.simulate(arm, [0.0, 0.5], [[0.0, 0.0], [2.0, 0.0]])


def test_pickle_round_trip(planar, planar_motion_csv):
    motion = mi.Motion.from_file(planar_motion_csv, planar)
    model2 = pickle.loads(pickle.dumps(planar))
    motion2 = pickle.loads(pickle.dumps(motion))
    assert model2.muscles == planar.muscles
    np.testing.assert_array_equal(motion2.accelerations, motion.accelerations)
    a, b = mi.solve(planar, motion), mi.solve(model2, motion2)
    assert a.to_csv() == b.to_csv()


def test_threads_give_identical_results(planar, planar_motion_csv):
    """Solves in Python threads (the GIL released) give the serial results bit for bit."""
    motion = mi.Motion.from_file(planar_motion_csv, planar)
    models = [planar, planar.with_criterion("power(p: 3.0)"), planar.with_criterion("power(p: 2.0, normalise: fmax)")] * 2
    serial = [mi.solve(m, motion).force for m in models]
    results = [None] * len(models)

    def work(i):
        results[i] = mi.solve(models[i], motion).force

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(models))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(serial, results):
        np.testing.assert_array_equal(a, b)
    assert not np.array_equal(serial[0], serial[1])  # the criteria differ, so must the forces


def test_gil_released_during_solve(planar):
    """While one thread is inside a solve, the main thread keeps running Python: between the
    solve's start and end the main thread's longest pause is a small part of the solve (were
    the GIL held, the main thread would not run at all in that interval)."""
    # long enough (7,500 samples) that the solve takes well over the 30 ms the test needs
    # (2,000 samples took 30 ms once the quadrature's Newton search landed)
    motion = mi.Motion.minimum_jerk(planar, [0.0, 0.3], [1.0, 1.8], 0.1, 0.5, 0.004, 30.0)
    started = threading.Event()
    span = []

    def work():
        started.set()
        t0 = time.perf_counter()
        mi.solve(planar, motion)
        span.extend([t0, time.perf_counter()])

    t = threading.Thread(target=work)
    t.start()
    started.wait()
    stamps = []
    while t.is_alive():
        stamps.append(time.perf_counter())
    t.join()
    t0, t1 = span
    assert t1 - t0 > 0.03, "the solve is too short to tell"
    inside = [t0] + [s for s in stamps if t0 < s < t1] + [t1]
    longest_pause = max(np.diff(inside))
    assert longest_pause < 0.5 * (t1 - t0), (longest_pause, t1 - t0, len(inside))


def test_to_pandas(arm, reference_motion_csv):
    pd = pytest.importorskip("pandas")
    s = mi.solve(arm, mi.Motion.from_file(reference_motion_csv, arm))
    df = s.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == s.names
    np.testing.assert_array_equal(df["anteflexor.force"].to_numpy(), s["anteflexor.force"])


def test_osim_model_equals_cli(tmp_path):
    """An OpenSim model and a .mot in degrees, static mode with OpenSim's filter: as the CLI."""
    osim = ROOT / "tests" / "data" / "opensim" / "arm26.osim"
    mot = ROOT / "tests" / "data" / "opensim" / "arm26_InverseKinematics.mot"
    model = mi.Model.from_file(osim)
    ron = mi.Model.from_file(ROOT / "models" / "arm26" / "arm26.ron")
    assert model.dofs == ron.dofs and model.muscles == ron.muscles
    out = tmp_path / "so.csv"
    run_cli("solve", osim, mot, "--static", "--lowpass", "6", "--start", "0.25", "--end", "0.5", "-o", out)
    motion = mi.Motion.from_file(mot, model, lowpass=6.0, start=0.25, end=0.5)
    assert_columns_match(mi.solve(model, motion, static=True), out)


def test_parallel_muscles_give_the_serial_bits(planar):
    """One trial's muscles over the cores (``parallel_muscles=True``) give the serial solve's
    numbers bit for bit: the planar arm's six muscles copied four times (24 muscles, enough
    for the stages to split them)."""
    import re

    text = PLANAR.read_text()
    head, rest = text.split("    muscles: [\n", 1)
    block, tail = rest.split("\n    ],\n", 1)
    copies = [re.sub(r'name: "(\w+)"', rf'name: "\1_{c}"', block) for c in range(4)]
    model = mi.Model.from_text(head + "    muscles: [\n" + ",\n".join(c.rstrip(",") for c in copies)
                               + "\n    ],\n" + tail, str(PLANAR))
    assert len(model.muscles) == 24
    motion = mi.Motion.minimum_jerk(model, [0.0, 0.3], [1.0, 1.8], 0.1, 0.5, 0.01, 0.6)
    serial = mi.solve(model, motion)
    parallel = mi.solve(model, motion, parallel_muscles=True)
    assert serial.to_csv() == parallel.to_csv()
    np.testing.assert_array_equal(serial.force, parallel.force)
    assert np.isfinite(serial.force).all()
