"""Solves per second of a batch of planar-arm trials: serially, with Python threads, and on a
local Dask cluster.

    python python/benchmarks/batch_bench.py [--trials 200] [--threads 2] [--workers 2]

Every trial is a perturbed planar arm (myoinverse.batch.perturbed_texts) solving the same
minimum-jerk reach (81 samples at 10 ms). Model building is outside the timings; the cluster's
start-up is outside too, but shipping the models and the motion to it is inside. Each figure is
the best of --repeats runs. The three ways must give the same forces (checked).
"""

import argparse
import os
import pathlib
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import myoinverse as mi
from myoinverse.batch import perturbed_texts, solve_arrays, solve_distributed

ROOT = pathlib.Path(__file__).resolve().parents[2]
PLANAR = ROOT / "models" / "planar_arm" / "planar_arm.ron"


def best(f, repeats):
    times, result = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = f()
        times.append(time.perf_counter() - t0)
    return min(times), result


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--trials", type=int, default=200)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--repeats", type=int, default=3)
    a = p.parse_args()

    models = [mi.Model.from_text(t, str(PLANAR)) for t in perturbed_texts(PLANAR.read_text(), a.trials, seed=1)]
    motion = mi.Motion.minimum_jerk(models[0], [0.0, 0.3], [1.0, 1.8], 0.1, 0.5, 0.01, 0.8)
    print(f"{a.trials} planar-arm trials, {motion.samples} samples each; {os.cpu_count()} CPUs")

    t_serial, serial = best(lambda: [solve_arrays(m, motion) for m in models], a.repeats)
    print(f"serial            {t_serial:7.3f} s  {a.trials / t_serial:7.1f} solves/s")

    with ThreadPoolExecutor(a.threads) as pool:
        t_threads, threaded = best(lambda: list(pool.map(lambda m: solve_arrays(m, motion), models)), a.repeats)
    print(f"{a.threads} threads         {t_threads:7.3f} s  {a.trials / t_threads:7.1f} solves/s"
          f"  ({t_serial / t_threads:.2f}x)")

    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=a.workers, threads_per_worker=1, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        solve_distributed(client, models[:a.workers], motion)  # warm the workers (imports)
        t_dask, dask = best(lambda: solve_distributed(client, models, motion), a.repeats)
    print(f"dask {a.workers} workers    {t_dask:7.3f} s  {a.trials / t_dask:7.1f} solves/s"
          f"  ({t_serial / t_dask:.2f}x)")

    for r in (threaded, dask):
        for x, y in zip(serial, r):
            np.testing.assert_array_equal(x["force"], y["force"])
    print("the three give identical forces")


if __name__ == "__main__":
    main()
