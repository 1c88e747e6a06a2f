"""One environment of a training run, from the run's config: what evaluation, videos,
reports, sweeps, demonstrations and the runner all build their envs with."""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import gymnasium as gym

from safegrasp.envs.starts import StartCurriculum

if TYPE_CHECKING:
    from safegrasp.config import TrainConfig


def make_env(
    cfg: TrainConfig, render_mode: str | None = None, training: bool = False, **overrides
) -> gym.Env:
    """One environment of the run ``cfg``: its ``env`` if ``training`` (with the
    randomisation, its resets drawn from the run's curriculum), else
    :meth:`~safegrasp.config.TrainConfig.eval_env` (every reset at the layout's start);
    ``overrides`` change fields of it (e.g. ``object``)."""
    if cfg.gym_id:
        return gym.make(cfg.gym_id, max_episode_steps=cfg.max_ep_len)
    config = cfg.env if training else cfg.eval_env()
    if overrides:
        config = replace(config, **overrides)
    env = gym.make(
        cfg.env_id, max_episode_steps=cfg.max_ep_len, render_mode=render_mode, config=config
    )
    if training and cfg.curriculum.active:
        env = StartCurriculum(env, cfg.curriculum)
    return env
