"""Soak test (not a unit test): many steps, resets and env lifecycles, memory sampled.

1. ``--steps`` environment steps with random actions and ``--resets`` resets
   (an episode is cut every ``steps / resets`` steps), on one env;
2. ``--cycles`` rounds of creating, stepping and closing an env, and of an
   ``AsyncVectorEnv`` of 2 workers;
then prints resident memory at intervals, its growth, the PyBullet clients
still connected, and the worker processes left alive. Goals: growth under
50 MB, no leaked client or worker.

    python benchmarks/soak.py [--steps 100000] [--resets 10000] [--cycles 50]
"""

from __future__ import annotations

import argparse
import gc
import multiprocessing as mp
import resource
import time

import gymnasium as gym
import numpy as np
import pybullet

import safegrasp  # noqa: F401


def rss_mb() -> float:
    """Current resident set size of this process, MB (from /proc)."""
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    return pages * resource.getpagesize() / 2**20


def connected_clients(max_id: int = 4096) -> int:
    return sum(1 for i in range(max_id) if pybullet.getConnectionInfo(i)["isConnected"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100_000)
    parser.add_argument("--resets", type=int, default=10_000)
    parser.add_argument("--cycles", type=int, default=50)
    args = parser.parse_args()

    t0 = time.perf_counter()
    env = gym.make("safegrasp/PandaLift-v0", obs_mode="full")
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    every = max(1, args.steps // args.resets)
    samples = [(0, rss_mb())]
    warm = None
    resets = 0
    for t in range(1, args.steps + 1):
        _, r, term, trunc, info = env.step(rng.uniform(-1, 1, 4))
        assert np.isfinite(r) and info["cost"] in (0.0, 1.0)
        if term or trunc or t % every == 0:
            env.reset()
            resets += 1
        if t == min(2000, args.steps):
            warm = rss_mb()  # after allocator and caches warm up
        if t % (args.steps // 10 or 1) == 0:
            samples.append((t, rss_mb()))
    env.close()
    print(f"steps {args.steps}, resets {resets}, {time.perf_counter() - t0:.0f} s")
    print("RSS (MB) by step: " + ", ".join(f"{t}: {m:.0f}" for t, m in samples))
    step_growth = samples[-1][1] - (warm or samples[0][1])

    before = rss_mb()
    for _ in range(args.cycles):
        e = gym.make("safegrasp/PandaPlace-v0", object="teacup")
        e.reset(seed=1)
        for _ in range(20):
            e.step(e.action_space.sample())
        e.close()
    for _ in range(max(1, args.cycles // 10)):
        v = gym.vector.AsyncVectorEnv([lambda: gym.make("safegrasp/PandaLift-v0")] * 2)
        v.reset(seed=0)
        v.step(v.action_space.sample())
        v.close()
    gc.collect()
    cycle_growth = rss_mb() - before
    clients = connected_clients()
    workers = len(mp.active_children())
    print(f"after warm-up, growth over the steps: {step_growth:+.1f} MB")
    print(
        f"growth over {args.cycles} env create/close cycles and vector-env cycles: {cycle_growth:+.1f} MB"
    )
    print(f"PyBullet clients still connected: {clients}; worker processes alive: {workers}")
    ok = step_growth < 50 and cycle_growth < 50 and clients == 0 and workers == 0
    print("PASS" if ok else "FAIL")
    raise SystemExit(0 if ok else 1)


if __name__ == "__main__":
    main()
