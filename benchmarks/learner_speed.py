"""The learner's own speed, without envs, as ratios measured in one run (medians).

Times, on a config's network sizes and observation (synthetic data, torch on
one thread, as the update gets it on this machine's 2 cores):
  * one epoch's update on 1000 rows (``--policy-steps`` policy steps, the
    typical early stop of the runs here; the critics' 80), with the critics
    fitted beside the policy's steps (``concurrent``, the default) and one
    after the other;
  * one rollout step (one row), its expert found once for the three networks
    (the default) and by torch's ops on the row (``Router.index``: the same
    numbers, tested).
for the flat policy and the hierarchical one (one network per phase),
interleaved ``--repeats`` times. Both pairs compute the same numbers to the bit;
only the time differs.

    python benchmarks/learner_speed.py [--config FILE] [--repeats 8]   (default: Lift's recipe)
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import time
from dataclasses import replace

import torch

from safegrasp.algos import PPOLagrangian
from safegrasp.config import TrainConfig
from safegrasp.envs.observation import index


def learner(cfg: TrainConfig, flat: bool, concurrent: bool, policy_steps: int) -> PPOLagrangian:
    ppo = replace(cfg.ppo, train_pi_iters=policy_steps, target_kl=1e9)
    experts = (1, -1, ()) if flat else cfg.experts
    obs_dim = len(index("full"))
    return PPOLagrangian(obs_dim, 4, cfg.algo, ppo, *experts, concurrent=concurrent)


def batch_for(learner: PPOLagrangian, column: int, rows: int, seed: int) -> dict:
    gen = torch.Generator().manual_seed(seed)
    obs = torch.randn(rows, len(index("full")), generator=gen)
    obs[:, column] = torch.randint(0, 3, (rows,), generator=gen).float()  # the phases
    with torch.no_grad():
        dist = learner.ac.pi.distribution(obs)
        act = dist.sample()
        logp = dist.log_prob(act).sum(-1)
    noise = {k: torch.randn(rows, generator=gen) for k in ("adv", "cadv", "ret", "cret")}
    return {"obs": obs, "act": act, "logp": logp, **noise}


def update_seconds(cfg, flat: bool, variant: str, policy_steps: int, seed: int) -> float:
    torch.manual_seed(seed)
    learn = learner(cfg, flat, variant != "one loop after the other", policy_steps)
    batch = batch_for(learn, cfg.experts[1], 1000, seed)
    t0 = time.perf_counter()
    learn.update(batch, [1.0])
    return time.perf_counter() - t0


def step_microseconds(cfg, flat: bool, variant: str, steps: int, seed: int) -> float:
    torch.manual_seed(seed)
    learn = learner(cfg, flat, True, 1)
    ac, obs = learn.ac, batch_for(learn, cfg.experts[1], 1, seed)["obs"]
    if variant == "per row":
        ac.pi.router.route = ac.pi.router.index  # each row's expert by torch's ops
    for _ in range(50):
        ac.step(obs)
    t0 = time.perf_counter()
    for _ in range(steps):
        ac.step(obs)
    return (time.perf_counter() - t0) / steps * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", default="")
    parser.add_argument("--repeats", type=int, default=8)
    parser.add_argument("--policy-steps", type=int, default=5)
    parser.add_argument("--steps", type=int, default=2000, help="rollout steps per timing")
    args = parser.parse_args()
    if args.repeats < 1 or args.policy_steps < 0 or args.steps < 1:
        parser.error("--repeats and --steps must be >= 1, --policy-steps >= 0")
    cfg = TrainConfig.from_file(args.config) if args.config else TrainConfig()
    if cfg.policy == "flat":
        cfg = replace(cfg, policy="hierarchical")  # the phase networks' sizes and column
    torch.set_num_threads(1)
    variants = {  # each compared with the one before it
        "update": ("one loop after the other", "concurrent"),
        "step": ("per row", "found once"),
    }
    times: dict[tuple, list[float]] = {}
    for r in range(args.repeats):
        for flat in (True, False):
            for variant in variants["update"]:
                seconds = update_seconds(cfg, flat, variant, args.policy_steps, r)
                times.setdefault(("update", flat, variant), []).append(seconds)
            for variant in variants["step"]:
                us = step_microseconds(cfg, flat, variant, args.steps, r)
                times.setdefault(("step", flat, variant), []).append(us)
    print(f"{args.config or 'the recipe'}, {args.repeats} interleaved repeats, medians (range):")
    for what, unit in (("update", "s"), ("step", "us")):
        for flat in (True, False):
            names = variants[what]
            for before, after in itertools.pairwise(names):
                old, new = times[(what, flat, before)], times[(what, flat, after)]
                ratios = [n / o for n, o in zip(new, old, strict=True)]
                print(
                    f"  {what}, {'flat' if flat else 'hierarchical'}: {before} "
                    f"{statistics.median(old):.3g} {unit}, {after} "
                    f"{statistics.median(new):.3g} {unit}; {after} / {before} "
                    f"{statistics.median(ratios):.2f} ({min(ratios):.2f}-{max(ratios):.2f})"
                )


if __name__ == "__main__":
    main()
