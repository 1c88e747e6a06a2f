"""Process 1, geometry extraction: what the object is, from PyBullet's shape data.

The body is the largest collision shape (the part to grasp); any other shape beside
it (a cup's handle) is an appendage whose direction we record so the gripper can
keep clear of it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from safegrasp.sim.world import World


@dataclass(frozen=True)
class ObjectGeometry:
    """The graspable body of an object, in the world frame."""

    kind: str
    """Shape of the body: "box", "cylinder", "sphere" or "mesh"."""
    extents: np.ndarray
    """Full extents (x, y, z) of the body in its own frame, m."""
    center: np.ndarray
    """Centre of the body, world frame, m."""
    yaw: float
    """Angle of the body's x axis about world z, rad, in [-pi, pi)."""
    appendage_yaw: float | None
    """World angle (rad) from the body centre toward an appendage (handle), if any."""
    mass: float
    """Total mass, kg."""
    friction: float
    """Lateral friction coefficient of the body."""
    top: float | None = None
    """Top of the whole object above the table, m, where a part stands on the body (a
    bottle's neck); None: the body's own top."""

    @property
    def height(self) -> float:
        """Top of the body above the table, m."""
        return float(self.center[2] + self.extents[2] / 2)

    @property
    def overall_top(self) -> float:
        """Top of the whole object, m: what the palm must clear."""
        return self.height if self.top is None else max(self.height, self.top)

    def width_along(self, angle: float) -> float:
        """Horizontal width of the body measured along world angle ``angle`` (rad), m."""
        if self.kind in ("cylinder", "sphere"):
            return float(self.extents[0])
        rel = angle - self.yaw
        return float(abs(np.cos(rel)) * self.extents[0] + abs(np.sin(rel)) * self.extents[1])


def extract_geometry(world: World, name: str = "object") -> ObjectGeometry:
    """Read the shape, size, pose, mass and friction of body ``name``."""
    parts = world.shapes(name)
    if not parts:
        raise ValueError(f"body {name!r} has no collision shape to grasp")
    body = max(parts, key=lambda s: float(np.prod(s.extents)))
    # A part beside the body is an appendage to keep clear of (a handle); one on top of
    # it (a bottle's neck, a cap) is not in the fingers' way.
    others = [
        s for s in parts if s is not body and np.hypot(*(s.position - body.position)[:2]) > 0.005
    ]
    appendage_yaw = None
    if others:
        d = others[0].position - body.position
        appendage_yaw = float(np.arctan2(d[1], d[0]))
    yaw = float((body.yaw + np.pi) % (2 * np.pi) - np.pi)
    return ObjectGeometry(
        kind=body.kind,
        extents=body.extents,
        center=body.position,
        yaw=yaw,
        appendage_yaw=appendage_yaw,
        mass=world.mass(name),
        friction=world.friction(name),
        top=max(float(p.position[2] + p.extents[2] / 2) for p in parts),
    )
