"""The physics world: one PyBullet client per environment.

Every environment owns a :class:`World`; two worlds never share a client, so
environments stepped alternately in one process do not disturb each other.

Frames and units: the world frame has z up, metres, kilograms, seconds and
newtons. The table top is the plane ``z = 0``; the Panda's base stands at the
origin.
"""

from __future__ import annotations

import contextlib
import os
import sys
from dataclasses import dataclass

import numpy as np
import pybullet as p
import pybullet_data
from pybullet_utils import bullet_client


@dataclass(frozen=True)
class ShapePart:
    """One collision shape of a body in the world frame."""

    link: int
    """PyBullet link index, -1 for the base."""
    kind: str
    """"box", "cylinder", "sphere" or "mesh"."""
    extents: np.ndarray
    """Full extents (x, y, z) in the shape's own frame, m."""
    position: np.ndarray
    """Centre of the shape, world frame, m."""
    yaw: float
    """Rotation of the shape's x axis about world z, rad."""


GRAVITY = 9.81
"""Gravitational acceleration, m/s^2."""


@dataclass(frozen=True)
class PhysicsConfig:
    """Physics settings of one world.

    The control period is ``timestep * substeps``: with the defaults,
    1/240 s x 10 = 41.7 ms, the ~40 ms of panda-gym and the paper's IK control.
    """

    timestep: float = 1.0 / 240.0
    """Seconds per physics step (PyBullet's default, where its solver is tuned)."""
    substeps: int = 10
    """Physics steps per environment step."""
    solver_iterations: int = 10
    """Constraint-solver iterations; 10 hold every catalogue object in a 20 N grasp."""

    def __post_init__(self) -> None:
        if not (0.0 < self.timestep <= 0.01):
            raise ValueError(f"timestep={self.timestep!r} must be in (0, 0.01] seconds")
        if not (1 <= self.substeps <= 100):
            raise ValueError(f"substeps={self.substeps!r} must be an integer in [1, 100]")
        if not (1 <= self.solver_iterations <= 500):
            raise ValueError(f"solver_iterations={self.solver_iterations!r} must be in [1, 500]")

    @property
    def control_period(self) -> float:
        """Seconds of simulated time per environment step."""
        return self.timestep * self.substeps


def _freeze(value):
    """A hashable copy of nested lists, tuples and numbers."""
    if isinstance(value, (list, tuple)):
        return tuple(_freeze(v) for v in value)
    return float(value) if isinstance(value, (int, float, np.floating)) else value


@contextlib.contextmanager
def _quiet_stdout():
    """Silence C-level writes to stdout (file descriptor 1) inside the block."""
    try:
        sys.stdout.flush()
        saved = os.dup(1)
    except (OSError, ValueError):  # no real stdout: nothing to silence
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


class _Client(bullet_client.BulletClient):
    """A ``BulletClient`` that keeps each bound function after its first lookup.

    ``BulletClient.__getattr__`` builds a new ``functools.partial`` on every
    call, which cost ~8% of an environment step; caching it in the instance
    makes later lookups plain attribute hits.
    """

    def __getattr__(self, name):
        attribute = super().__getattr__(name)
        if callable(attribute):
            self.__dict__[name] = attribute
        return attribute


class World:
    """A PyBullet client (DIRECT, headless) with bodies looked up by name."""

    def __init__(self, physics: PhysicsConfig | None = None) -> None:
        self.physics = physics or PhysicsConfig()
        with _quiet_stdout():  # PyBullet's C code prints "argv[0]=" on connect
            self.client = _Client(connection_mode=p.DIRECT)
        self.client.setAdditionalSearchPath(pybullet_data.getDataPath())
        self.bodies: dict[str, int] = {}
        self._shapes: dict[tuple, int] = {}
        self._closed = False
        self.reset()

    # ------------------------------------------------------------------ setup
    def reset(self) -> None:
        """Remove every body and restore gravity and solver settings."""
        c = self.client
        c.resetSimulation()
        c.setGravity(0.0, 0.0, -GRAVITY)
        c.setPhysicsEngineParameter(
            fixedTimeStep=self.physics.timestep,
            numSolverIterations=self.physics.solver_iterations,
            numSubSteps=0,
            deterministicOverlappingPairs=1,
        )
        c.configureDebugVisualizer(c.COV_ENABLE_GUI, 0)
        self.bodies.clear()
        self._shapes.clear()

    def shape(self, create: str, *args, **kwargs) -> int:
        """A collision or visual shape made by ``client.<create>(*args, **kwargs)``, made once.

        PyBullet keeps a shape alive after the bodies that use it are removed,
        so bodies rebuilt at every reset must share their shapes or memory
        grows without bound (about 12 kB a reset, seen in the soak test).
        """
        key = (create, _freeze(args), _freeze(sorted(kwargs.items())))
        if key not in self._shapes:
            self._shapes[key] = getattr(self.client, create)(*args, **kwargs)
        return self._shapes[key]

    def add(self, name: str, body_id: int) -> int:
        """Register ``body_id`` under ``name`` and return it."""
        if name in self.bodies:
            raise ValueError(f"a body named {name!r} already exists in this world")
        self.bodies[name] = body_id
        return body_id

    def remove(self, name: str) -> None:
        """Remove the body called ``name`` from the simulation."""
        self.client.removeBody(self.bodies.pop(name))

    def body(self, name: str) -> int:
        """The PyBullet id of the body called ``name``."""
        try:
            return self.bodies[name]
        except KeyError:
            raise KeyError(f"no body named {name!r}; bodies are {sorted(self.bodies)}") from None

    # ---------------------------------------------------------------- queries
    def pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """Base position (m, world) and quaternion (x, y, z, w) of a body."""
        pos, orn = self.client.getBasePositionAndOrientation(self.body(name))
        return np.asarray(pos), np.asarray(orn)

    def velocity(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """Base linear (m/s) and angular (rad/s) velocity of a body, world frame."""
        lin, ang = self.client.getBaseVelocity(self.body(name))
        return np.asarray(lin), np.asarray(ang)

    def shapes(self, name: str) -> list[ShapePart]:
        """The collision shapes of every link of a body, posed in the world frame.

        Read from PyBullet's ``getCollisionShapeData``; a mesh reports the
        extents of its link's AABB instead of a mesh scale.
        """
        c = self.client
        body = self.body(name)
        parts = []
        for link in range(-1, c.getNumJoints(body)):
            for shape in c.getCollisionShapeData(body, link):
                geom, dims, local_pos, local_orn = shape[2], shape[3], shape[5], shape[6]
                if link == -1:
                    # Base shape data is given in the inertial frame; our bodies
                    # put it at the base origin.
                    pos, orn = c.getBasePositionAndOrientation(body)
                else:
                    state = c.getLinkState(body, link)
                    pos, orn = state[4], state[5]
                wpos, worn = c.multiplyTransforms(pos, orn, local_pos, local_orn)
                yaw = c.getEulerFromQuaternion(worn)[2]
                if geom == c.GEOM_BOX:
                    kind, ext = "box", tuple(dims)
                elif geom == c.GEOM_CYLINDER:
                    kind, ext = "cylinder", (2 * dims[1], 2 * dims[1], dims[0])
                elif geom == c.GEOM_SPHERE:
                    kind, ext = "sphere", (2 * dims[0],) * 3
                else:
                    lo, hi = c.getAABB(body, link)
                    kind, ext = "mesh", tuple(np.subtract(hi, lo))
                parts.append(ShapePart(link, kind, np.asarray(ext, float), np.asarray(wpos), yaw))
        return parts

    def mass(self, name: str) -> float:
        """Total mass of a body, kg."""
        c = self.client
        body = self.body(name)
        return float(
            sum(c.getDynamicsInfo(body, link)[0] for link in range(-1, c.getNumJoints(body)))
        )

    def friction(self, name: str) -> float:
        """Lateral friction coefficient of a body's base."""
        return float(self.client.getDynamicsInfo(self.body(name), -1)[1])

    def contacts(self, a: str, b: str, link_a: int | None = None) -> list[tuple]:
        """PyBullet contact points between bodies ``a`` and ``b`` after the last physics step.

        Each point is PyBullet's tuple; index 9 is the normal force in newtons.
        """
        if link_a is None:
            return list(self.client.getContactPoints(self.body(a), self.body(b)))
        return list(self.client.getContactPoints(self.body(a), self.body(b), linkIndexA=link_a))

    def in_contact(self, a: str, b: str) -> bool:
        """True if bodies ``a`` and ``b`` touch after the last physics step."""
        return bool(self.client.getContactPoints(self.body(a), self.body(b)))

    def closest_distance(self, a: str, b: str, max_distance: float) -> float:
        """Smallest distance between bodies ``a`` and ``b`` (m), capped at ``max_distance``."""
        pts = self.client.getClosestPoints(self.body(a), self.body(b), max_distance)
        if not pts:
            return max_distance
        return float(max(0.0, min(pt[8] for pt in pts)))

    def closest_points(self, a: str, b: str, max_distance: float) -> list[tuple[float, np.ndarray]]:
        """Each pair of closest points of bodies ``a`` and ``b`` within ``max_distance``
        (m) as (distance in m, negative when they overlap; unit normal from ``b`` to ``a``)."""
        pts = self.client.getClosestPoints(self.body(a), self.body(b), max_distance)
        return [(float(pt[8]), np.asarray(pt[7])) for pt in pts]

    def set_pose(self, name: str, position: np.ndarray, yaw: float) -> None:
        """Teleport body ``name`` to ``position`` (m, world), turned ``yaw`` about z."""
        c = self.client
        orn = c.getQuaternionFromEuler((0.0, 0.0, float(yaw)))
        c.resetBasePositionAndOrientation(self.body(name), [float(v) for v in position], orn)

    # ------------------------------------------------------------------- step
    def step(self, after_substep=None) -> None:
        """Advance one control period; call ``after_substep()`` after each physics step.

        PyBullet's contact list holds only the last physics step, so anything
        that must see every contact (the obstacle cost) runs in the callback.
        """
        for _ in range(self.physics.substeps):
            self.client.stepSimulation()
            if after_substep is not None:
                after_substep()

    # ----------------------------------------------------------------- camera
    def render(
        self,
        width: int = 320,
        height: int = 240,
        target: tuple[float, float, float] = (0.45, 0.0, 0.1),
        distance: float = 1.1,
        yaw: float = 50.0,
        pitch: float = -30.0,
    ) -> np.ndarray:
        """An RGB image (height, width, 3), uint8, from PyBullet's TinyRenderer."""
        c = self.client
        view = c.computeViewMatrixFromYawPitchRoll(target, distance, yaw, pitch, 0.0, 2)
        proj = c.computeProjectionMatrixFOV(60.0, width / height, 0.05, 5.0)
        _, _, rgba, _, _ = c.getCameraImage(width, height, view, proj, renderer=p.ER_TINY_RENDERER)
        return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[..., :3].copy()

    # -------------------------------------------------------------- lifecycle
    def close(self) -> None:
        """Disconnect the client; safe to call twice."""
        if not self._closed:
            self.client.disconnect()
            self._closed = True

    def __del__(self) -> None:  # pragma: no cover - best-effort cleanup
        try:
            self.close()
        except Exception:
            pass
