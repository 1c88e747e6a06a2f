"""What a task is to the environment, and the registry of tasks.

A task builds its part of the scene, gives the object's goal, the two distances the
reward is paid on and its success test, and names the coordinator's phases it goes
through. The env (:class:`safegrasp.envs.core.SafeGraspEnv`) asks its task and never
branches on a task's name. A new task is a subclass in a module of this package and
one :func:`register` call; ``gym.make(task.env_id)`` then builds it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import gymnasium as gym
import numpy as np

from safegrasp.envs.layout import LIFT_LAYOUT, Layout
from safegrasp.envs.phases import PHASES
from safegrasp.envs.rewards import PREGRASP_HEIGHT, approach_distance

if TYPE_CHECKING:
    from safegrasp.envs.core import SafeGraspEnv

MAX_EPISODE_STEPS = 500
"""The paper's episode cap (§5.2): every id's default ``max_episode_steps``."""


class Task:
    """One task; the defaults are Lift's, which approaches, grasps and lifts."""

    name = ""
    """The name ``EnvConfig.task`` takes."""
    env_id = ""
    """Its Gymnasium id."""
    phases: tuple[str, ...] = PHASES[:3]
    """The coordinator's phases it goes through, in order (one network each in a
    hierarchical policy): approach and grasp, then what the held object does."""
    layout: Layout = LIFT_LAYOUT
    """Its scene, unless ``EnvConfig.layout`` gives another."""
    start_kinds: tuple[str, ...] = ()
    """Training starts beyond near and holding that it allows (Place: route, air)."""
    straight_lift = True
    """Whether the hand moves only up or down while both fingers touch the object: the
    goal is straight above, so a sideways step can only swing the held object out of the
    fingers (Place, which carries it sideways, turns it off)."""

    def build(self, env: SafeGraspEnv) -> None:
        """Its part of the scene, beyond the table, the object and the hazard."""

    def goal(self, env: SafeGraspEnv) -> np.ndarray:
        """Where the object's centre should end up (m, world), at reset."""
        pos = env.world.pose("object")[0]
        return np.array([pos[0], pos[1], env.config.lift_height + env.spec_obj.centre_height])

    def approach(self, env: SafeGraspEnv, ee: np.ndarray) -> float:
        """The end effector's remaining way to the grasp point, from above (m)."""
        low = env.config.reward.low_approach
        return approach_distance(ee, env.grasp_target(), PREGRASP_HEIGHT, low)

    def distances(self, env: SafeGraspEnv, ee: np.ndarray) -> tuple[float, float]:
        """The remaining way (m) in two parts: the end effector's to the grasp point and
        the object's to its goal."""
        return self.approach(env, ee), max(0.0, float(env.goal[2] - env.geom.center[2]))

    def success(self, env: SafeGraspEnv, ee: np.ndarray, grasped: bool) -> bool:
        """Whether the task is done now."""
        return bool(grasped and env.lowest_point() >= env.config.lift_height)

    def over_goal(self, env: SafeGraspEnv) -> bool:
        """Whether the held object is where letting go finishes the task."""
        return False

    def held_phase(self, over_goal: bool) -> str:
        """The phase once the grip is validated (``over_goal``: :meth:`over_goal`)."""
        return "lift"


TASKS: dict[str, Task] = {}
"""The registered tasks by name."""


def register(task: Task) -> Task:
    """Add ``task`` to :data:`TASKS` and its id to Gymnasium's registry."""
    if not task.name or not task.env_id:
        raise ValueError(f"a task needs a name and an env_id (got {task.name!r}, {task.env_id!r})")
    bad = [p for p in task.phases if p not in PHASES]
    if bad or tuple(task.phases[:2]) != PHASES[:2]:
        raise ValueError(
            f"task {task.name!r}: phases {task.phases} must start with approach, grasp and "
            f"come from {list(PHASES)}"
        )
    TASKS[task.name] = task
    if task.env_id not in gym.registry:
        gym.register(
            task.env_id,
            entry_point="safegrasp.envs.core:SafeGraspEnv",
            kwargs={"task": task.name},
            max_episode_steps=MAX_EPISODE_STEPS,
        )
    return task


def get_task(name: str) -> Task:
    """The registered task ``name``; a clear error lists the names."""
    try:
        return TASKS[name]
    except KeyError:
        raise ValueError(f"unknown task {name!r}; choose one of {list(TASKS)}") from None
