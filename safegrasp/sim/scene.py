"""Static scene furniture: the table, the obstacle (the hazard) and the cabinet.

All bodies here have zero mass (static). The table top is the plane ``z = 0``.
"""

from __future__ import annotations

import numpy as np

from safegrasp.sim.world import World

TABLE_SIZE = (1.2, 1.2, 0.05)
"""Table extents, m (x, y, thickness); its centre sits at x = 0.45."""
TABLE_CENTER_X = 0.45

CABINET_WALL = 0.01
"""Wall thickness of the cabinet, m."""


def _static_box(world: World, half, pos, color, yaw: float = 0.0) -> int:
    c = world.client
    col = world.shape("createCollisionShape", c.GEOM_BOX, halfExtents=list(half))
    vis = world.shape(
        "createVisualShape", c.GEOM_BOX, halfExtents=list(half), rgbaColor=list(color)
    )
    orn = c.getQuaternionFromEuler((0.0, 0.0, yaw))
    return c.createMultiBody(0.0, col, vis, pos, orn)


def build_table(world: World) -> int:
    """The table: a static slab whose top is ``z = 0``."""
    hx, hy, hz = (s / 2 for s in TABLE_SIZE)
    body = _static_box(world, (hx, hy, hz), (TABLE_CENTER_X, 0.0, -hz), (0.55, 0.45, 0.35, 1.0))
    world.client.changeDynamics(body, -1, lateralFriction=0.6)
    return world.add("table", body)


def build_obstacle(world: World, position: np.ndarray, size: tuple[float, float, float]) -> int:
    """The hazard that stands in for a person's arm: a static box on the table.

    ``position`` gives its (x, y) centre, ``size`` its full extents (m); it
    stands on ``z = 0``.
    """
    half = [s / 2 for s in size]
    pos = (float(position[0]), float(position[1]), size[2] / 2)
    return world.add("obstacle", _static_box(world, half, pos, (0.9, 0.1, 0.1, 0.8)))


def build_cabinet(
    world: World,
    position: np.ndarray,
    inner: tuple[float, float],
    shelf_height: float,
    wall_height: float,
) -> int:
    """An open-topped cabinet: a raised shelf with a low wall round it.

    ``position`` is the (x, y) centre of the shelf, ``inner`` its (x, y) inner
    extents (m), ``shelf_height`` the height of the shelf's top surface above
    the table and ``wall_height`` how far the walls rise above the shelf. Built
    as one static multibody of five boxes, so one name finds it.
    """
    c = world.client
    ix, iy = inner[0] / 2, inner[1] / 2
    t = CABINET_WALL
    wz = shelf_height + wall_height
    parts = [  # (half extents, centre offset from (x, y, 0))
        ((ix + t, iy + t, shelf_height / 2), (0.0, 0.0, shelf_height / 2)),
        ((t / 2, iy + t, wz / 2), (ix + t / 2, 0.0, wz / 2)),
        ((t / 2, iy + t, wz / 2), (-ix - t / 2, 0.0, wz / 2)),
        ((ix, t / 2, wz / 2), (0.0, iy + t / 2, wz / 2)),
        ((ix, t / 2, wz / 2), (0.0, -iy - t / 2, wz / 2)),
    ]
    color = (0.45, 0.3, 0.2, 1.0)
    col = world.shape(
        "createCollisionShapeArray",
        [c.GEOM_BOX] * len(parts),
        halfExtents=[h for h, _ in parts],
        collisionFramePositions=[o for _, o in parts],
    )
    vis = world.shape(
        "createVisualShapeArray",
        [c.GEOM_BOX] * len(parts),
        halfExtents=[h for h, _ in parts],
        visualFramePositions=[o for _, o in parts],
        rgbaColors=[color] * len(parts),
    )
    body = c.createMultiBody(0.0, col, vis, (float(position[0]), float(position[1]), 0.0))
    return world.add("cabinet", body)
