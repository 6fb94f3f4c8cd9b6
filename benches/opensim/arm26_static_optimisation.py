"""arm26 static optimisation, OpenSim 4.6 against myoinverse, side by side in one run.

Not part of the crate, its tests or CI: run it by hand in a throw-away venv that has OpenSim,

    python3 -m venv /tmp/osim && /tmp/osim/bin/pip install opensim numpy
    cargo build --release
    /tmp/osim/bin/python benches/opensim/arm26_static_optimisation.py [--repeat 5]

It runs OpenSim's AnalyzeTool with arm26's StaticOptimization setup (0.25-0.75 s, coordinates
low-pass filtered at 6 Hz, activation exponent 2, muscle physiology on, no reserves) on the
file's Thelen2003Muscle elements and on a copy whose elements are renamed
Thelen2003Muscle_Deprecated (as OpenSim's own regression test does), then the same frames with
`myoinverse solve --static` on the renamed copy, each as a whole command (process start
included), and prints the times, their ratio and how far each result lies from OpenSim's
standards (per-column RMS over time).
"""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
DATA = os.path.join(ROOT, "tests", "data", "opensim")
BINARY = os.path.join(ROOT, "target", "release", "myoinverse")


def read_sto(path):
    """Column names and rows of an OpenSim storage file."""
    with open(path) as f:
        lines = f.read().splitlines()
    end = next(i for i, l in enumerate(lines) if l.strip() == "endheader")
    names = lines[end + 1].split()
    rows = np.array([[float(x) for x in l.split()] for l in lines[end + 2:] if l.strip()])
    return names, rows


def rms_against(result, standard):
    """Worst per-column RMS of result - standard over the standard's muscles."""
    rn, rr = read_sto(result)
    sn, sr = read_sto(standard)
    n = min(len(rr), len(sr))
    worst = 0.0
    for k, name in enumerate(sn[1:], start=1):
        j = rn.index(name)
        worst = max(worst, float(np.sqrt(np.mean((rr[:n, j] - sr[:n, k]) ** 2))))
    return worst


SETUP = """<?xml version="1.0" encoding="UTF-8"?>
<OpenSimDocument Version="{version}">
  <AnalyzeTool name="{name}">
    <model_file>{model}</model_file>
    <replace_force_set>false</replace_force_set>
    <results_directory>{results}</results_directory>
    <output_precision>20</output_precision>
    <initial_time>{initial}</initial_time>
    <final_time>{final}</final_time>
    <solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
    <AnalysisSet name="Analyses">
      <objects>
        <StaticOptimization name="StaticOptimization">
          <on>true</on>
          <start_time>0</start_time>
          <end_time>1</end_time>
          <step_interval>1</step_interval>
          <in_degrees>{in_degrees}</in_degrees>
          <use_model_force_set>true</use_model_force_set>
          <activation_exponent>2</activation_exponent>
          <use_muscle_physiology>true</use_muscle_physiology>
        </StaticOptimization>
      </objects>
    </AnalysisSet>
    <coordinates_file>{coordinates}</coordinates_file>
    <lowpass_cutoff_frequency_for_coordinates>{cutoff}</lowpass_cutoff_frequency_for_coordinates>
  </AnalyzeTool>
</OpenSimDocument>
"""


def static_optimisation_setup(name, model, results, coordinates, initial, final, in_degrees, cutoff,
                              version="20302"):
    """An AnalyzeTool setup running OpenSim's StaticOptimization (activation exponent 2, muscle
    physiology on, the model's force set): results `<results>/<name>_StaticOptimization_*.sto`;
    `cutoff` -1 for no filter."""
    return SETUP.format(version=version, name=name, model=model, results=results,
                        coordinates=coordinates, initial=initial, final=final,
                        in_degrees="true" if in_degrees else "false", cutoff=cutoff)


def opensim_static_optimisation(model_file, work):
    """Runs OpenSim's AnalyzeTool with the settings of arm26's setup file (written here with
    absolute paths); returns (seconds inside tool.run, force file, activation file)."""
    import opensim as osim

    os.makedirs(work, exist_ok=True)
    setup = os.path.join(work, "setup.xml")
    with open(setup, "w") as f:
        f.write(static_optimisation_setup("arm26", model_file, work,
                                          os.path.join(DATA, "arm26_InverseKinematics.mot"),
                                          0.25, 0.75, True, 6))
    tool = osim.AnalyzeTool(setup)
    start = time.perf_counter()
    tool.run()
    seconds = time.perf_counter() - start
    prefix = os.path.join(work, "arm26_StaticOptimization_")
    return seconds, prefix + "force.sto", prefix + "activation.sto"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs of each, the fastest is kept")
    args = parser.parse_args()
    if not os.path.exists(BINARY):
        sys.exit(f"{BINARY}: build it first (cargo build --release)")
    work = tempfile.mkdtemp(prefix="arm26_so_")
    original = os.path.join(DATA, "arm26.osim")
    renamed = os.path.join(work, "arm26_deprecated.osim")
    with open(original) as f:
        text = f.read()
    with open(renamed, "w") as f:
        f.write(text.replace("Thelen2003Muscle", "Thelen2003Muscle_Deprecated"))
    # OpenSim 4.6 refuses the file's own Thelen2003Muscle elements ("Minimum activation cannot
    # be less than 0.01"; the file gives 0.0, and min_control 1e-5 below it): run them with
    # both raised to 0.01, as myoinverse's importer does
    plain = os.path.join(work, "arm26_minimum_activation_0.01.osim")
    with open(plain, "w") as f:
        f.write(text.replace("<minimum_activation> 0.0 </minimum_activation>",
                             "<minimum_activation> 0.01 </minimum_activation>")
                .replace("<min_control>0.00001</min_control>", "<min_control>0.01</min_control>"))
    standard_force = os.path.join(DATA, "std_Thelen2003Muscle_Deprecated_arm26_StaticOptimization_force.sto")
    standard_activation = os.path.join(DATA, "std_Thelen2003Muscle_Deprecated_arm26_StaticOptimization_activation.sto")

    results = {}
    opensim_files = {}
    for label, model_file in [("Thelen2003Muscle (minimum_activation 0.01)", plain),
                              ("Thelen2003Muscle_Deprecated", renamed)]:
        best = None
        for r in range(args.repeat):
            out = os.path.join(work, f"opensim_{len(results)}_{r}")
            os.makedirs(out)
            # a whole command, as a user would run it: a fresh interpreter importing opensim
            start = time.perf_counter()
            subprocess.run(
                [sys.executable, "-c",
                 "import sys; sys.path.insert(0, %r); import arm26_static_optimisation as a; "
                 "a.opensim_static_optimisation(%r, %r)" % (HERE, model_file, out)],
                check=True, capture_output=True)
            seconds = time.perf_counter() - start
            if best is None or seconds < best[0]:
                best = (seconds, out)
        force = os.path.join(best[1], "arm26_StaticOptimization_force.sto")
        activation = os.path.join(best[1], "arm26_StaticOptimization_activation.sto")
        results[f"OpenSim 4.6, {label}"] = (best[0], rms_against(force, standard_force),
                                            rms_against(activation, standard_activation))
        opensim_files[label] = (force, activation)

    best = None
    for r in range(args.repeat):
        out = os.path.join(work, f"so_{r}.sto")
        start = time.perf_counter()
        subprocess.run(
            [BINARY, "solve", renamed, os.path.join(DATA, "arm26_InverseKinematics.mot"), "--static",
             "--start", "0.25", "--end", "0.75", "--lowpass", "6", "-o", out],
            check=True, capture_output=True)
        seconds = time.perf_counter() - start
        if best is None or seconds < best[0]:
            best = (seconds, out)
    stem = best[1][:-4]
    results["myoinverse solve --static, Thelen2003Muscle_Deprecated"] = (
        best[0], rms_against(stem + "_force.sto", standard_force),
        rms_against(stem + "_activation.sto", standard_activation))

    print(f"arm26 static optimisation, 61 frames (0.25-0.75 s), whole commands, best of {args.repeat}")
    print(f"{'run':58} {'time (s)':>9} {'force RMS (N)':>14} {'activation RMS':>15}")
    for label, (seconds, f_rms, a_rms) in results.items():
        print(f"{label:58} {seconds:9.4f} {f_rms:14.3e} {a_rms:15.3e}")
    ours = results["myoinverse solve --static, Thelen2003Muscle_Deprecated"][0]
    theirs = results["OpenSim 4.6, Thelen2003Muscle_Deprecated"][0]
    print(f"OpenSim / myoinverse: {theirs / ours:.0f} times")

    # the file's own class, both tools with minimum_activation 0.01, against each other
    out = os.path.join(work, "plain.sto")
    subprocess.run(
        [BINARY, "solve", plain, os.path.join(DATA, "arm26_InverseKinematics.mot"), "--static",
         "--start", "0.25", "--end", "0.75", "--lowpass", "6", "-o", out],
        check=True, capture_output=True)
    force, activation = opensim_files["Thelen2003Muscle (minimum_activation 0.01)"]
    print("Thelen2003Muscle, myoinverse against OpenSim 4.6 on the same file: force RMS %.3e N, "
          "activation RMS %.3e" % (rms_against(out[:-4] + "_force.sto", force),
                                   rms_against(out[:-4] + "_activation.sto", activation)))
    shutil.rmtree(work)


if __name__ == "__main__":
    main()
