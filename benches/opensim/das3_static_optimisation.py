"""DAS3 static optimisation, OpenSim 4.6 against myoinverse, side by side in one run.

Not part of the crate, its tests or CI: run it by hand in a throw-away venv that has OpenSim,

    python3 -m venv /tmp/osim && /tmp/osim/bin/pip install opensim numpy
    cargo build --release
    /tmp/osim/bin/python benches/opensim/das3_static_optimisation.py [--osim PATH] [--motion NAME]

It runs OpenSim's AnalyzeTool with a StaticOptimization analysis (every frame, coordinates
low-pass filtered at 6 Hz, activation exponent 2, muscle physiology on, the model's own force
set) on das3.osim over a bundled DAS3 motion (models/das3/<motion>.mot, radians), then
`myoinverse solve models/das3/das3.ron <motion>.mot --static --lowpass 6` (das3.ron is the import
of that das3.osim), each as a whole command (process start included), and prints the times,
their ratio and the RMS difference of the two tools' forces per muscle (the largest and the
median over the muscles both files have).
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
BINARY = os.path.join(ROOT, "target", "release", "myoinverse")

SETUP = """<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="40000">
  <AnalyzeTool name="das3">
    <model_file>{model}</model_file>
    <replace_force_set>false</replace_force_set>
    <results_directory>{results}</results_directory>
    <output_precision>20</output_precision>
    <initial_time>{start}</initial_time>
    <final_time>{end}</final_time>
    <solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
    <AnalysisSet name="Analyses">
      <objects>
        <StaticOptimization name="StaticOptimization">
          <on>true</on>
          <start_time>{start}</start_time>
          <end_time>{end}</end_time>
          <step_interval>1</step_interval>
          <in_degrees>false</in_degrees>
          <use_model_force_set>true</use_model_force_set>
          <activation_exponent>2</activation_exponent>
          <use_muscle_physiology>true</use_muscle_physiology>
        </StaticOptimization>
      </objects>
    </AnalysisSet>
    <coordinates_file>{coordinates}</coordinates_file>
    <lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
  </AnalyzeTool>
</OpenSimDocument>
"""


def read_sto(path):
    """Column names and rows of an OpenSim storage file."""
    with open(path) as f:
        lines = f.read().splitlines()
    end = next(i for i, l in enumerate(lines) if l.strip() == "endheader")
    names = lines[end + 1].split()
    rows = np.array([[float(x) for x in l.split()] for l in lines[end + 2:] if l.strip()])
    return names, rows


def frames(path):
    names, rows = read_sto(path)
    return rows[0, 0], rows[-1, 0], len(rows)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--osim", default="/work/shared/peers/das3/das3.osim")
    parser.add_argument("--motion", default="anteflexion")
    args = parser.parse_args()
    if not os.path.exists(BINARY):
        sys.exit(f"{BINARY}: build it first (cargo build --release)")
    motion = os.path.join(ROOT, "models", "das3", args.motion + ".mot")
    start, end, count = frames(motion)
    work = tempfile.mkdtemp(prefix="das3_so_")
    setup = os.path.join(work, "setup.xml")
    with open(setup, "w") as f:
        f.write(SETUP.format(model=os.path.abspath(args.osim), results=work, start=start, end=end,
                             coordinates=motion))
    # a whole command, as a user would run it: a fresh interpreter importing opensim
    begin = time.perf_counter()
    run = subprocess.run(
        [sys.executable, "-c", "import opensim as o; o.AnalyzeTool(%r).run()" % setup],
        capture_output=True, text=True)
    theirs = time.perf_counter() - begin
    if run.returncode != 0:
        print(run.stdout[-2000:], run.stderr[-2000:])
        sys.exit("OpenSim's static optimisation failed")
    force = os.path.join(work, "das3_StaticOptimization_force.sto")
    out = os.path.join(work, "myoinverse.sto")
    begin = time.perf_counter()
    ours_run = subprocess.run(
        [BINARY, "solve", os.path.join(ROOT, "models", "das3", "das3.ron"), motion, "--static",
         "--lowpass", "6", "-o", out], capture_output=True, text=True)
    ours = time.perf_counter() - begin
    if ours_run.returncode not in (0, 4):
        sys.exit("myoinverse failed: " + ours_run.stderr)
    on, orows = read_sto(force)
    mn, mrows = read_sto(out[:-4] + "_force.sto")
    n = min(len(orows), len(mrows))
    rms = []
    for k, name in enumerate(on[1:], start=1):
        if name in mn:
            j = mn.index(name)
            rms.append(float(np.sqrt(np.mean((orows[:n, k] - mrows[:n, j]) ** 2))))
    print(f"DAS3 static optimisation, {args.motion}: {count} frames ({start:.2f}-{end:.2f} s), whole commands")
    print(f"OpenSim 4.6 AnalyzeTool: {theirs:8.2f} s ({len(orows)} frames written, {count / theirs:.1f} frames/s)")
    print(f"myoinverse --static:     {ours:8.2f} s ({len(mrows)} frames written, {count / ours:.0f} frames/s)")
    print(f"OpenSim / myoinverse: {theirs / ours:.0f} times")
    if ours_run.stderr.strip():
        print("myoinverse said:", ours_run.stderr.strip().splitlines()[0][:300])
    if rms:
        print(f"force RMS difference over {len(rms)} common muscles: median {np.median(rms):.3g} N, "
              f"largest {max(rms):.3g} N")
    print("files in", work)


if __name__ == "__main__":
    main()
