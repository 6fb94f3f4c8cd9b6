#!/usr/bin/env python3
"""Make das3_shoulder.ron: the imported das3.ron plus the shoulder's constraint elements.

das3.ron stays exactly what `myoinverse import das3.osim` writes; this script appends what DAS3
(Chadwick et al. 2014, Apache-2.0) and the Delft model state outside the .osim. Numbers and
assumptions: docs/shoulder.md. Standard library only.

Usage: python3 make_shoulder.py DAS3_DATA
    DAS3_DATA: the folder with DAS3's muscle table muscles_osim_dasproject.csv and the
    default-pose musculotendon lengths das3_default_pose_lengths.csv (../shared/peers/das3 here).
    Reads das3.ron beside this file and writes das3_shoulder.ron beside it.

Besides the constraint elements, each element's passive force-length curve (the .osim's generic
curve, slack at l_ce = l_opt for all 138) is shifted to start at its PEE slack length: DAS3's own
PEEslack (its muscle table; the .osim drops it) or the element's fibre length in DAS3's default
pose, whichever is longer, so that no element carries passive force in the neutral pose.

And each element gets the paper's excitation and active-state stages in front of its fibre
(`activation: Happee1994(...)`) instead of Schutte's one activation state: T_act and T_deact are
DAS3's tact_s and tdeact_s (its muscle table), T_ne the paper's 40 ms (DAS3 has no excitation
stage: an assumption). Their discrete analogue is the path one (`discrete: path`: the fibre's
activation along A's continuous path over each interval), which keeps the round trip's drift a third
of the paper's analogue's (docs/shoulder.md, "The round trip"). The criterion is the sum of
squared stresses (`normalise: fmax`) instead of the import's squared activations (set_criterion).
"""
import csv
import math
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))

HEADER = """// das3_shoulder.ron: das3.ron (the import of das3.osim, unchanged) plus the shoulder's constraint
// elements, made by models/das3/make_shoulder.py. Numbers: dasproject/DAS3 (Apache-2.0, Chadwick
// et al. 2014) model/das3_readosim.m (contact points, ellipsoid, conoid), the glenoid cone of the
// Delft model (Van der Helm 1994). Assumptions: docs/shoulder.md.
"""

ELLIPSOID = '(body: "thorax", xyz: (0.0, -0.1486, 0.0591), rpy: (0.0, 0.0, 0.0), radii: (0.147, 0.2079, 0.0944))'

CONSTRAINTS = f"""constraints: [
        Contact(
            name: "TS",
            point: (body: "scapula_r", position: (-0.1274, -0.0228, -0.0346)),
            surface: {ELLIPSOID},
            weight: 1e-6,
        ),
        Contact(
            name: "AI",
            point: (body: "scapula_r", position: (-0.1257, -0.1223, -0.0275)),
            surface: {ELLIPSOID},
            weight: 1e-6,
        ),
        Ligament(
            name: "conoid",
            from: (body: "clavicle_r", position: (0.1365, 0.0206, 0.0136)),
            to: (body: "scapula_r", position: (-0.0536, -0.0009, -0.0266)),
            tension: Unknown(weight: 1e-6),
        ),
        JointReaction(
            name: "GH",
            joint: "gh1",
            body: "scapula_r",
            axis: (-0.982, 0.118, 0.150),
            reference: (0.0, 1.0, 0.0),
            half_angles: ({math.radians(44.37):.9f}, {math.radians(38.55):.9f}),
        ),
    ],"""


def pee_slack(data):
    """Per element: (PEE slack length / l_opt, DAS3's PEEslack, default-pose fibre length / l_opt)."""
    table = {row["name"]: row for row in csv.DictReader(open(os.path.join(data, "muscles_osim_dasproject.csv")))}
    lines = [l for l in open(os.path.join(data, "das3_default_pose_lengths.csv")).read().split("\n") if l.strip()]
    names = lines[0].lstrip("# ").split(",")
    lengths = dict(zip(names, (float(v) for v in lines[1:])))
    slack = {}
    for name, row in table.items():
        lopt, lslack, pennation = float(row["lceopt_m"]), float(row["lslack_m"]), float(row["pennopt_rad"])
        # fibre length with the tendon at its slack length and the fibre at constant width
        along = lengths[name] - lslack
        width = lopt * math.sin(pennation)
        neutral = math.sqrt(along * along + width * width) / lopt
        das3 = float(row["PEEslack_rel"])
        slack[name] = (max(das3, neutral), das3, neutral)
    return slack


PASSIVE = re.compile(r"(passive_force_length_curve: Some\(SimmSpline\(\s*x: \[)([^\]]*)(\])")


def shift_passive_curves(text, slack):
    """Shift each element's passive curve (slack at 1.0 in the .osim) to start at its PEE slack."""
    blocks = re.split(r'(name: "[^"]+",)', text)
    out, shifted = [blocks[0]], []
    for head, body in zip(blocks[1::2], blocks[2::2]):
        name = head[len('name: "') : -2]
        if name in slack and slack[name][0] > 1.0:
            offset = slack[name][0] - 1.0
            def move(m):
                xs = [float(v) + offset for v in m.group(2).split(",")]
                return m.group(1) + ", ".join(f"{x:.6f}" for x in xs) + m.group(3)
            body, n = PASSIVE.subn(move, body, count=1)
            if n != 1:
                raise SystemExit(f"{name}: no passive force-length curve to shift")
            shifted.append(name)
        out += [head, body]
    missing = set(slack) - {h[len('name: "') : -2] for h in blocks[1::2]}
    if missing:
        raise SystemExit(f"elements of the DAS3 table not in das3.ron: {sorted(missing)}")
    return "".join(out), shifted


# The paper's neural-excitation time constant (Happee 1994, Table 2), s: DAS3 has none.
EXCITATION_TIME = 0.04

MAX_CONTROL = re.compile(r"(\n( *)max_control: [^,\n]+,\n)")


def add_activation_stages(text, data):
    """Give each element the paper's excitation and active state: T_act, T_deact from DAS3's table."""
    table = {row["name"]: row for row in csv.DictReader(open(os.path.join(data, "muscles_osim_dasproject.csv")))}
    blocks = re.split(r'(name: "[^"]+",)', text)
    out, staged = [blocks[0]], 0
    for head, body in zip(blocks[1::2], blocks[2::2]):
        name = head[len('name: "') : -2]
        if name in table:
            row = table[name]
            def stages(m):
                return m.group(1) + (
                    f"{m.group(2)}activation: Happee1994(excitation_time: {EXCITATION_TIME}, "
                    f"activation_time: {float(row['tact_s'])}, deactivation_time: {float(row['tdeact_s'])}, "
                    f"discrete: path),\n"
                )
            body, n = MAX_CONTROL.subn(stages, body, count=1)
            if n != 1:
                raise SystemExit(f"{name}: no max_control to put the activation stages after")
            staged += 1
        out += [head, body]
    if staged != len(table):
        raise SystemExit(f"{staged} elements staged, {len(table)} in DAS3's table")
    return "".join(out), staged


IMPORTED_CRITERION = """    criterion: power(
        p: 2.0,
        normalise: activation,
        weights: uniform,
    ),"""
SHOULDER_CRITERION = """    criterion: power(
        p: 2.0,
        normalise: fmax,
        weights: uniform,
    ),"""


def set_criterion(text):
    """The sum of squared stresses (F / Fmax, DAS3's Fmax being PCSA times one specific tension)
    instead of the import's sum of squared activations: with muscle dynamics the activation
    (F - F_lb) / (F_ub - F_lb) ties the load sharing to each element's dynamic bounds, so the
    sharing among synergists follows their states and the inputs ring (docs/shoulder.md, "The
    round trip")."""
    if text.count(IMPORTED_CRITERION) != 1:
        raise SystemExit("das3.ron has not the import's criterion (power, p 2, activation, uniform)")
    return text.replace(IMPORTED_CRITERION, SHOULDER_CRITERION)


def main():
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    slack = pee_slack(sys.argv[1])
    text = open(os.path.join(HERE, "das3.ron")).read()
    text, shifted = shift_passive_curves(text, slack)
    text, staged = add_activation_stages(text, sys.argv[1])
    text = set_criterion(text)
    tail = "    constraints: [],\n)"
    if not text.rstrip().endswith(tail.rstrip()):
        raise SystemExit("das3.ron does not end with an empty constraints list")
    body = text.rstrip()[: -len(tail.rstrip())] + "    " + CONSTRAINTS + "\n)\n"
    table = "".join(
        f"//   {name:<13} {slack[name][0]:.4f} (DAS3 {slack[name][1]:.1f}, neutral {slack[name][2]:.4f})\n"
        for name in shifted
    )
    header = HEADER + (
        f"// Activation: the paper's excitation and active-state stages for all {staged} elements, T_act and\n"
        f"// T_deact DAS3's tact_s and tdeact_s, T_ne = {EXCITATION_TIME} s the paper's (DAS3 has no excitation stage),\n"
        "// the path discrete analogue. Criterion: the sum of squared stresses (normalise: fmax), not the import's\n"
        "// squared activations, which make the inputs ring with muscle dynamics.\n"
        f"// PEE slack lengths (/ l_opt) of the {len(shifted)} elements whose passive curve starts above 1.0\n"
        "// (DAS3's PEEslack or the fibre length in DAS3's default pose, whichever is longer):\n" + table
    )
    with open(os.path.join(HERE, "das3_shoulder.ron"), "w") as f:
        f.write(header + body)


if __name__ == "__main__":
    main()
