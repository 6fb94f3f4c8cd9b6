"""Many solves at once: perturbed models, and the distributed recipe (Dask ``distributed``).

A :class:`myoinverse.Model` pickles as its text (plus its source path, from which a URDF is
found), a :class:`myoinverse.Motion` as its arrays; so ``client.scatter`` ships each once to
the workers, and every task there gets the rebuilt objects by reference. The task returns plain
numpy arrays (:func:`solve_arrays`), which gather cheaply.

    from dask.distributed import Client, LocalCluster
    import myoinverse as mi
    from myoinverse.batch import perturbed_texts, solve_distributed

    text = open("models/planar_arm/planar_arm.ron").read()
    models = [mi.Model.from_text(t, "models/planar_arm/planar_arm.ron")
              for t in perturbed_texts(text, 200, seed=1)]
    motion = mi.Motion.minimum_jerk(models[0], [0, 0.3], [1, 1.8], 0.1, 0.5, 0.01, 0.8)
    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
        results = solve_distributed(client, models, motion)   # list of dicts of arrays
"""

from __future__ import annotations

import re

import numpy as np

import myoinverse as mi

_FMAX = re.compile(r"(\bfmax:\s*)([0-9.eE+-]+)")
_POSITION = re.compile(r"(position:\s*\(\s*)([0-9.eE+-]+)")


def perturb_text(text, rng, fmax_sd=0.1, arm_sd=0.05):
    """The model text with every ``fmax:`` scaled by 1 + fmax_sd N(0, 1) and the first
    coordinate of every via point's ``position: (x, ...)`` by 1 + arm_sd N(0, 1): the maximal
    forces and (through the points' distances from the joints) the moment arms jittered."""

    def scale(sd):
        def f(m):
            return f"{m.group(1)}{float(m.group(2)) * (1.0 + sd * rng.standard_normal())!r}"

        return f

    text = _FMAX.sub(scale(fmax_sd), text)
    return _POSITION.sub(scale(arm_sd), text)


def perturbed_texts(text, count, seed=0, fmax_sd=0.1, arm_sd=0.05):
    """``count`` perturbed versions of a model text (:func:`perturb_text`), reproducibly."""
    rng = np.random.default_rng(seed)
    return [perturb_text(text, rng, fmax_sd, arm_sd) for _ in range(count)]


def solve_arrays(model, motion, criterion=None, dt=None, static=False):
    """One solve, as plain arrays: ``time``, ``force`` (samples x muscles), ``input``,
    ``status`` (list of str) and ``max_residual``: what a worker sends back."""
    s = mi.solve(model, motion, criterion=criterion, dt=dt, static=static)
    return {
        "time": s.time,
        "force": s.force,
        "input": s.input,
        "status": s.status,
        "max_residual": s.diagnostics["max_residual"],
    }


def solve_serial(models, motions):
    """The serial loop: :func:`solve_arrays` of each (model, motion) pair (a single motion is
    used for every model)."""
    if isinstance(motions, mi.Motion):
        motions = [motions] * len(models)
    return [solve_arrays(m, mo) for m, mo in zip(models, motions)]


def solve_distributed(client, models, motions, **options):
    """:func:`solve_arrays` of each (model, motion) pair on a Dask cluster, results in order.

    Each model and motion is shipped once (``client.scatter``; a single motion is broadcast to
    every worker), the tasks take them by reference, the arrays are gathered. The scattered
    data get keys of their own (``hash=False``): with content-hashed keys a second call with the
    same models reuses the first call's keys, and the first call's futures, released, take the
    data from under the second call ("lost dependencies", seen once in CI)."""
    single = isinstance(motions, mi.Motion)
    model_futures = client.scatter(list(models), hash=False)
    if single:
        motion_future = client.scatter(motions, broadcast=True, hash=False)
        motion_futures = [motion_future] * len(models)
    else:
        motion_futures = client.scatter(list(motions), hash=False)
    futures = client.map(solve_arrays, model_futures, motion_futures, pure=False, **options)
    return client.gather(futures)
