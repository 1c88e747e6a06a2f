"""The tasks, one module each, registered on import (:mod:`safegrasp.envs.tasks.base`)."""

from safegrasp.envs.tasks.base import MAX_EPISODE_STEPS, TASKS, Task, get_task, register
from safegrasp.envs.tasks.lift import Lift
from safegrasp.envs.tasks.place import Place
from safegrasp.envs.tasks.reach import Reach

__all__ = ["MAX_EPISODE_STEPS", "TASKS", "Lift", "Place", "Reach", "Task", "get_task", "register"]
