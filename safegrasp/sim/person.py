"""A person's forearm and hand: a kinematic body that the env moves along a path.

The body has zero mass, so the solver treats it as static: the robot can touch it but
never push it. The env sets its pose before every physics substep
(:meth:`~safegrasp.sim.world.World.set_pose`). Its frame sits at the centre of the
hand; the forearm trails behind the hand along the body's +x axis (toward the person).
"""

from __future__ import annotations

import numpy as np

from safegrasp.sim.world import World

HAND_SIZE = (0.09, 0.08, 0.03)
"""Hand extents (m): along the forearm, across the palm, thickness."""
FOREARM_LENGTH = 0.26
"""m, from the wrist toward the elbow."""
FOREARM_RADIUS = 0.035
"""m"""
SKIN = (0.87, 0.68, 0.55, 1.0)


def build_person(world: World, position: np.ndarray, yaw: float) -> int:
    """The arm with its hand's centre at ``position`` (m, world) and its forearm
    pointing along ``yaw`` (rad about world z, the direction it came from)."""
    c = world.client
    hand = [s / 2 for s in HAND_SIZE]
    arm_x = HAND_SIZE[0] / 2 + FOREARM_LENGTH / 2
    along_x = c.getQuaternionFromEuler((0.0, np.pi / 2, 0.0))  # a cylinder's axis is z
    kinds = [c.GEOM_BOX, c.GEOM_CYLINDER]
    frames = {
        "halfExtents": [hand, [0.0, 0.0, 0.0]],
        "radii": [0.0, FOREARM_RADIUS],
        "lengths": [0.0, FOREARM_LENGTH],
    }
    poses = [[0.0, 0.0, 0.0], [arm_x, 0.0, 0.0]]
    turns = [[0.0, 0.0, 0.0, 1.0], list(along_x)]
    col = world.shape(
        "createCollisionShapeArray",
        kinds,
        **frames,
        collisionFramePositions=poses,
        collisionFrameOrientations=turns,
    )
    vis = world.shape(
        "createVisualShapeArray",
        kinds,
        **frames,
        visualFramePositions=poses,
        visualFrameOrientations=turns,
        rgbaColors=[SKIN, SKIN],
    )
    orn = c.getQuaternionFromEuler((0.0, 0.0, yaw))
    body = c.createMultiBody(0.0, col, vis, [float(v) for v in position], orn)
    return world.add("person", body)
