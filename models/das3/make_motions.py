#!/usr/bin/env python3
"""Make the bundled DAS3 motions anteflexion.mot and abduction.mot (standard library only).

Source: the shoulder-rhythm motions motion_anteflexion_rhythm.csv and motion_abduction_rhythm.csv
(arm elevation 10-120 deg over 4 s at 50 Hz; the 11 DAS3 coordinates in rad, made from the
de Groot and Brand (2001) regression that DAS3 uses, with the acromioclavicular angles re-solved
so that TS and AI lie on the thorax ellipsoid; DAS3: Chadwick et al. 2014, Apache-2.0).

Each coordinate is taken as a function of the thoracohumeral elevation (column TH_elev_deg,
strictly increasing in both files) by a natural cubic spline through the source samples, and
evaluated along a minimum-jerk elevation profile (Flash and Hogan 1985)

    e(t) = e0 + (e1 - e0) (10 s^3 - 15 s^4 + 6 s^5),  s = (t - T_HOLD) / T_MOVE in [0, 1],

held at e0 for T_HOLD before and at e1 for T_HOLD after, sampled at 100 Hz. GH_y is a rotation
about one axis, so GH_y and GH_y - 2 pi give the same pose: the abduction's GH_y (5.4-5.8 rad
above 30 deg elevation) is written as GH_y - 2 pi, inside the coordinate's range
[-2.9671, 3.0543] rad. Below about 22 deg elevation the abduction's GH_y passes through pi (the
plane of elevation is ill-defined near the hanging arm): outside the range, so both motions start
at 30 deg.

The source holds the elbow and forearm at EL_x = PS_y = 5 deg (the .osim defaults, both at the
lower ends of their ranges), where pronator teres 1 of DAS3's compliant-tendon muscle is
stretched to about 250 N of passive force: the inverse with muscle dynamics then balances it
with the biceps near full activation (docs/shoulder.md). The bundled motions hold EL_x = 20 deg
and PS_y = 45 deg instead.

Usage: python3 make_motions.py <folder with the two rhythm CSVs> [<output folder>]
"""
import csv
import math
import os
import sys

COORDINATES = ["SC_y", "SC_z", "SC_x", "AC_y", "AC_z", "AC_x",
               "GH_y", "GH_z", "GH_yy", "EL_x", "PS_y"]
E0, E1 = 30.0, 90.0          # elevation at start and end (deg)
T_HOLD, T_MOVE = 0.2, 0.6    # hold before and after, movement time (s)
RATE = 100.0                 # samples per second (Hz)
EL_X, PS_Y = 20.0, 45.0      # elbow flexion and forearm rotation, held (deg)


def natural_spline(x, y):
    """Second derivatives of the natural cubic spline through (x, y) (tridiagonal solve)."""
    n = len(x)
    m = [0.0] * n
    c = [0.0] * n
    d = [0.0] * n
    for i in range(1, n - 1):
        h0, h1 = x[i] - x[i - 1], x[i + 1] - x[i]
        a, b = h0 / 6.0, (h0 + h1) / 3.0
        r = (y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0
        den = b - a * c[i - 1]
        c[i] = (h1 / 6.0) / den
        d[i] = (r - a * d[i - 1]) / den
    for i in range(n - 2, 0, -1):
        m[i] = d[i] - c[i] * m[i + 1]
    return m


def evaluate(x, y, m, t):
    """The spline at t (x increasing, t within [x[0], x[-1]])."""
    lo, hi = 0, len(x) - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if x[mid] <= t:
            lo = mid
        else:
            hi = mid
    h = x[hi] - x[lo]
    a, b = (x[hi] - t) / h, (t - x[lo]) / h
    return (a * y[lo] + b * y[hi]
            + ((a ** 3 - a) * m[lo] + (b ** 3 - b) * m[hi]) * h * h / 6.0)


def elevation(t):
    s = min(max((t - T_HOLD) / T_MOVE, 0.0), 1.0)
    return E0 + (E1 - E0) * (10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5)


def make(source, target, name):
    rows = list(csv.DictReader(open(source, newline="")))
    e = [float(r["TH_elev_deg"]) for r in rows]
    columns = {}
    for c in COORDINATES:
        q = [float(r[c]) for r in rows]
        if c == "EL_x":
            q = [math.radians(EL_X)] * len(q)
        if c == "PS_y":
            q = [math.radians(PS_Y)] * len(q)
        if c == "GH_y":
            q = [v - 2.0 * math.pi if v > math.pi else v for v in q]
        columns[c] = (q, natural_spline(e, q))
    n = int(round((2 * T_HOLD + T_MOVE) * RATE)) + 1
    with open(target, "w", newline="\n") as f:
        f.write(f"{name}\nversion=1\nnRows={n}\nnColumns={len(COORDINATES) + 1}\n")
        f.write("inDegrees=no\n")
        f.write(f"made by models/das3/make_motions.py from {os.path.basename(source)}: "
                f"elevation {E0:g} -> {E1:g} deg, minimum jerk over {T_MOVE:g} s, "
                f"held {T_HOLD:g} s before and after\nendheader\n")
        f.write("\t".join(["time"] + COORDINATES) + "\n")
        for k in range(n):
            t = k / RATE
            el = elevation(t)
            values = [evaluate(e, q, m, el) for q, m in (columns[c] for c in COORDINATES)]
            f.write("\t".join([f"{t:.2f}"] + [f"{v:.10f}" for v in values]) + "\n")


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    src = sys.argv[1]
    out = sys.argv[2] if len(sys.argv) > 2 else os.path.dirname(os.path.abspath(__file__))
    for motion in ["anteflexion", "abduction"]:
        make(os.path.join(src, f"motion_{motion}_rhythm.csv"),
             os.path.join(out, f"{motion}.mot"), motion)


if __name__ == "__main__":
    main()
