"""Sweep scaling: 4 short runs with 1 and 2 parallel workers, on the local and the Ray backend.

Each run: ``--epochs`` x 1000 steps of PandaLift-v0 on one in-process env, no
evaluation. Prints the wall time of each (backend, workers), the speed-up of 2
workers over 1, and Ray's overhead per run against the local backend at the
same parallelism (Ray's start-up included, as a user pays it).

    python benchmarks/sweep_scaling.py [--epochs 4] [--repeats 1]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from safegrasp.sweep import expand, run_sweep


def timed(backend: str, workers: int, epochs: int) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        specs = expand(
            {
                "algos": ["ppo", "cppo"],
                "seeds": [0, 1],
                "epochs": epochs,
                "runtime": {"num_envs": 1, "vector": "sync", "tensorboard": False},
                "episodes": 0,
            },
            Path(tmp),
        )
        t0 = time.perf_counter()
        results = run_sweep(
            specs, Path(tmp), backend=backend, max_parallel=workers, echo=lambda *_: None
        )
        wall = time.perf_counter() - t0
        assert all(r["status"] == "done" for r in results), results
        return wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--epochs", type=int, default=4)
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args()
    backends = ["local"]
    try:
        import ray  # noqa: F401

        backends.append("ray")
    except ImportError:
        print("Ray is not installed: measuring the local backend only")
    wall = {}
    for backend in backends:
        for workers in (1, 2):
            wall[backend, workers] = statistics.median(
                timed(backend, workers, args.epochs) for _ in range(args.repeats)
            )
            print(
                f"{backend:5s} {workers} worker(s): {wall[backend, workers]:6.1f} s for 4 runs",
                flush=True,
            )
    for backend in backends:
        print(f"{backend}: speed-up with 2 workers {wall[backend, 1] / wall[backend, 2]:.2f}x")
    if "ray" in backends:
        for workers in (1, 2):
            extra = (wall["ray", workers] - wall["local", workers]) / 4
            print(f"Ray overhead per run at {workers} worker(s): {extra:+.1f} s")


if __name__ == "__main__":
    main()
