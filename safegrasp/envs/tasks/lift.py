"""Lift, the paper's main task: approach, grasp, and lift the object 8 cm."""

from __future__ import annotations

from safegrasp.envs.tasks.base import Task, register


class Lift(Task):
    """Done when the grip is validated and the object's lowest point is
    ``EnvConfig.lift_height`` above the table (:class:`Task`'s defaults)."""

    name, env_id = "lift", "safegrasp/PandaLift-v0"


LIFT = register(Lift())
