"""An object's body in the simulation: an :class:`~safegrasp.sim.objects.ObjectSpec` built
as a PyBullet multibody of primitives (its body the base, every other part a fixed
link), or its URDF loaded as given."""

from __future__ import annotations

import numpy as np

from safegrasp.sim.objects import ObjectSpec, Part
from safegrasp.sim.world import World


def _primitive(world: World, shape: str, size, color) -> tuple[int, int]:
    """A collision and a visual shape of a primitive of full extents ``size``."""
    c = world.client
    if shape == "box":
        half = [v / 2 for v in size]
        col = world.shape("createCollisionShape", c.GEOM_BOX, halfExtents=half)
        vis = world.shape("createVisualShape", c.GEOM_BOX, halfExtents=half, rgbaColor=color)
    elif shape == "cylinder":
        radius, height = size[0] / 2, size[2]
        col = world.shape("createCollisionShape", c.GEOM_CYLINDER, radius=radius, height=height)
        vis = world.shape(
            "createVisualShape", c.GEOM_CYLINDER, radius=radius, length=height, rgbaColor=color
        )
    else:  # sphere
        col = world.shape("createCollisionShape", c.GEOM_SPHERE, radius=size[0] / 2)
        vis = world.shape("createVisualShape", c.GEOM_SPHERE, radius=size[0] / 2, rgbaColor=color)
    return col, vis


def _links(spec: ObjectSpec, world: World) -> tuple[tuple, list[dict]]:
    """The base's (shape, size, offset from the object's frame, mass) and one fixed link
    per other part (positions relative to the base)."""
    if spec.shape == "cup":
        radius = spec.size[0] / 2
        hx = spec.handle_size[0]
        handle = Part("box", spec.handle_size, (radius + hx / 2 - 0.002, 0.0, 0.0))
        return ("cylinder", spec.size, (0.0, 0.0, 0.0), spec.mass - spec.handle_mass), [
            {"part": handle, "mass": spec.handle_mass}
        ]
    if spec.shape == "compound":
        base, rest = spec.parts[0], spec.parts[1:]
        total = sum(p.volume for p in spec.parts)
        masses = [spec.mass * p.volume / total for p in spec.parts]
        links = [
            {
                "part": Part(p.shape, p.size, tuple(np.subtract(p.position, base.position))),
                "mass": m,
            }
            for p, m in zip(rest, masses[1:], strict=True)
        ]
        return (base.shape, base.size, base.position, masses[0]), links
    return (spec.shape, spec.size, (0.0, 0.0, 0.0), spec.mass), []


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
    rad about z. The multibody's base is the object's body (the part to grasp); every
    other part is a link fixed to it.
    """
    c = world.client
    centre = np.array([float(position[0]), float(position[1]), base + spec.height / 2 + 1e-4])
    orn = c.getQuaternionFromEuler((0.0, 0.0, float(yaw)))
    if spec.shape == "urdf":
        body = c.loadURDF(spec.urdf, centre.tolist(), orn)
        lo = min(c.getAABB(body, link)[0][2] for link in range(-1, c.getNumJoints(body)))
        c.resetBasePositionAndOrientation(body, (centre + [0, 0, base - lo + 1e-4]).tolist(), orn)
    else:
        (shape, size, offset, mass), links = _links(spec, world)
        rot = np.array(c.getMatrixFromQuaternion(orn)).reshape(3, 3)
        pos = (centre + rot @ np.asarray(offset)).tolist()
        col, vis = _primitive(world, shape, size, spec.color)
        shapes = [
            _primitive(world, link["part"].shape, link["part"].size, spec.color) for link in links
        ]
        body = c.createMultiBody(
            mass,
            col,
            vis,
            pos,
            orn,
            linkMasses=[link["mass"] for link in links],
            linkCollisionShapeIndices=[s[0] for s in shapes],
            linkVisualShapeIndices=[s[1] for s in shapes],
            linkPositions=[link["part"].position for link in links],
            linkOrientations=[(0, 0, 0, 1)] * len(links),
            linkInertialFramePositions=[(0, 0, 0)] * len(links),
            linkInertialFrameOrientations=[(0, 0, 0, 1)] * len(links),
            linkParentIndices=[0] * len(links),
            linkJointTypes=[c.JOINT_FIXED] * len(links),
            linkJointAxis=[(0, 0, 1)] * len(links),
        )
    for link in range(-1, c.getNumJoints(body)):
        c.changeDynamics(
            body,
            link,
            lateralFriction=spec.friction,
            spinningFriction=0.001,
            rollingFriction=0.0001,
        )
    return world.add(name, body)
