"""Domain randomisation: each training reset's object, obstacle and grip, drawn from
the env's seeded generator within the ranges of :class:`~safegrasp.envs.config.Randomize`.

Sizes are drawn to the millimetre, so the physics client's cache of collision shapes
stays bounded however long a run is.
"""

from __future__ import annotations

import numpy as np

from safegrasp.envs.config import Randomize
from safegrasp.sim.objects import ObjectSpec

HANDLE = (0.02, 0.01, 0.6)
"""A drawn cup's handle: out (m), thickness (m), and its height as a fraction of the cup's."""


def _mm(rng: np.random.Generator, bounds: tuple[float, float]) -> float:
    return round(float(rng.uniform(*bounds)), 3)


def draw_object(rz: Randomize, rng: np.random.Generator) -> ObjectSpec:
    """One training object: its family, size, mass and friction."""
    shape = rz.shapes[int(rng.integers(len(rz.shapes)))]
    width, height = _mm(rng, rz.width), _mm(rng, rz.height)
    mass, friction = float(rng.uniform(*rz.mass)), float(rng.uniform(*rz.friction))
    color = (0.5, 0.6, 0.7, 1.0)
    if shape == "box":
        length = max(width, _mm(rng, rz.length))
        return ObjectSpec("random_box", "box", (length, width, height), mass, friction, color)
    if shape == "cylinder":
        return ObjectSpec(
            "random_cylinder", "cylinder", (width, width, height), mass, friction, color
        )
    out, thick, frac = HANDLE
    handle = (out, thick, round(frac * height, 3))
    return ObjectSpec(
        "random_cup",
        "cup",
        (width, width, height),
        mass,
        friction,
        color,
        handle_size=handle,
        handle_mass=0.1 * mass,
    )


def draw_obstacle(
    rz: Randomize, rng: np.random.Generator, xy: np.ndarray, size: tuple[float, float, float]
) -> tuple[np.ndarray, tuple[float, float, float]]:
    """The obstacle's centre (x, y) shifted by up to ``obstacle_shift`` and its extents
    scaled by a factor in ``obstacle_scale``."""
    shift = rng.uniform(-rz.obstacle_shift, rz.obstacle_shift, 2)
    scale = float(rng.uniform(*rz.obstacle_scale))
    return np.asarray(xy) + shift, tuple(round(v * scale, 3) for v in size)


def draw_force(rz: Randomize, rng: np.random.Generator) -> float:
    """The gripper's force limit (N)."""
    return float(rng.uniform(*rz.max_force))
