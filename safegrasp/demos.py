"""Behaviour cloning from the scripted controller: a policy's first guess (ours).

The paper learns every phase from scratch. Our Place carries that do so often
commit, in their first epochs, to a direction that pins the object against a
wall of the workspace, and the later signal cannot move them (docs/results.md).
``TrainConfig.demos.episodes`` > 0 starts a fresh run instead with the policy's mean
fitted to what :class:`~safegrasp.envs.scripted.ScriptedGrasp` does in the states it
visits: that many episodes in the training envs (their start curricula included), each
action executed with Gaussian noise of ``demos.noise`` added, while the label is
the controller's own, noise-free action (DART, Laskey et al. 2017: the noise
shows the demonstrator its own mistakes to correct). Only the rows of the
phases that start fresh are fitted: not those ``init_from`` gave the run, frozen
(``freeze_reused``) or not, whose learned skill a fit to the demonstrator would
overwrite (and ScriptedGrasp's approach and grasp clone badly). The
demonstration steps count as the run's environment steps and their cost as
its cost. cPPO then trains from that policy as from any other;
``demos.critic_warmup`` epochs first let only the critics learn, so the
first policy updates follow a critic that has seen the cloned policy. The cloning
goes on alongside: every policy step of every epoch also descends ``demos.weight`` times the
squared error on the same rows (DAPG, Rajeswaran et al. 2018, with a squared
error for the log-likelihood; the rows live in the checkpoint, so a resumed run
uses the same ones).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import torch

from safegrasp.config import TrainConfig
from safegrasp.envs.make import make_env
from safegrasp.envs.observation import index
from safegrasp.envs.phases import PHASES
from safegrasp.envs.scripted import ScriptedGrasp

if TYPE_CHECKING:
    from safegrasp.algos import PPOLagrangian, RunningNormalizer
    from safegrasp.algos.ppo import DemoBatch

DEMO_SEED = 7_000_000
"""Offset of the demonstration episodes' reset seeds from the run's seed (apart
from the training epochs' and the evaluation's seeds)."""


@dataclass
class Demos:
    """The demonstrations' rows: raw observations, the controller's actions, phases."""

    obs: np.ndarray
    act: np.ndarray
    phase: np.ndarray
    steps: int
    cost: float
    successes: int


def collect(cfg: TrainConfig, episodes: int, noise: float) -> Demos:
    """Run the scripted controller for ``episodes`` episodes in one training env of
    ``cfg`` (seeded from ``cfg.seed``), executing its actions with noise ``noise``
    (``TrainConfig`` has checked that the env and observation suit the controller)."""

    env = make_env(cfg, training=True)
    expert = ScriptedGrasp("full", cfg.env.task)
    rng = np.random.default_rng(cfg.seed + DEMO_SEED)
    column = index("full")["phase"]
    obs_rows, act_rows = [], []
    steps, cost, successes = 0, 0.0, 0
    try:
        for i in range(episodes):
            obs, _ = env.reset(seed=cfg.seed + DEMO_SEED + i)
            expert.reset()
            done, info = False, {}
            while not done:
                action = expert(obs)
                obs_rows.append(obs)
                act_rows.append(action)
                noisy = np.clip(action + rng.normal(0.0, noise, action.shape), -1.0, 1.0)
                obs, _, terminated, truncated, info = env.step(noisy.astype(np.float32))
                steps += 1
                cost += float(info["cost"])
                done = terminated or truncated
            successes += int(info.get("is_success", False))
    finally:
        env.close()
    obs_arr = np.asarray(obs_rows, dtype=np.float32)
    return Demos(
        obs=obs_arr,
        act=np.asarray(act_rows, dtype=np.float32),
        phase=np.round(obs_arr[:, column]).astype(int),
        steps=steps,
        cost=cost,
        successes=successes,
    )


def clone_demos(
    cfg: TrainConfig,
    learner: PPOLagrangian,
    norm: RunningNormalizer | None,
    reused: list[str],
) -> tuple[dict[str, float], tuple[np.ndarray, np.ndarray]]:
    """Collect ``cfg.demos.episodes`` demonstrations and fit ``learner``'s policy to the rows of
    every phase not in ``reused`` (the phases ``init_from`` gave); the normaliser first
    folds in all their observations, as a rollout would. Returns what to log, and the
    fitted rows (raw observations, actions) for :func:`demo_batch`."""
    episodes = cfg.demos.episodes
    demos = collect(cfg, episodes, cfg.demos.noise)
    if norm is not None:
        norm.update(demos.obs)
    keep = ~np.isin(demos.phase, [PHASES.index(p) for p in reused])
    if not keep.any():
        raise ValueError(
            f"the {episodes} demonstration episodes reached none of the phases to fit "
            f"(reused: {reused}); raise demos or add the start curricula that reach them"
        )
    obs = demos.obs[keep]
    x = torch.as_tensor(norm(obs) if norm is not None else obs)
    act = demos.act[keep]
    before, after = learner.clone(x, torch.as_tensor(act), iters=cfg.demos.iters)
    log = {
        "episodes": episodes,
        "steps": demos.steps,
        "cost": demos.cost,
        "success_rate": demos.successes / episodes,
        "rows_fitted": int(keep.sum()),
        "mse_before": before,
        "mse_after": after,
    }
    return log, (obs, act)


def demo_batch(
    rows: tuple[np.ndarray, np.ndarray], norm: RunningNormalizer | None, weight: float
) -> DemoBatch:
    """The demonstration rows for an epoch's update (``PPOLagrangian.update``'s
    ``demos``): observations scaled by the normaliser as it is now, the actions, and
    their ``weight`` (``demos.weight``)."""
    obs = norm(rows[0]) if norm is not None else rows[0]
    return torch.as_tensor(obs), torch.as_tensor(rows[1]), weight
