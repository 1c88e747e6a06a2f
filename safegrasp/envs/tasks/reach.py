"""Reach: bring the open hand to the grasp point."""

from __future__ import annotations

import numpy as np

from safegrasp.envs.phases import PHASES
from safegrasp.envs.tasks.base import Task, register


class Reach(Task):
    """Done when the end effector is within ``EnvConfig.reach_tolerance`` of the grasp
    point; the object stays where it is (its distance is 0)."""

    name, env_id = "reach", "safegrasp/PandaReach-v0"
    phases = PHASES[:2]

    def distances(self, env, ee):
        return self.approach(env, ee), 0.0

    def success(self, env, ee, grasped):
        return bool(np.linalg.norm(ee - env.grasp_target()) <= env.config.reach_tolerance)


REACH = register(Reach())
