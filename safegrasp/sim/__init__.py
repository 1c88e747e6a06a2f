"""The simulation layer: the only package that imports PyBullet."""

from safegrasp.sim.objects import CATALOGUE, OBJECT_NAMES, UNSEEN_OBJECTS, ObjectSpec, get_spec
from safegrasp.sim.panda import MAX_OPENING, Panda, PandaConfig
from safegrasp.sim.world import PhysicsConfig, World

__all__ = [
    "CATALOGUE",
    "MAX_OPENING",
    "OBJECT_NAMES",
    "UNSEEN_OBJECTS",
    "ObjectSpec",
    "Panda",
    "PandaConfig",
    "PhysicsConfig",
    "World",
    "get_spec",
]
