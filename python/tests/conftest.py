"""Shared fixtures: the repository's paths, the CLI binary, generated motions."""

import os
import pathlib
import subprocess

import numpy as np
import pytest

import myoinverse as mi

ROOT = pathlib.Path(__file__).resolve().parents[2]
PLANAR = ROOT / "models" / "planar_arm" / "planar_arm.ron"


def cli_binary():
    given = os.environ.get("MYOINVERSE_CLI")
    path = pathlib.Path(given or ROOT / "target" / "release" / "myoinverse")
    if not path.exists():
        if given:  # CI names the binary: a missing one is a failure, not a skip
            pytest.fail(f"MYOINVERSE_CLI={given}: no such binary")
        pytest.skip(f"the CLI binary {path} is not built (cargo build --release)")
    return path


def run_cli(*args):
    """Runs the CLI; returns its completed process (exit 0 or 4 accepted: 4 is a solve with
    infeasible samples or faults, results written)."""
    p = subprocess.run([str(cli_binary()), *map(str, args)], capture_output=True, text=True)
    assert p.returncode in (0, 4), p.stderr
    return p


def read_csv(path):
    """A CSV file as (names, dict name -> float array or list of str), as the CLI wrote it."""
    lines = pathlib.Path(path).read_text().splitlines()
    names = lines[0].split(",")
    rows = [line.split(",") for line in lines[1:]]
    out = {}
    for c, name in enumerate(names):
        cells = [r[c] for r in rows]
        try:
            out[name] = np.array([float(x) if x != "" else np.nan for x in cells])
        except ValueError:
            out[name] = cells
    return names, out


@pytest.fixture(scope="session")
def arm():
    return mi.Model.bundled("happee1994_arm")


@pytest.fixture(scope="session")
def planar():
    return mi.Model.from_file(PLANAR)


@pytest.fixture(scope="session")
def reference_motion_csv(tmp_path_factory):
    """The paper's reference movement: the bundled arm simulated by the CLI from
    models/happee1994_arm.reference_inputs.csv."""
    path = tmp_path_factory.mktemp("ref") / "reference_motion.csv"
    run_cli("simulate", "happee1994_arm", "--inputs", ROOT / "models" / "happee1994_arm.reference_inputs.csv",
            "-o", path)
    return path


@pytest.fixture(scope="session")
def planar_motion_csv(planar, tmp_path_factory):
    """A planar-arm reach (minimum jerk of both DOFs) written as MOTION.csv."""
    motion = mi.Motion.minimum_jerk(planar, [0.0, 0.3], [1.0, 1.8], 0.1, 0.5, 0.01, 0.8)
    path = tmp_path_factory.mktemp("planar") / "planar_motion.csv"
    path.write_text(motion.to_csv())
    return path
