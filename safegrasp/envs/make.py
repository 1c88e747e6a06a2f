"""One environment of a training run, from the run's config: what evaluation, videos,
reports, sweeps, demonstrations and the runner all build their envs with."""

from __future__ import annotations

from typing import TYPE_CHECKING

import gymnasium as gym

if TYPE_CHECKING:
    from safegrasp.config import TrainConfig


def make_env(
    cfg: TrainConfig, render_mode: str | None = None, training: bool = False, **overrides
) -> gym.Env:
    """One environment of the run ``cfg`` (``overrides`` change safegrasp options, e.g.
    object); ``training`` adds the training-only start curricula and randomisation
    (``cfg.training_options()``)."""
    kwargs: dict = {"max_episode_steps": cfg.max_ep_len}
    if cfg.env.startswith("safegrasp/"):
        kwargs.update(
            **cfg.env_options(),
            reward=cfg.reward,
            **(cfg.training_options() if training else {}),
        )
        kwargs.update(overrides)
        if render_mode:
            kwargs["render_mode"] = render_mode
    return gym.make(cfg.env, **kwargs)
