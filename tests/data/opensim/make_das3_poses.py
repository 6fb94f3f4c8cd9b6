"""Reference geometry of DAS3 at poses other than the default, made with OpenSim 4.6.

Run by hand in a throw-away venv (never by the tests or CI):

    python3 -m venv /tmp/osim && /tmp/osim/bin/pip install opensim numpy
    /tmp/osim/bin/python tests/data/opensim/make_das3_poses.py PATH/TO/das3.osim \
        PATH/TO/motion_anteflexion_rhythm.csv PATH/TO/motion_abduction_rhythm.csv

It takes samples 50 and 200 (elevation about 37 and 120 deg) of the two shoulder-rhythm motions (arm elevation 10-120 deg with
the clavicle and scapula following the humerus; steering data in shared/peers/das3/), plus the
elbow and forearm moved through their ranges, and writes das3_poses_lengths_moment_arms.csv:
one row per pose and muscle with the 11 coordinates (rad), the musculotendon length (m) and its
moment arms about the 11 coordinates (m, OpenSim's computeMomentArm).
"""

import csv
import os
import sys

import opensim as osim

COORDS = ["SC_y", "SC_z", "SC_x", "AC_y", "AC_z", "AC_x", "GH_y", "GH_z", "GH_yy", "EL_x", "PS_y"]


def poses(motion_files):
    out = []
    for path in motion_files:
        with open(path) as f:
            rows = list(csv.DictReader(f))
        for k, row in enumerate(rows[50::150]):
            q = [float(row[c]) for c in COORDS]
            # the elbow and forearm through their ranges as well (0.087-2.44, 0.087-2.79 rad)
            q[9] = 0.1 + 2.2 * (k % 4) / 3.0
            q[10] = 0.1 + 2.5 * ((k + 1) % 4) / 3.0
            out.append(q)
    return out


def fmt(v):
    """Nine significant digits (1e-10 m at these sizes), an exact zero as 0."""
    return "0" if v == 0 else "%.9g" % v


def main():
    model_file, motions = sys.argv[1], sys.argv[2:]
    model = osim.Model(model_file)
    state = model.initSystem()
    coordinates = [model.getCoordinateSet().get(c) for c in COORDS]
    muscles = model.getMuscles()
    target = os.path.join(os.path.dirname(os.path.abspath(__file__)), "das3_poses_lengths_moment_arms.csv")
    with open(target, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["pose"] + COORDS + ["muscle", "length"] + ["arm_" + c for c in COORDS])
        for p, q in enumerate(poses(motions)):
            for c, v in zip(coordinates, q):
                c.setValue(state, v, False)
            model.realizePosition(state)
            for i in range(muscles.getSize()):
                m = muscles.get(i)
                arms = [m.computeMomentArm(state, c) for c in coordinates]
                w.writerow([p] + [fmt(v) for v in q] + [m.getName(), fmt(m.getLength(state))]
                           + [fmt(a) for a in arms])
    print("wrote", target)


if __name__ == "__main__":
    main()
