"""myoinverse: muscle forces, states and neural inputs from a movement (Happee 1994).

Inverse dynamics plus per-sample load sharing under the muscles' dynamic bounds, with the
muscle model inverted stage by stage: the Rust library ``myoinverse``, from Python.

    >>> import myoinverse as mi
    >>> model = mi.Model.bundled("happee1994_arm")
    >>> motion = mi.Motion.from_file("motion.csv", model)
    >>> solution = mi.solve(model, motion)
    >>> solution.force.shape            # samples x muscles (N)
    >>> solution["anteflexor.input"]    # any column of the CLI's SOLUTION.csv, by name

Every error of the library is raised as :class:`myoinverse.Error` with the library's message
(``file:line:column: what was expected``). Solves, simulations and geometry release the GIL,
so Python threads run them in parallel; models and motions pickle (as their text and arrays),
so Dask or multiprocessing workers get them once (docs/python.md).
"""

from __future__ import annotations

import numpy as np

from . import _myoinverse as _native
from ._myoinverse import Error, Model

__all__ = ["Error", "Model", "Motion", "Solution", "Simulation", "Geometry", "solve", "simulate", "geometry"]


def _array(raw, rows=None, cols=None):
    a = np.frombuffer(raw, dtype="<f8")
    if rows is not None and cols is not None:
        a = a.reshape(rows, cols)
    return a


def _flat(values, what):
    a = np.ascontiguousarray(values, dtype=np.float64)
    return a.reshape(-1).tolist(), a.shape


class Motion:
    """A sampled movement of a model's DOFs (rad, rad/s, rad/s^2 or m, m/s, m/s^2).

    ``Motion(model, time, positions, velocities=None, accelerations=None, external=None,
    smooth=None, lowpass=None, **smoothing_options)``: arrays of samples x DOFs (a 1-D array
    for a one-DOF model). With positions only, give ``smooth`` ("spline", "triphasic",
    "lowpass", "fourier") or ``lowpass=HZ``; options as the CLI's (``cutoff``, ``order``,
    ``variance``, ``edf``, ``lambda_``, ``harmonics``, ``period``, ``mirrored``, ``min_t1``).
    """

    __slots__ = ("_m",)

    def __init__(self, model, time, positions, velocities=None, accelerations=None, external=None,
                 smooth=None, lowpass=None, coordinates_only=False, **smoothing_options):
        time, _ = _flat(time, "time")
        flat = lambda v, what: None if v is None else _flat(v, what)[0]  # noqa: E731
        self._m = _native._motion_from_arrays(
            model, time, flat(positions, "positions"), flat(velocities, "velocities"),
            flat(accelerations, "accelerations"), flat(external, "external"), smooth, lowpass,
            smoothing_options or None, coordinates_only)

    @classmethod
    def _wrap(cls, native):
        m = cls.__new__(cls)
        m._m = native
        return m

    @classmethod
    def from_file(cls, path, model, smooth=None, lowpass=None, start=None, end=None,
                  coordinates_only=False, **smoothing_options):
        """Reads a motion of ``model`` from MOTION.csv or an OpenSim .mot/.sto (degrees
        converted for the angles), smoothed if asked, over [start, end] (s)."""
        return cls._wrap(_native._motion_from_file(
            str(path), model, smooth, lowpass, smoothing_options or None, start, end, coordinates_only))

    @classmethod
    def minimum_jerk(cls, model, start_position, end_position, start, duration, dt, end):
        """A minimum-jerk movement (Flash and Hogan 1985) of every DOF from ``start_position``
        to ``end_position`` (one value per DOF), starting at ``start`` s and lasting
        ``duration`` s, sampled every ``dt`` over [0, ``end``] s; exact derivatives."""
        return cls._wrap(_native._minimum_jerk(
            model, _flat(start_position, "")[0], _flat(end_position, "")[0], start, duration, dt, end))

    @classmethod
    def coordinates(cls, model, time, positions):
        """Coordinates only (no derivatives): for :func:`geometry`, not for a solve."""
        return cls(model, time, positions, coordinates_only=True)

    @property
    def dofs(self):
        return self._m.dofs

    @property
    def samples(self):
        return self._m.samples

    @property
    def time(self):
        return _array(self._m._time())

    def _per_dof(self, raw):
        return _array(raw, self.samples, len(self.dofs))

    @property
    def positions(self):
        return self._per_dof(self._m._position())

    @property
    def velocities(self):
        return self._per_dof(self._m._velocity())

    @property
    def accelerations(self):
        return self._per_dof(self._m._acceleration())

    @property
    def external(self):
        return self._per_dof(self._m._external())

    def to_csv(self):
        """MOTION.csv text, as the CLI writes it."""
        return self._m.to_csv()

    def __repr__(self):
        return repr(self._m)

    def __reduce__(self):
        return (Motion._wrap, (self._m,))


class _Table:
    """Columns by name (``result["biceps.force"]``) as numpy arrays; text columns as lists."""

    __slots__ = ("_r",)

    def __init__(self, native):
        self._r = native

    @property
    def names(self):
        """The columns, in the order of the CLI's CSV file."""
        return self._r.names

    @property
    def muscles(self):
        return self._r.muscles

    @property
    def dofs(self):
        return self._r.dofs

    @property
    def samples(self):
        return self._r.samples

    @property
    def time(self):
        return self["time"]

    def __getitem__(self, name):
        raw = self._r._column(name)
        return raw if isinstance(raw, list) else _array(raw)

    def __contains__(self, name):
        return name in self._r.names

    def __len__(self):
        return self._r.samples

    def columns(self, suffix):
        """samples x muscles array of the columns ``<muscle>.<suffix>`` (e.g. "input")."""
        return np.column_stack([self[f"{m}.{suffix}"] for m in self.muscles])

    def to_csv(self):
        """The table as the CLI writes it (CSV, 12 significant digits)."""
        return self._r.to_csv()

    def to_dict(self):
        return {n: self[n] for n in self.names}

    def to_pandas(self):
        """A pandas DataFrame of every column (pandas must be installed)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("to_pandas() needs pandas: pip install pandas") from e
        return pd.DataFrame(self.to_dict())

    def __repr__(self):
        return f"{type(self).__name__}({self.samples} samples, {len(self.names)} columns)"


class Solution(_Table):
    """An inverse solve's result: the columns of the CLI's SOLUTION.csv, by name."""

    __slots__ = ()

    @property
    def force(self):
        """Chosen force per sample and muscle (N), samples x muscles."""
        return _array(self._r._force(), self.samples, len(self.muscles))

    @property
    def input(self):
        """Neural input per sample and muscle (-), samples x muscles (NaN where undetermined)."""
        return self.columns("input")

    @property
    def status(self):
        """Per-sample status: ``ok``, ``infeasible(<dof>)``, ``fault(<muscle>)``..."""
        return self._r.status

    @property
    def diagnostics(self):
        """Counters and figures of the solve (a dict; ``times`` per stage in s)."""
        return self._r.diagnostics

    @property
    def summary(self):
        """The summary the CLI prints."""
        return self._r.summary

    def __str__(self):
        return self.summary


class Simulation(_Table):
    """A forward simulation: the columns of the CLI's simulated MOTION.csv."""

    __slots__ = ()

    @property
    def force(self):
        """Force per sample and muscle (N), samples x muscles."""
        return _array(self._r._force(), self.samples, len(self.muscles))

    @property
    def motion(self):
        """The simulated movement, as a :class:`Motion` (to solve it back)."""
        return Motion._wrap(self._r.motion)


class Geometry(_Table):
    """Lengths and moment arms per frame: ``<muscle>.length``, ``<muscle>.moment_arm.<dof>`` (m)."""

    __slots__ = ()

    @property
    def lengths(self):
        """samples x muscles musculotendon lengths (m)."""
        return self.columns("length")

    def moment_arms(self, dof):
        """samples x muscles moment arms about ``dof`` (m)."""
        return self.columns(f"moment_arm.{dof}")


def solve(model, motion, criterion=None, dt=None, static=False, one_stage=False, parallel_muscles=False):
    """Solves the inverse problem for ``motion`` on ``model`` (the CLI's ``solve``).

    ``criterion``: another load-sharing criterion, e.g. ``"power(p: 3.0)"``; ``dt``: resample
    the motion at this interval (s) first; ``static``: classic static optimisation (no muscle
    dynamics); ``one_stage``: the one-stage inversion; ``parallel_muscles``: each sample's
    muscles over the machine's cores (for one trial of many muscles; the same numbers, bit for
    bit; leave it off when trials already run in parallel, as in ``myoinverse.batch``). The GIL
    is released during the solve.
    """
    return Solution(_native._solve(model, motion._m, criterion, dt, static, one_stage, parallel_muscles))


def simulate(model, inputs_time, inputs, dt=0.01, duration=None):
    """Forward simulation from neural inputs (``inputs``: times x muscles, in [0, 1], linear
    between rows), output every ``dt`` s over ``duration`` s (default: to the last input time)."""
    time, _ = _flat(inputs_time, "inputs_time")
    values, _ = _flat(inputs, "inputs")
    return Simulation(_native._simulate(model, time, values, dt, duration))


def geometry(model, motion):
    """Lengths and moment arms of every muscle over ``motion``'s coordinates."""
    return Geometry(_native._geometry(model, motion._m))
