"""DAS3 static optimisation, OpenSim 4.6 against myoinverse, side by side in one run.

Not part of the crate, its tests or CI: run it by hand in a throw-away venv that has OpenSim,

    python3 -m venv /tmp/osim && /tmp/osim/bin/pip install opensim numpy
    cargo build --release
    /tmp/osim/bin/python benches/opensim/das3_static_optimisation.py [DAS3.osim] [--repeat 3]

DAS3.osim defaults to ../shared/peers/das3/das3.osim beside this checkout (dasproject/DAS3,
Apache-2.0; models/das3/das3.ron is its import). Both tools solve the bundled anteflexion
(models/das3/anteflexion.mot, 101 frames at 100 Hz) by static optimisation of the same model:
OpenSim's AnalyzeTool with StaticOptimization (activation exponent 2, muscle physiology on, no
reserves, no filter: the file is exact) on das3.osim, and `myoinverse solve --static` on the
same das3.osim (imported as it is read; no constraint elements, as OpenSim's file has none),
each as a whole command (process start and model loading included). Prints the times, their
ratio, and how far the two results lie from each other (per-muscle force RMS over the frames).
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from arm26_static_optimisation import read_sto, static_optimisation_setup  # beside this file

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
BINARY = os.path.join(ROOT, "target", "release", "myoinverse")
MOTION = os.path.join(ROOT, "models", "das3", "anteflexion.mot")
DEFAULT_MODEL = os.path.join(os.path.dirname(ROOT), "shared", "peers", "das3", "das3.osim")




def opensim_static_optimisation(model_file, work):
    """OpenSim's AnalyzeTool on the bundled anteflexion; returns the force file."""
    import opensim as osim

    os.makedirs(work, exist_ok=True)
    setup = os.path.join(work, "setup.xml")
    with open(setup, "w") as f:
        f.write(static_optimisation_setup("das3", model_file, work, MOTION, 0, 1, False, -1, version="40000"))
    osim.AnalyzeTool(setup).run()
    return os.path.join(work, "das3_StaticOptimization_force.sto")


def best_of(repeat, command):
    """The fastest of `repeat` runs of a whole command (s)."""
    best = None
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run(command, check=True, capture_output=True)
        seconds = time.perf_counter() - start
        best = seconds if best is None else min(best, seconds)
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("model", nargs="?", default=DEFAULT_MODEL, help="das3.osim")
    parser.add_argument("--repeat", type=int, default=3, help="runs of each, the fastest is kept")
    args = parser.parse_args()
    if not os.path.exists(BINARY):
        sys.exit(f"{BINARY}: build it first (cargo build --release)")
    if not os.path.exists(args.model):
        sys.exit(f"{args.model}: no such file (give the path of DAS3's das3.osim)")
    model = os.path.abspath(args.model)
    work = tempfile.mkdtemp(prefix="das3_so_")
    theirs_dir = os.path.join(work, "opensim")
    theirs = best_of(args.repeat, [
        sys.executable, "-c",
        "import sys; sys.path.insert(0, %r); import das3_static_optimisation as d; "
        "d.opensim_static_optimisation(%r, %r)" % (HERE, model, theirs_dir)])
    ours_file = os.path.join(work, "myoinverse.sto")
    ours = best_of(args.repeat, [BINARY, "solve", model, MOTION, "--static", "--smooth", "spline",
                                 "--lambda", "1e-12", "-o", ours_file])
    frames = len(read_sto(MOTION)[1])
    print(f"DAS3 static optimisation, the bundled anteflexion ({frames} frames), whole commands, "
          f"best of {args.repeat}")
    print(f"OpenSim 4.6 AnalyzeTool:   {theirs:8.3f} s  ({frames / theirs:8.1f} frames/s)")
    print(f"myoinverse solve --static: {ours:8.3f} s  ({frames / ours:8.1f} frames/s)")
    print(f"OpenSim / myoinverse: {theirs / ours:.0f} times")
    names, rows = read_sto(os.path.join(theirs_dir, "das3_StaticOptimization_force.sto"))
    our_names, our_rows = read_sto(ours_file[:-4] + "_force.sto")
    n = min(len(rows), len(our_rows))
    worst, where = 0.0, ""
    for k, name in enumerate(names[1:], start=1):
        if name in our_names:
            rms = float(np.sqrt(np.mean((rows[:n, k] - our_rows[:n, our_names.index(name)]) ** 2)))
            if rms > worst:
                worst, where = rms, name
    print(f"forces, myoinverse against OpenSim: worst per-muscle RMS {worst:.3e} N ({where})")


if __name__ == "__main__":
    main()
