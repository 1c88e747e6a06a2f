"""The object catalogue: the training cube and four unseen household objects.

Every object is built in code from PyBullet primitives (no mesh is loaded or
downloaded), with real sizes and masses. Primitive compounds keep
save/restore deterministic, unlike V-HACD meshes.

Sizes are full extents in metres along the object's own (x, y, z) axes; the
object's frame sits at the centre of its body, z up when it stands on the
table.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from safegrasp.sim.world import World

FINGER_GAP_OPEN = 0.071
"""Gap between the open fingers' collision hulls, m, measured from their AABBs.

The real Panda opens 8 cm between its pads; the convex collision hulls of
``pybullet_data``'s fingers leave 7.1 cm. Object widths are chosen against this.
"""
GRASP_MARGIN = 0.008
"""Clearance (m) the open gripper needs beyond an object's width to close on it."""


@dataclass(frozen=True)
class ObjectSpec:
    """One catalogue entry.

    ``shape`` is ``"box"`` (``size`` = full extents x, y, z) or ``"cup"``
    (``size`` = body diameter, body diameter, height; a handle of
    ``handle_size`` sticks out along the object's +x axis).
    """

    name: str
    shape: str
    size: tuple[float, float, float]
    mass: float
    """kg"""
    friction: float
    """Lateral friction coefficient (PyBullet multiplies it with the finger pads' 1.0)."""
    color: tuple[float, float, float, float]
    handle_size: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Handle extents (out from the body along x, thickness along y, height), m."""
    handle_mass: float = 0.0
    """kg, part of ``mass``."""

    @property
    def height(self) -> float:
        """Height of the object standing on the table, m."""
        return self.size[2]

    @property
    def graspable_width(self) -> float:
        """Narrowest horizontal width across the body that the fingers can close on, m."""
        return min(self.size[0], self.size[1])

    def fits_gripper(self) -> bool:
        """True if the open Panda gripper (7.1 cm between its hulls) fits around the object's narrowest side."""
        return self.graspable_width + GRASP_MARGIN <= FINGER_GAP_OPEN


CATALOGUE: dict[str, ObjectSpec] = {
    spec.name: spec
    for spec in (
        # The training object (paper §5.5).
        ObjectSpec("cube", "box", (0.04, 0.04, 0.04), 0.10, 0.8, (0.85, 0.2, 0.2, 1.0)),
        # A Lipton-style tea box, 12.5 x 5.8 x 7 cm, mostly air: 60 g. A real one is
        # 6.5 cm wide; that leaves 3 mm a side in the simulated
        # gripper (FINGER_GAP_OPEN), too little for a 5 mm approach error.
        ObjectSpec("tea_box", "box", (0.125, 0.058, 0.07), 0.06, 0.6, (0.95, 0.8, 0.1, 1.0)),
        # A teacup: 6 cm body (solid: a thin-walled cup tips when dragged; 6 not
        # 7 cm across for the same reason as the tea box), 6 cm high, with a
        # handle; 0.2 kg.
        ObjectSpec(
            "teacup",
            "cup",
            (0.06, 0.06, 0.06),
            0.20,
            0.6,
            (0.95, 0.95, 0.92, 1.0),
            handle_size=(0.025, 0.01, 0.035),
            handle_mass=0.02,
        ),
        # A bar of soap, 9 x 5.5 x 3 cm, 0.12 kg, slippery.
        ObjectSpec("soap", "box", (0.09, 0.055, 0.03), 0.12, 0.5, (0.6, 0.85, 0.95, 1.0)),
        # A TV remote, 18 x 4.5 x 2 cm, 0.12 kg.
        ObjectSpec("remote", "box", (0.18, 0.045, 0.02), 0.12, 0.7, (0.15, 0.15, 0.15, 1.0)),
    )
}
OBJECT_NAMES: tuple[str, ...] = tuple(CATALOGUE)
UNSEEN_OBJECTS: tuple[str, ...] = ("tea_box", "teacup", "soap", "remote")


def get_spec(name: str) -> ObjectSpec:
    """The catalogue entry called ``name``; a clear error lists the valid names."""
    try:
        return CATALOGUE[name]
    except KeyError:
        raise ValueError(f"unknown object {name!r}; choose one of {list(OBJECT_NAMES)}") from None


def build_object(
    world: World,
    spec: ObjectSpec,
    position: np.ndarray,
    yaw: float,
    name: str = "object",
    base: float = 0.0,
) -> int:
    """Create ``spec`` in ``world`` standing at ``position`` (x, y; z ignored).

    The body rests with its base on ``z = base`` (0: the table's top), turned ``yaw``
    rad about z.
    """
    c = world.client
    pos = (float(position[0]), float(position[1]), base + spec.height / 2 + 1e-4)
    orn = c.getQuaternionFromEuler((0.0, 0.0, float(yaw)))
    if spec.shape == "box":
        half = [s / 2 for s in spec.size]
        col = world.shape("createCollisionShape", c.GEOM_BOX, halfExtents=half)
        vis = world.shape("createVisualShape", c.GEOM_BOX, halfExtents=half, rgbaColor=spec.color)
        body = c.createMultiBody(spec.mass, col, vis, pos, orn)
    elif spec.shape == "cup":
        radius, height = spec.size[0] / 2, spec.size[2]
        col = world.shape("createCollisionShape", c.GEOM_CYLINDER, radius=radius, height=height)
        vis = world.shape(
            "createVisualShape", c.GEOM_CYLINDER, radius=radius, length=height, rgbaColor=spec.color
        )
        hx, hy, hz = spec.handle_size
        h_half = [hx / 2, hy / 2, hz / 2]
        h_col = world.shape("createCollisionShape", c.GEOM_BOX, halfExtents=h_half)
        h_vis = world.shape(
            "createVisualShape", c.GEOM_BOX, halfExtents=h_half, rgbaColor=spec.color
        )
        body = c.createMultiBody(
            spec.mass - spec.handle_mass,
            col,
            vis,
            pos,
            orn,
            linkMasses=[spec.handle_mass],
            linkCollisionShapeIndices=[h_col],
            linkVisualShapeIndices=[h_vis],
            linkPositions=[(radius + hx / 2 - 0.002, 0.0, 0.0)],
            linkOrientations=[(0, 0, 0, 1)],
            linkInertialFramePositions=[(0, 0, 0)],
            linkInertialFrameOrientations=[(0, 0, 0, 1)],
            linkParentIndices=[0],
            linkJointTypes=[c.JOINT_FIXED],
            linkJointAxis=[(0, 0, 1)],
        )
    else:  # pragma: no cover - the catalogue only holds the two shapes
        raise ValueError(f"unknown shape {spec.shape!r}; allowed: 'box', 'cup'")
    for link in range(-1, c.getNumJoints(body)):
        c.changeDynamics(
            body,
            link,
            lateralFriction=spec.friction,
            spinningFriction=0.001,
            rollingFriction=0.0001,
        )
    return world.add(name, body)
