"""Gymnasium environments of safe manipulation, registered on import of ``safegrasp``.

``gymnasium.make("safegrasp/PandaLift-v0", object="teacup", obs_mode="full")``
"""

from __future__ import annotations

from safegrasp.envs.config import EnvConfig
from safegrasp.envs.layout import Layout
from safegrasp.envs.rewards import RewardConfig
from safegrasp.envs.tasks import MAX_EPISODE_STEPS, TASKS

ENV_IDS: tuple[str, ...] = tuple(task.env_id for task in TASKS.values())
"""The ids of the shipped tasks (each task module registers its own)."""


def task_of(env_id: str) -> str:
    """The task name of a registered id; a clear error lists the valid ids."""
    for task in TASKS.values():
        if task.env_id == env_id:
            return task.name
    ids = [task.env_id for task in TASKS.values()]
    raise ValueError(f"unknown environment {env_id!r}; choose one of {ids}")


__all__ = ["ENV_IDS", "MAX_EPISODE_STEPS", "EnvConfig", "Layout", "RewardConfig", "task_of"]
