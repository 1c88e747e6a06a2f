"""The simulation layer: the only package that imports PyBullet."""

from safegrasp.sim.objects import (
    HELD_OUT,
    OBJECT_NAMES,
    UNSEEN_OBJECTS,
    ObjectSpec,
    catalogue,
    get_spec,
    object_toml,
    read_object,
)
from safegrasp.sim.panda import MAX_OPENING, Panda, PandaConfig
from safegrasp.sim.world import PhysicsConfig, World

__all__ = [
    "HELD_OUT",
    "MAX_OPENING",
    "OBJECT_NAMES",
    "UNSEEN_OBJECTS",
    "ObjectSpec",
    "Panda",
    "PandaConfig",
    "PhysicsConfig",
    "World",
    "catalogue",
    "get_spec",
    "object_toml",
    "read_object",
]
