"""Where a `workers` rollout step goes: the env, the vector env around it, the policy's
step, and the rest of ``collect_epoch`` (buffer, normaliser, episode bookkeeping).

One :class:`~safegrasp.rollout.SegmentWorker` in this process runs ``--epochs``
segments of ``steps_per_epoch / num_envs`` steps each with an untrained
learner of the config's networks (torch on one thread, as in a worker), after
one segment to warm up; each part is timed around its call. Printed: the
median over ``--repeats`` of each part's microseconds per step, and its share.
Timers add a little to each step, so the parts' sum is a bound on the loop.

    python benchmarks/rollout_step.py [--config FILE] [--epochs 4] [--repeats 3]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
import torch

from safegrasp.algos import PPOLagrangian
from safegrasp.config import TrainConfig
from safegrasp.train import _segment_worker


def timed(fn, totals: dict, key: str):
    """``fn`` that adds its own wall time to ``totals[key]``."""

    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        out = fn(*args, **kwargs)
        totals[key] += time.perf_counter() - t0
        return out

    return wrapper


def one_repeat(cfg: TrainConfig, epochs: int, seed: int) -> dict[str, float]:
    """Microseconds per step of each part over ``epochs`` segments of one worker."""
    torch.manual_seed(seed)
    worker = _segment_worker(cfg, 0)
    try:
        obs_dim = int(np.prod(worker.observation_space.shape))
        act_dim = int(np.prod(worker.action_space.shape))
        learner = PPOLagrangian(obs_dim, act_dim, cfg.algo, cfg.ppo, *cfg.experts)
        norm = cfg.normalizer(obs_dim)
        totals = {"env": 0.0, "vector env": 0.0, "policy step": 0.0}
        vector = worker._one  # the SyncVectorEnv of this worker's one env
        env = vector.envs[0]
        env.step = timed(env.step, totals, "env")
        vector.step = timed(vector.step, totals, "vector env")
        learner.ac.step = timed(learner.ac.step, totals, "policy step")
        worker.collect_segment(cfg, learner.ac, norm, 0)  # warm-up
        for key in totals:
            totals[key] = 0.0
        t0 = time.perf_counter()
        for epoch in range(1, epochs + 1):
            worker.collect_segment(cfg, learner.ac, norm, epoch)
        wall = time.perf_counter() - t0
    finally:
        worker.close()
    steps = epochs * (cfg.steps_per_epoch // cfg.runtime.num_envs)
    totals["vector env"] -= totals["env"]  # the wrapper's own share
    rest = wall - totals["vector env"] - totals["env"] - totals["policy step"]
    return {**{k: v / steps * 1e6 for k, v in totals.items()}, "the rest": rest / steps * 1e6}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="")
    parser.add_argument("--epochs", type=int, default=4)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    if args.epochs < 1 or args.repeats < 1:
        parser.error("--epochs and --repeats must be >= 1")
    cfg = TrainConfig.from_file(args.config) if args.config else TrainConfig()
    torch.set_num_threads(1)
    runs = [one_repeat(cfg, args.epochs, r) for r in range(args.repeats)]
    parts = {key: statistics.median(run[key] for run in runs) for key in runs[0]}
    total = sum(parts.values())
    print(
        f"{args.config or 'the recipe'}, {cfg.policy} policy, one worker, medians of {args.repeats}:"
    )
    for key, us in parts.items():
        print(f"  {key:12s} {us:7.0f} us per step  {us / total:5.0%}")
    print(f"  {'all':12s} {total:7.0f} us per step")


if __name__ == "__main__":
    main()
