#!/usr/bin/env python3
"""Make the bundled DAS3 motions anteflexion.mot and abduction.mot (standard library only).

Source: the shoulder-rhythm motions motion_anteflexion_rhythm.csv and motion_abduction_rhythm.csv
(arm elevation 10-120 deg over 4 s at 50 Hz; the 11 DAS3 coordinates in rad, made from the
de Groot and Brand (2001) regression that DAS3 uses, with the acromioclavicular angles re-solved
so that TS and AI lie on the thorax ellipsoid; DAS3: Chadwick et al. 2014, Apache-2.0).

Each coordinate is taken as a function of the thoracohumeral elevation (column TH_elev_deg,
strictly increasing in both files) and evaluated along a minimum-jerk elevation profile (Flash
and Hogan 1985). The source is not smooth in the acromioclavicular angles and the clavicle's
axial rotation: the contact re-solve trades SC_x against AC_z and AC_x (nearly redundant for TS
and AI), jumps between its solution branches for one to three rows (abduction 64-66 deg: SC_x
+0.07 rad, AC_z -0.05 rad; anteflexion 53 deg: +0.08 / -0.06 rad) and zig-zags by about 0.015
rad elsewhere. Splined through as it is, a branch jump re-timed to 0.6 s is an acceleration
spike (the torque at the sternoclavicular joint went from -1 to -18 to +11 N m on successive
samples) and the zig-zags a sawtooth in the muscle forces. So each coordinate is a least-squares
polynomial of degree DEGREE in elevation over [e0 - MARGIN, e1 + MARGIN], refitted without the
rows whose residual is above OUTLIER times the fit's RMS; the fit's RMS and the rows dropped are
written into the header. The points TS and AI then stay within a few tenths of a millimetre of
the thorax ellipsoid (tests/shoulder.rs checks every sample):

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
DEGREE = 5                   # polynomial degree of each coordinate in elevation
MARGIN = 8.0                 # elevation beyond [E0, E1] the fit uses (deg)
OUTLIER = 3.0                # rows with a residual above this times the fit's RMS are dropped
EL_X, PS_Y = 20.0, 45.0      # elbow flexion and forearm rotation, held (deg)


def least_squares_polynomial(x, y, degree):
    """Coefficients (in powers of x) of the least-squares polynomial (normal equations, x scaled)."""
    n = degree + 1
    a = [[sum(v ** (i + j) for v in x) for j in range(n)] + [sum(w * v ** i for v, w in zip(x, y))]
         for i in range(n)]
    for i in range(n):
        p = max(range(i, n), key=lambda k: abs(a[k][i]))
        a[i], a[p] = a[p], a[i]
        for k in range(i + 1, n):
            f = a[k][i] / a[i][i]
            for j in range(i, n + 1):
                a[k][j] -= f * a[i][j]
    c = [0.0] * n
    for i in reversed(range(n)):
        c[i] = (a[i][n] - sum(a[i][j] * c[j] for j in range(i + 1, n))) / a[i][i]
    return c


def polynomial(c, x):
    return sum(ci * x ** i for i, ci in enumerate(c))


def scaled(e):
    """Elevation (deg) mapped to [-1, 1] over the fitted span."""
    mid, half = 0.5 * (E0 + E1), 0.5 * (E1 - E0) + MARGIN
    return (e - mid) / half


def robust_fit(e, q):
    """The polynomial of q in elevation over the span, without outlying rows; (coefficients,
    RMS of the residual, elevations of the dropped rows)."""
    rows = [k for k in range(len(e)) if E0 - MARGIN <= e[k] <= E1 + MARGIN]
    while True:
        x = [scaled(e[k]) for k in rows]
        c = least_squares_polynomial(x, [q[k] for k in rows], DEGREE)
        residual = [q[k] - polynomial(c, v) for k, v in zip(rows, x)]
        rms = math.sqrt(sum(r * r for r in residual) / len(residual))
        keep = [k for k, r in zip(rows, residual) if abs(r) <= OUTLIER * rms or rms < 1e-9]
        if len(keep) == len(rows):
            dropped = sorted(set(k for k in range(len(e)) if E0 - MARGIN <= e[k] <= E1 + MARGIN) - set(rows))
            return c, rms, [round(e[k], 1) for k in dropped]
        rows = keep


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
        columns[c] = robust_fit(e, q)
    fits = "; ".join(f"{c} RMS {columns[c][1]:.4f} rad" + (f" without {columns[c][2]} deg" if columns[c][2] else "")
                     for c in COORDINATES if columns[c][1] > 1e-9)
    n = int(round((2 * T_HOLD + T_MOVE) * RATE)) + 1
    with open(target, "w", newline="\n") as f:
        f.write(f"{name}\nversion=1\nnRows={n}\nnColumns={len(COORDINATES) + 1}\n")
        f.write("inDegrees=no\n")
        f.write(f"made by models/das3/make_motions.py from {os.path.basename(source)}: "
                f"elevation {E0:g} -> {E1:g} deg, minimum jerk over {T_MOVE:g} s, "
                f"held {T_HOLD:g} s before and after; degree-{DEGREE} polynomials in elevation: {fits}\n"
                "endheader\n")
        f.write("\t".join(["time"] + COORDINATES) + "\n")
        for k in range(n):
            t = k / RATE
            el = elevation(t)
            values = [polynomial(columns[c][0], scaled(el)) for c in COORDINATES]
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
