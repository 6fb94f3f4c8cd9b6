"""200 perturbed planar arms solved on a 2-worker Dask cluster; the spread of the forces.

    python python/examples/batch.py [--trials 200] [--out out/python_batch]

Each trial scales every muscle's Fmax by 1 + 0.1 N(0, 1) and the first coordinate of each via
point (its distance from the joint axis, hence the moment arms) by 1 + 0.05 N(0, 1), then
solves the same minimum-jerk reach. Writes <out>.csv (time, per muscle the mean and the 5 and
95 percentiles of the force) and, when matplotlib is installed, <out>.png.
"""

import argparse
import pathlib
import time

import numpy as np
from dask.distributed import Client, LocalCluster

import myoinverse as mi
from myoinverse.batch import perturbed_texts, solve_distributed

ROOT = pathlib.Path(__file__).resolve().parents[2]
PLANAR = ROOT / "models" / "planar_arm" / "planar_arm.ron"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=200)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", default=str(ROOT / "out" / "python_batch"))
    args = parser.parse_args()

    texts = perturbed_texts(PLANAR.read_text(), args.trials, seed=args.seed)
    models = [mi.Model.from_text(t, str(PLANAR)) for t in texts]
    motion = mi.Motion.minimum_jerk(models[0], [0.0, 0.3], [1.0, 1.8], 0.1, 0.5, 0.01, 0.8)

    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster, Client(cluster) as client:
        t0 = time.perf_counter()
        results = solve_distributed(client, models, motion)
        elapsed = time.perf_counter() - t0
    print(f"{len(results)} solves on 2 workers in {elapsed:.2f} s ({len(results) / elapsed:.1f} per s)")
    bad = sum(any(s != "ok" for s in r["status"]) for r in results)
    print(f"trials with infeasible or faulty samples: {bad}")

    t = results[0]["time"]
    force = np.stack([r["force"] for r in results])  # trials x samples x muscles
    mean = force.mean(axis=0)
    lo, hi = np.percentile(force, [5, 95], axis=0)
    muscles = models[0].muscles
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    header = ["time"] + [f"{m}.{k}" for m in muscles for k in ("mean", "p05", "p95")]
    columns = [t] + [c for i in range(len(muscles)) for c in (mean[:, i], lo[:, i], hi[:, i])]
    np.savetxt(out.with_suffix(".csv"), np.column_stack(columns), delimiter=",",
               header=",".join(header), comments="", fmt="%.9g")
    print(f"wrote {out.with_suffix('.csv')}")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no figure (pip install matplotlib)")
        return
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for i, m in enumerate(muscles):
        (line,) = ax.plot(t, mean[:, i], label=m)
        ax.fill_between(t, lo[:, i], hi[:, i], color=line.get_color(), alpha=0.25)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("force (N)")
    ax.set_title(f"planar arm reach: mean and 5-95 % of {len(results)} perturbed models")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out.with_suffix(".png"), dpi=110)
    print(f"wrote {out.with_suffix('.png')}")


if __name__ == "__main__":
    main()
