"""Place: lift the object, carry it over the obstacle and set it down in the cabinet."""

from __future__ import annotations

import numpy as np

from safegrasp.envs.layout import PLACE_LAYOUT
from safegrasp.envs.phases import PHASES
from safegrasp.envs.rewards import approach_distance
from safegrasp.envs.tasks.base import Task, register
from safegrasp.sim.scene import build_cabinet

REST_SPEED = 0.05
"""A placed object is at rest below this speed, m/s."""
SHELF_MARGIN = 0.01
"""How far (m) the held object's footprint must be inside the shelf's walls for the
phase to be "release"."""


def in_release_zone(layout, xy: np.ndarray, size: float) -> bool:
    """Whether an object centred at ``xy`` (m), ``size`` m across horizontally at
    most, is where Place's release begins: anywhere over the shelf of ``layout`` where
    letting go places it."""
    centre = np.asarray(xy, dtype=float) - np.array(layout.cabinet_center)
    half = np.array(layout.cabinet_inner) / 2 - SHELF_MARGIN - size / 2
    return bool(np.all(np.abs(centre) <= np.maximum(half, 0.0)))


class Place(Task):
    """Done when the object rests on the cabinet's shelf, inside its walls, released."""

    name, env_id = "place", "safegrasp/PandaPlace-v0"
    phases = PHASES
    layout = PLACE_LAYOUT
    start_kinds = ("route", "air")
    straight_lift = False

    def build(self, env):
        lay = env.config.scene
        center = np.array(lay.cabinet_center)
        build_cabinet(env.world, center, lay.cabinet_inner, lay.shelf_height, lay.cabinet_wall)

    def goal(self, env):
        lay = env.config.scene
        return np.array([*lay.cabinet_center, lay.shelf_height + env.spec_obj.centre_height])

    def distances(self, env, ee):
        rc = env.config.reward
        way = approach_distance(env.geom.center, env.goal, rc.place_height, rc.low_place)
        return self.approach(env, ee), way

    def success(self, env, ee, grasped):
        lay, h = env.config.scene, env.spec_obj.centre_height
        center = env.world.pose("object")[0]
        inside = np.all(
            np.abs(center[:2] - np.array(lay.cabinet_center)) <= np.array(lay.cabinet_inner) / 2
        )
        on_shelf = abs(center[2] - h - lay.shelf_height) <= 0.01
        released = not np.any(env.forces > 0.0)
        resting = np.linalg.norm(env.world.velocity("object")[0]) < REST_SPEED
        return bool(inside and on_shelf and released and resting)

    def over_goal(self, env):
        size = max(env.geom.extents[:2])
        return in_release_zone(env.config.scene, env.geom.center[:2], size)

    def held_phase(self, over_goal):
        return "release" if over_goal else "carry"


PLACE = register(Place())
