#!/usr/bin/env python3
"""Make das3_shoulder.ron: the imported das3.ron plus the shoulder's constraint elements.

das3.ron stays exactly what `myoinverse import das3.osim` writes; this script appends what DAS3
(Chadwick et al. 2014, Apache-2.0) and the Delft model state outside the .osim. Numbers and
assumptions: docs/shoulder.md. Standard library only.

Usage: python3 make_shoulder.py   (reads and writes beside this file)
"""
import math
import os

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


def main():
    text = open(os.path.join(HERE, "das3.ron")).read()
    tail = "    constraints: [],\n)"
    if not text.rstrip().endswith(tail.rstrip()):
        raise SystemExit("das3.ron does not end with an empty constraints list")
    body = text.rstrip()[: -len(tail.rstrip())] + "    " + CONSTRAINTS + "\n)\n"
    with open(os.path.join(HERE, "das3_shoulder.ron"), "w") as f:
        f.write(HEADER + body)


if __name__ == "__main__":
    main()
