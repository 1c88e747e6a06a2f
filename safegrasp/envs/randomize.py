"""Domain randomisation: each training reset's object, obstacle and grip, drawn from
the env's seeded generator within the ranges of :class:`Randomize`.

Sizes are drawn to the millimetre, so the physics client's cache of collision shapes
stays bounded however long a run is.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from safegrasp.sim.objects import ObjectSpec
from safegrasp.sim.world import GRAVITY

RANDOM_SHAPES = ("box", "cylinder", "cup")
"""The families a randomised training object is drawn from."""


@dataclass(frozen=True)
class Randomize:
    """Domain randomisation of training episodes, drawn from the env's seeded generator
    at every reset (ranges are uniform ``(low, high)``). Off while ``shapes`` is empty;
    evaluation never randomises (``TrainConfig.eval_env`` turns it off).

    The object is drawn from a family of ``shapes`` with sizes within what the gripper
    closes on; its mass and friction too; the obstacle shifts and scales; the gripper's
    force limit varies. The object's start pose is the layout's (``Layout.object_range``,
    ``object_yaw_range``), drawn at every reset already."""

    shapes: tuple[str, ...] = ()
    """Families to draw the object from (``box``, ``cylinder``, ``cup``); empty: off."""
    width: tuple[float, float] = (0.025, 0.06)
    """m: the body's narrow side (a box's y, a cylinder's or cup's diameter)."""
    length: tuple[float, float] = (0.025, 0.16)
    """m: a box's long side (at least its width). Boxes up to 20 cm, past the 18 cm
    remote, learned worse on fresh seeds (docs/results.md, "Measured and retired")."""
    height: tuple[float, float] = (0.02, 0.10)
    """m: the object's height. Up to 16 cm, Lift lifted the held-out 15 cm bottle far
    more often, but the paper objects less often and at a higher cost, on fresh seeds
    with and without straight lift (docs/results.md, "Measured and retired")."""
    tall_share: float = 0.0
    """Share of drawn objects whose height comes from ``tall_height`` instead."""
    tall_height: tuple[float, float] = (0.10, 0.16)
    """m: the height range of the tall share."""
    mass: tuple[float, float] = (0.03, 0.3)
    """kg"""
    friction: tuple[float, float] = (0.4, 1.0)
    """lateral friction coefficient"""
    obstacle_shift: float = 0.02
    """m: a further uniform shift of the obstacle in x and y, beyond the layout's."""
    obstacle_scale: tuple[float, float] = (0.8, 1.2)
    """factor on the obstacle's extents"""
    max_force: tuple[float, float] = (40.0, 40.0)
    """N: the gripper's force limit (``GripConfig.max_force``)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "shapes", tuple(self.shapes))
        bad = [s for s in self.shapes if s not in RANDOM_SHAPES]
        if bad:
            raise ValueError(f"randomize.shapes {bad}; allowed: {list(RANDOM_SHAPES)}")
        limits = {
            "width": (0.005, 0.063),
            "length": (0.005, 0.3),
            "height": (0.005, 0.3),
            "tall_height": (0.005, 0.3),
            "mass": (0.001, 2.0),
            "friction": (0.05, 2.0),
            "obstacle_scale": (0.1, 3.0),
            "max_force": (1.0, 100.0),
        }
        for name, (lo, hi) in limits.items():
            low, high = getattr(self, name)
            if not (lo <= low <= high <= hi):
                raise ValueError(
                    f"randomize.{name}=({low!r}, {high!r}) must satisfy {lo} <= low <= high <= {hi}"
                )
        hold, weight = 2 * self.friction[0] * self.max_force[0], self.mass[1] * GRAVITY
        if self.active and weight > hold:
            raise ValueError(
                f"randomize: mass up to {self.mass[1]!r} kg weighs {weight:.1f} N; friction "
                f"{self.friction[0]!r} at max_force {self.max_force[0]!r} N holds {hold:.1f} N"
            )
        if not 0 <= self.tall_share <= 1:
            raise ValueError(f"randomize.tall_share={self.tall_share!r} must be in [0, 1]")
        if not 0 <= self.obstacle_shift <= 0.1:
            raise ValueError(
                f"randomize.obstacle_shift={self.obstacle_shift!r} must be in [0, 0.1] m"
            )

    @property
    def active(self) -> bool:
        return bool(self.shapes)


HANDLE = (0.02, 0.01, 0.6)
"""A drawn cup's handle: out (m), thickness (m), and its height as a fraction of the cup's."""


def _mm(rng: np.random.Generator, bounds: tuple[float, float]) -> float:
    return round(float(rng.uniform(*bounds)), 3)


def draw_object(rz: Randomize, rng: np.random.Generator) -> ObjectSpec:
    """One training object: its family, size, mass and friction."""
    shape = rz.shapes[int(rng.integers(len(rz.shapes)))]
    width = _mm(rng, rz.width)
    tall = rz.tall_share > 0 and rng.uniform() < rz.tall_share
    height = _mm(rng, rz.tall_height if tall else rz.height)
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
