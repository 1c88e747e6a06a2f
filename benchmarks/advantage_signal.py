"""Do a run's advantages say what its rewards say? One epoch of its learner, per phase.

Loads RUN's checkpoint (learner, normaliser, multiplier), collects one training
epoch with it exactly as ``safegrasp train`` would (sync vector env, the run's
start curricula) and prints, for the rows of each phase that has a goal offset
(lift, carry, release), the correlation with the part of each row's action noise
that points at the goal (observation entries 21-23, the goal's offset from the
object) of: the step's reward; the advantage at the run's GAE lambda and at a
few others, including 0 (one step: the critic's own error); and the cost
advantage, with the two advantages' spreads and the multiplier. A policy
gradient can only follow the goal where the advantage correlation is clearly
positive; docs/results.md, "The carry's critic", is what it found on Place.

    python benchmarks/advantage_signal.py RUN [--seed 0]
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import numpy as np
import torch

from safegrasp.algos import PPOLagrangian, RolloutBuffer
from safegrasp.algos.buffer import compute_gae
from safegrasp.checkpoint import load_checkpoint
from safegrasp.config import CHECKPOINT, TrainConfig
from safegrasp.envs.phases import PHASES
from safegrasp.rollout import collect_epoch
from safegrasp.train import _make_vector

PHASE, GOAL = 24, slice(21, 24)
"""The full observation's phase index and goal offset (``safegrasp.envs.observation``)."""


def corr(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.corrcoef(a, b)[0, 1]) if len(a) > 2 and a.std() and b.std() else float("nan")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path)
    parser.add_argument("--seed", type=int, default=0, help="torch seed of the epoch's noise")
    args = parser.parse_args()
    state = load_checkpoint(args.run / CHECKPOINT)
    cfg = TrainConfig.from_dict(state["config"])
    cfg = replace(cfg, runtime=replace(cfg.runtime, vector="sync"))
    if cfg.env.obs_mode != "full" or not cfg.normalize_obs:
        raise SystemExit(f"{args.run}: needs a run with obs_mode full and normalize_obs")
    obs_dim, act_dim = int(state["obs_dim"]), int(state["act_dim"])
    learner = PPOLagrangian(obs_dim, act_dim, cfg.algo, cfg.ppo, *cfg.experts)
    learner.load_state_dict(state["learner"])
    norm = cfg.normalizer(obs_dim)
    norm.load_state_dict(state["obs_norm"])
    envs = _make_vector(cfg)
    torch.manual_seed(args.seed)
    n = cfg.runtime.num_envs
    buf = RolloutBuffer(cfg.steps_per_epoch // n, n, obs_dim, act_dim)
    totals = {"steps": 0, "cost": 0.0, "faults": 0}
    collect_epoch(cfg, envs, learner.ac, buf, int(state["epoch"]), totals, norm)
    envs.close()
    data, ends = {k: v.copy() for k, v in buf.data.items()}, buf.ends.copy()
    groups = learner.adv_groups(buf.obs)
    batch = buf.finish(cfg.ppo.gamma, cfg.ppo.lam, cfg.ppo.cost_gamma, cfg.ppo.cost_lam, groups)
    obs, act = batch["obs"].numpy(), batch["act"].numpy()
    with torch.no_grad():
        mean = learner.ac.pi.distribution(batch["obs"]).mean.numpy()
    goal = obs[:, GOAL] * np.sqrt(norm.var[GOAL] + norm.eps) + norm.mean[GOAL]  # raw, m
    direction = goal / (np.linalg.norm(goal, axis=1, keepdims=True) + 1e-9)
    toward = ((act - mean)[:, :3] * direction).sum(1)
    phase = np.round(obs[:, PHASE]).astype(int)
    lams = sorted({cfg.ppo.lam, 0.9, 0.5, 0.0}, reverse=True)
    advs = {
        lam: compute_gae(data["rew"], data["val"], data["next_val"], ends, cfg.ppo.gamma, lam)
        for lam in lams
    }
    print(f"{args.run}, epoch {int(state['epoch'])}, penalty {learner.penalty:.3f}")
    print("correlation with the action noise toward the goal, per phase:")
    for k in (PHASES.index(p) for p in ("lift", "carry", "release")):
        rows = phase == k
        if rows.sum() < 3:
            continue
        line = [
            f"  {PHASES[k]:8s} {rows.sum():4d} rows: reward {corr(data['rew'].ravel()[rows], toward[rows]):+.3f}"
        ]
        line += [
            f"adv(lam {lam:g}) {corr(advs[lam].ravel()[rows], toward[rows]):+.3f}" for lam in lams
        ]
        cadv = batch["cadv"].numpy()[rows]
        line.append(f"cost adv {corr(cadv, toward[rows]):+.3f}")
        print(", ".join(line))
        print(
            f"  {'':8s} spreads: advantage {batch['adv'].numpy()[rows].std():.2f} "
            f"(standardised over the batch), cost advantage {cadv.std():.2f}"
        )


if __name__ == "__main__":
    main()
