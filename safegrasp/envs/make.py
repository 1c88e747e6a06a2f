"""One environment of a training run, from the run's config: what evaluation, videos,
reports, sweeps, demonstrations and the runner all build their envs with."""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import gymnasium as gym

if TYPE_CHECKING:
    from safegrasp.config import TrainConfig


def make_env(
    cfg: TrainConfig, render_mode: str | None = None, training: bool = False, **overrides
) -> gym.Env:
    """One environment of the run ``cfg``: its ``env`` if ``training`` (the start curricula
    and the randomisation with it), else :meth:`~safegrasp.config.TrainConfig.eval_env`;
    ``overrides`` change fields of it (e.g. ``object``)."""
    if cfg.gym_id:
        return gym.make(cfg.gym_id, max_episode_steps=cfg.max_ep_len)
    env = cfg.env if training else cfg.eval_env()
    if overrides:
        env = replace(env, **overrides)
    return gym.make(
        cfg.env_id, max_episode_steps=cfg.max_ep_len, render_mode=render_mode, config=env
    )
