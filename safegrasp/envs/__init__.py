"""Gymnasium environments of safe manipulation, registered on import of ``safegrasp``.

``gymnasium.make("safegrasp/PandaLift-v0", object="teacup", obs_mode="full")``
"""

from __future__ import annotations

import gymnasium as gym

from safegrasp.envs.config import TASKS, EnvConfig, Layout, RewardConfig

MAX_EPISODE_STEPS = 500
"""The paper's episode cap (§5.2)."""

ENV_IDS: tuple[str, ...] = (
    "safegrasp/PandaReach-v0",
    "safegrasp/PandaLift-v0",
    "safegrasp/PandaPlace-v0",
)
_TASK_OF = dict(zip(ENV_IDS, TASKS, strict=True))


def register_envs() -> None:
    """Register every id in ``ENV_IDS`` with a string entry point (lazy import)."""
    for env_id, task in _TASK_OF.items():
        if env_id not in gym.registry:
            gym.register(
                env_id,
                entry_point="safegrasp.envs.core:SafeGraspEnv",
                kwargs={"task": task},
                max_episode_steps=MAX_EPISODE_STEPS,
            )


def task_of(env_id: str) -> str:
    """The task name of a registered id; a clear error lists the valid ids."""
    try:
        return _TASK_OF[env_id]
    except KeyError:
        raise ValueError(f"unknown environment {env_id!r}; choose one of {list(ENV_IDS)}") from None


register_envs()

__all__ = [
    "ENV_IDS",
    "MAX_EPISODE_STEPS",
    "EnvConfig",
    "Layout",
    "RewardConfig",
    "register_envs",
    "task_of",
]
