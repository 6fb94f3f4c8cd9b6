"""Reference numbers for myoinverse's OpenSim muscles (tests/opensim_muscles.rs), made with
OpenSim 4.6's Python package (never a dependency of the crate or its tests):

    /tmp/osim/bin/python tests/data/opensim_muscles/make_reference.py

One muscle of each class spans a slider joint (musculotendon length = the slider coordinate,
lengthening speed = its speed). For a grid of (l_m, dl_m/dt, excitation, activation, fibre
length) the script sets the state, realises the model to Dynamics and writes what OpenSim
computes: the tendon force, the fibre velocity and the activation rate (the continuous model)
and calcInextensibleTendonActiveFiberForce at full activation (what static optimisation uses).
The muscle parameters are written into each CSV's header line by line as `# name = value`."""
import math
import os
import sys

import opensim as osim

HERE = os.path.dirname(os.path.abspath(__file__))

MODEL = """<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
<Model name="slider">
  <gravity>0 0 0</gravity>
  <BodySet><objects>
    <Body name="block"><mass>1</mass><mass_center>0 0 0</mass_center><inertia>1 1 1 0 0 0</inertia></Body>
  </objects></BodySet>
  <JointSet><objects>
    <SliderJoint name="slider">
      <socket_parent_frame>ground_offset</socket_parent_frame>
      <socket_child_frame>block_offset</socket_child_frame>
      <coordinates><Coordinate name="x"><default_value>0.3</default_value><range>-10 10</range></Coordinate></coordinates>
      <frames>
        <PhysicalOffsetFrame name="ground_offset"><socket_parent>/ground</socket_parent><translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
        <PhysicalOffsetFrame name="block_offset"><socket_parent>/bodyset/block</socket_parent><translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
      </frames>
    </SliderJoint>
  </objects></JointSet>
  <ForceSet><objects>
    <{cls} name="m">
      <GeometryPath name="path"><PathPointSet><objects>
        <PathPoint name="o"><socket_parent_frame>/ground</socket_parent_frame><location>0 0 0</location></PathPoint>
        <PathPoint name="i"><socket_parent_frame>/bodyset/block</socket_parent_frame><location>0 0 0</location></PathPoint>
      </objects></PathPointSet></GeometryPath>
      {props}
    </{cls}>
  </objects></ForceSet>
</Model>
</OpenSimDocument>
"""

# the class, its properties (as written in the .osim), and the grid
CASES = {
    "thelen2003": ("Thelen2003Muscle", [
        ("max_isometric_force", "798.52"), ("optimal_fiber_length", "0.134"),
        ("tendon_slack_length", "0.143"), ("pennation_angle_at_optimal", "0.20943951"),
        ("max_contraction_velocity", "10"), ("activation_time_constant", "0.015"),
        ("deactivation_time_constant", "0.05"), ("FmaxTendonStrain", "0.033"),
        ("FmaxMuscleStrain", "0.6"), ("KshapeActive", "0.5"), ("KshapePassive", "4"),
        ("Af", "0.3"), ("Flen", "1.8"), ("fv_linear_extrap_threshold", "0.95"),
        ("minimum_activation", "0.02"), ("min_control", "0.02"), ("max_control", "1"),
    ]),
    "thelen2003_deprecated": ("Thelen2003Muscle_Deprecated", [
        ("max_isometric_force", "798.52"), ("optimal_fiber_length", "0.134"),
        ("tendon_slack_length", "0.143"), ("pennation_angle_at_optimal", "0.20943951"),
        ("max_contraction_velocity", "10"), ("activation_time_constant", "0.01"),
        ("deactivation_time_constant", "0.04"), ("Vmax", "10"), ("Vmax0", "5"),
        ("FmaxTendonStrain", "0.033"), ("FmaxMuscleStrain", "0.6"), ("KshapeActive", "0.5"),
        ("KshapePassive", "4"), ("damping", "0.05"), ("Af", "0.3"), ("Flen", "1.8"),
        ("min_control", "0"), ("max_control", "1"),
    ]),
    # DAS3's deltoid-like element: a pennated one, the DAS3 passive spline, default curves else
    "schutte1993": ("Schutte1993Muscle_Deprecated", [
        ("max_isometric_force", "118"), ("optimal_fiber_length", "0.1446"),
        ("tendon_slack_length", "0.03"), ("pennation_angle_at_optimal", "0.3"),
        ("max_contraction_velocity", "10"), ("time_scale", "0.1"),
        ("activation1", "50.75286"), ("activation2", "18.69159"), ("damping", "0.1"),
        ("min_control", "0"), ("max_control", "1"),
    ]),
}
PASSIVE_SPLINE = ('<SimmSpline name="passive_force_length_curve">'
                  '<x> -5 0.998 0.999 1 1.1 1.2 1.3 1.4 1.5 1.6 1.601 1.602 5</x>'
                  '<y> 0 0 0 0 0.035 0.12 0.26 0.55 1.17 2 2 2 2</y></SimmSpline>')


def build(cls, props):
    text = "\n".join(f"<{k}>{v}</{k}>" for k, v in props)
    if cls.startswith("Schutte"):
        text += PASSIVE_SPLINE
    path = os.path.join("/tmp", f"myoinverse_{cls}.osim")
    with open(path, "w") as f:
        f.write(MODEL.format(cls=cls, props=text))
    return osim.Model(path)


def grid(name, props):
    p = dict(props)
    lopt = float(p["optimal_fiber_length"])
    ls = float(p["tendon_slack_length"])
    alpha = float(p["pennation_angle_at_optimal"])
    rows = []
    for ln in (0.55, 0.8, 1.0, 1.12, 1.35, 1.6):
        for strain in (-0.01, 0.0, 0.004, 0.012, 0.03, 0.06):
            lce = ln * lopt
            h = lopt * math.sin(alpha)
            along = math.sqrt(max(lce * lce - h * h, 0.0))
            lm = along + ls * (1.0 + strain)
            for v in (-0.6, -0.1, 0.0, 0.05, 0.4):
                for (u, a) in ((1.0, 0.6), (0.3, 0.7), (0.05, 0.05), (1.0, 1.0)):
                    rows.append((lm, v, u, a, lce))
    return rows


def main():
    for name, (cls, props) in CASES.items():
        model = build(cls, props)
        state = model.initSystem()
        muscle = model.getMuscles().get(0)
        coord = model.getCoordinateSet().get(0)
        names = [str(muscle.getStateVariableNames().get(k)) for k in range(muscle.getNumStateVariables())]
        act_name = [n for n in names if n.endswith("activation")][0]
        len_name = [n for n in names if n.endswith("fiber_length")][0]
        out = os.path.join(HERE, f"{name}.csv")
        with open(out, "w") as f:
            f.write(f"# OpenSim {osim.GetVersionAndDate()}: {cls}\n")
            for k, v in props:
                f.write(f"# {k} = {v}\n")
            if cls.startswith("Schutte"):
                f.write("# passive_force_length_curve = DAS3's SimmSpline (see make_reference.py)\n")
            f.write("length,velocity,excitation,activation,fiber_length,tendon_force,fiber_velocity,"
                    "activation_rate,inextensible_force\n")
            for (lm, v, u, a, lce) in grid(name, props):
                coord.setValue(state, lm)
                coord.setSpeedValue(state, v)
                muscle.setStateVariableValue(state, act_name, a)
                muscle.setStateVariableValue(state, len_name, lce)
                controls = model.updControls(state)
                controls.set(0, u)
                model.setControls(state, controls)
                model.realizeDynamics(state)
                force = muscle.getActuation(state)
                model.realizeAcceleration(state)
                dlce = muscle.getStateVariableDerivativeValue(state, len_name)
                dadt = muscle.getStateVariableDerivativeValue(state, act_name)
                # the static-optimisation force changes the state's fibre length in the
                # deprecated classes: computed last, on a copy
                s2 = osim.State(state)
                model.realizeVelocity(s2)
                fopt = muscle.calcInextensibleTendonActiveFiberForce(s2, 1.0)
                f.write(",".join(repr(float(x)) for x in (lm, v, u, a, lce, force, dlce, dadt, fopt)) + "\n")
        print("wrote", out)


if __name__ == "__main__":
    sys.exit(main())
