"""Reference lengths and moment arms of wrapped paths, computed with OpenSim 4.6.

Run with OpenSim's Python (never a dependency of the crate or its tests):
    /tmp/osim/bin/python tests/data/opensim_wrap/make_references.py
Writes cases.ron (the geometry of every case, read by tests/opensim_wrap.rs) and one CSV per
case: q (rad), length (m), moment_arm (m, OpenSim's computeMomentArm), path_points (the number
of points in OpenSim's current path: 2 more per active wrap).

Each case: ground and a body "arm" on a PinJoint whose parent frame (at the ground origin) has
the orientation `pin` (body-fixed XYZ, rad), the child frame the arm's own; one PathActuator
through `points`; wrap objects on ground or arm; PathWraps in the listed order.
"""
import math
import os

import opensim as osim

HERE = os.path.dirname(os.path.abspath(__file__))

CYL = dict(kind="cylinder", radius=0.04, length=0.3)
SPH = dict(kind="sphere", radius=0.04)
ELL = dict(kind="ellipsoid", radii=(0.05, 0.035, 0.045))
O = dict(body="ground", position=(-0.15, 0.02, 0.0))
I = dict(body="arm", position=(0.15, 0.0, 0.05))


def wrap(name, shape, body="ground", rot=(0.0, 0.0, 0.0), trans=(0.0, 0.0, 0.0), quadrant="all",
         active=True):
    w = dict(name=name, body=body, rot=rot, trans=trans, quadrant=quadrant, active=active)
    w.update(shape)
    return w


def case(name, wraps, points=(O, I), pin=(0.0, 0.0, 0.0), uses=None, q=(-2.0, 2.0), n=81):
    # uses: (wrap name, range first, range last (1-based, -1 = all), method)
    uses = uses or [(w["name"], -1, -1, "hybrid") for w in wraps]
    return dict(name=name, wraps=wraps, points=list(points), pin=pin, uses=uses, q=q, n=n)


TILT = (0.3, -0.2, 0.15)
CASES = [
    case("cylinder_all", [wrap("cyl", CYL, rot=TILT)]),
    case("cylinder_x", [wrap("cyl", CYL, rot=TILT, quadrant="x")]),
    case("cylinder_neg_y", [wrap("cyl", CYL, rot=(0.1, 0.2, 0.0), quadrant="-y")], pin=(0.2, 0.1, 0.0)),
    case("cylinder_y_moved", [wrap("cyl", CYL, rot=(-0.2, 0.1, 0.4), trans=(0.01, -0.02, 0.01),
                                   quadrant="y")]),
    case("cylinder_short", [wrap("cyl", dict(CYL, length=0.06), trans=(0.0, 0.0, 0.045),
                                 rot=(0.4, 0.0, 0.0))]),
    case("cylinder_on_arm", [wrap("cyl", CYL, body="arm", rot=(0.2, 0.3, 0.0), quadrant="-x")]),
    case("cylinder_inactive", [wrap("cyl", CYL, rot=TILT, active=False)]),
    case("sphere_all", [wrap("sph", SPH, trans=(0.0, 0.01, 0.02))]),
    case("sphere_y", [wrap("sph", SPH, trans=(0.0, 0.01, 0.02), quadrant="y")]),
    case("sphere_neg_x", [wrap("sph", SPH, trans=(0.01, 0.0, 0.02), quadrant="-x")], pin=(0.2, 0.1, 0.0)),
    case("sphere_on_arm", [wrap("sph", SPH, body="arm", trans=(0.0, -0.01, 0.02), quadrant="z")]),
    case("ellipsoid_all", [wrap("ell", ELL, rot=TILT, trans=(0.0, 0.005, 0.01))]),
    case("ellipsoid_z", [wrap("ell", ELL, rot=TILT, trans=(0.0, 0.005, 0.01), quadrant="z")]),
    case("ellipsoid_neg_y", [wrap("ell", ELL, rot=(0.1, 0.2, 0.0), quadrant="-y")], pin=(0.2, 0.1, 0.0)),
    case("ellipsoid_midpoint", [wrap("ell", ELL, rot=TILT, trans=(0.0, 0.005, 0.01), quadrant="x")],
         uses=[("ell", -1, -1, "midpoint")]),
    case("ellipsoid_on_arm", [wrap("ell", ELL, body="arm", rot=(0.2, 0.3, 0.0), quadrant="-z")]),
    case("range_middle", [wrap("cyl", CYL, rot=TILT)],
         points=(dict(body="ground", position=(-0.2, 0.1, 0.0)), O, I,
                 dict(body="arm", position=(0.2, 0.1, 0.0))),
         uses=[("cyl", 2, 3, "hybrid")]),
    case("range_excludes", [wrap("cyl", CYL, rot=TILT)],
         points=(dict(body="ground", position=(-0.2, 0.1, 0.0)), O, I,
                 dict(body="arm", position=(0.2, 0.1, 0.0))),
         uses=[("cyl", 3, -1, "hybrid")]),
    case("range_all_points", [wrap("sph", SPH, trans=(0.0, 0.01, 0.02))],
         points=(dict(body="ground", position=(-0.2, 0.1, 0.0)), O, I,
                 dict(body="arm", position=(0.2, 0.1, 0.0)))),
    case("cylinder_x_full_turn", [wrap("cyl", CYL, rot=TILT, quadrant="x")], q=(-3.1, 3.1), n=125),
    case("cylinder_neg_x_full_turn", [wrap("cyl", CYL, rot=(0.1, 0.2, 0.0), trans=(0.0, 0.03, 0.0),
                                           quadrant="-x")], pin=(0.2, 0.1, 0.0), q=(-3.1, 3.1), n=125),
    case("sphere_neg_y_full_turn", [wrap("sph", SPH, trans=(0.0, 0.01, 0.02), quadrant="-y")], q=(-3.1, 3.1),
         n=125),
    case("ellipsoid_neg_x_full_turn", [wrap("ell", ELL, rot=TILT, trans=(0.0, 0.005, 0.01), quadrant="-x")],
         q=(-3.1, 3.1), n=125),
    case("ellipsoid_y_full_turn", [wrap("ell", ELL, rot=(0.1, 0.2, 0.0), quadrant="y")], pin=(0.2, 0.1, 0.0),
         q=(-3.1, 3.1), n=125),
    case("two_cylinder_sphere", [wrap("cyl", dict(CYL, radius=0.03), rot=TILT, quadrant="x"),
                                 wrap("sph", dict(SPH, radius=0.03), body="arm", trans=(0.06, 0.0, 0.02))]),
    case("two_ellipsoid_cylinder", [wrap("ell", ELL, rot=TILT, trans=(0.0, 0.005, 0.01), quadrant="z"),
                                    wrap("cyl", dict(CYL, radius=0.02), body="arm", trans=(0.09, 0.0, 0.0),
                                         quadrant="-y")]),
    case("two_three_wraps", [wrap("cyl_arm", dict(CYL, radius=0.02), body="arm", trans=(0.09, 0.0, 0.0)),
                             wrap("ell", ELL, rot=TILT, trans=(0.0, 0.005, 0.01), quadrant="z"),
                             wrap("cyl", dict(CYL, radius=0.025), rot=(0.0, 0.3, 0.0), trans=(-0.07, 0.0, 0.0),
                                  quadrant="x")],
         q=(-3.1, 3.1), n=125),
]


def vec(v):
    return osim.Vec3(*v)


def build(c):
    m = osim.Model()
    m.setGravity(osim.Vec3(0))
    arm = osim.Body("arm", 1.0, osim.Vec3(0), osim.Inertia(0.01, 0.01, 0.01))
    m.addBody(arm)
    joint = osim.PinJoint("pin", m.getGround(), osim.Vec3(0), vec(c["pin"]), arm, osim.Vec3(0), osim.Vec3(0))
    m.addJoint(joint)
    bodies = {"ground": m.getGround(), "arm": arm}
    act = osim.PathActuator()
    act.setName("muscle")
    for k, p in enumerate(c["points"]):
        act.addNewPathPoint("p%d" % k, bodies[p["body"]], vec(p["position"]))
    m.addForce(act)
    objects = {}
    for w in c["wraps"]:
        if w["kind"] == "cylinder":
            o = osim.WrapCylinder()
            o.set_radius(w["radius"])
            o.set_length(w["length"])
        elif w["kind"] == "sphere":
            o = osim.WrapSphere()
            o.set_radius(w["radius"])
        else:
            o = osim.WrapEllipsoid()
            o.set_dimensions(vec(w["radii"]))
        o.setName(w["name"])
        o.set_xyz_body_rotation(vec(w["rot"]))
        o.set_translation(vec(w["trans"]))
        o.set_quadrant(w["quadrant"])
        o.set_active(w["active"])
        bodies[w["body"]].addWrapObject(o)
        objects[w["name"]] = o
    path = osim.GeometryPath.safeDownCast(act.updPath())
    for name, first, last, method in c["uses"]:
        path.addPathWrap(objects[name])
        pw = path.updWrapSet().get(path.getWrapSet().getSize() - 1)
        pw.set_range(0, first)
        pw.set_range(1, last)
        pw.set_method(method)
    state = m.initSystem()
    return m, state, path, m.getCoordinateSet().get(0)


def ron_vec(v):
    return "(%s)" % ", ".join(repr(float(x)) for x in v)


def ron_case(c):
    pts = ", ".join('(body: "%s", position: %s)' % (p["body"], ron_vec(p["position"])) for p in c["points"])
    ws = []
    for w in c["wraps"]:
        if w["kind"] == "cylinder":
            size = "Cylinder(radius: %r, length: Some(%r))" % (w["radius"], w["length"])
        elif w["kind"] == "sphere":
            size = "Sphere(radius: %r)" % w["radius"]
        else:
            size = "Ellipsoid(radii: %s)" % ron_vec(w["radii"])
        ws.append('(name: "%s", body: "%s", shape: %s, xyz_body_rotation: %s, translation: %s, '
                  'quadrant: "%s", active: %s)' % (w["name"], w["body"], size, ron_vec(w["rot"]),
                                                    ron_vec(w["trans"]), w["quadrant"],
                                                    "true" if w["active"] else "false"))
    us = ", ".join('(wrap: "%s", range: (%d, %d), method: "%s")' % u for u in c["uses"])
    return ('    (name: "%s", pin: %s, points: [%s],\n     wraps: [%s],\n     uses: [%s]),\n'
            % (c["name"], ron_vec(c["pin"]), pts, ", ".join(ws), us))


def main():
    osim.Logger.removeFileSink()  # no opensim.log in the working directory
    with open(os.path.join(HERE, "cases.ron"), "w") as f:
        f.write("// Written by make_references.py (OpenSim 4.6); the geometry of every case.\n[\n")
        for c in CASES:
            f.write(ron_case(c))
        f.write("]\n")
    for c in CASES:
        m, state, path, coord = build(c)
        q0, q1 = c["q"]
        rows = []
        for k in range(c["n"]):
            q = q0 + (q1 - q0) * k / (c["n"] - 1)
            coord.setValue(state, q)
            m.realizePosition(state)
            length = path.getLength(state)
            arm = path.computeMomentArm(state, coord)
            npts = path.getCurrentPath(state).getSize()
            rows.append("%.17g,%.17g,%.17g,%d" % (q, length, arm, npts))
        with open(os.path.join(HERE, c["name"] + ".csv"), "w") as f:
            f.write("q,length,moment_arm,path_points\n")
            f.write("\n".join(rows) + "\n")
        counts = sorted(set(int(r.rsplit(",", 1)[1]) for r in rows))
        print("%-26s path point counts %s" % (c["name"], counts))


if __name__ == "__main__":
    main()
