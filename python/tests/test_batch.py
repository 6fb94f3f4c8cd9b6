"""The distributed batch: a 2-worker Dask cluster returns what the serial loop returns."""

import numpy as np
import pytest

import myoinverse as mi
from conftest import PLANAR
from myoinverse.batch import perturb_text, perturbed_texts, solve_distributed, solve_serial


def test_perturbation_changes_fmax_and_points():
    text = PLANAR.read_text()
    rng = np.random.default_rng(3)
    new = perturb_text(text, rng)
    base = mi.Model.from_text(text, str(PLANAR))
    model = mi.Model.from_text(new, str(PLANAR))
    for name in base.muscles:
        assert model.muscle_parameters(name)["fmax"] != base.muscle_parameters(name)["fmax"]
    assert "stretch_at_fmax: 0.01)" in new  # only `fmax:` itself is scaled
    assert perturbed_texts(text, 3, seed=5) == perturbed_texts(text, 3, seed=5)


def test_distributed_equals_serial(planar):
    distributed = pytest.importorskip("distributed")
    text = PLANAR.read_text()
    models = [mi.Model.from_text(t, str(PLANAR)) for t in perturbed_texts(text, 8, seed=11)]
    motion = mi.Motion.minimum_jerk(planar, [0.0, 0.3], [1.0, 1.8], 0.1, 0.5, 0.01, 0.6)
    serial = solve_serial(models, motion)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        parallel = solve_distributed(client, models, motion)
        # several motions, one per model, shipped too
        motions = [mi.Motion.minimum_jerk(planar, [0.0, 0.3], [a, 1.8], 0.1, 0.5, 0.01, 0.6)
                   for a in np.linspace(0.6, 1.2, len(models))]
        parallel_many = solve_distributed(client, models, motions)
    assert len(parallel) == len(serial)
    for a, b in zip(serial, parallel):
        np.testing.assert_array_equal(a["force"], b["force"])
        np.testing.assert_array_equal(a["input"], b["input"])
        assert a["status"] == b["status"]
    forces = [r["force"] for r in serial]
    assert not np.array_equal(forces[0], forces[1])  # the models differ, so do the forces
    for model, mo, b in zip(models, motions, parallel_many):
        np.testing.assert_array_equal(mi.solve(model, mo).force, b["force"])
