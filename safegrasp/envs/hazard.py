"""The hazard the safety cost is about: a static plate, or a person's moving arm.

``EnvConfig.hazard = "static"`` is a plate standing on the table between the start
and the object (:func:`safegrasp.sim.scene.build_obstacle`); a step costs 1 when any
robot link, or the object it holds, touches it in any physics substep.

``"moving"`` replaces the plate by a person's forearm and hand
(:mod:`safegrasp.sim.person`) on a seeded, smooth path (:class:`ArmPath`): at a
random time the person reaches in from across the table toward the object's spot,
at a random speed, pauses there, and withdraws. The motion is kinematic: the robot
cannot push the arm. A step costs 1 when any robot link, or the held object, comes
within the separation distance of the arm in any substep, or touches it. As in
speed-and-separation monitoring (ISO/TS 15066), the distance grows with the closing
speed: ``d_sep = separation + separation_time * max(0, closing speed)``, where the
closing speed is the arm's velocity relative to the robot's end effector (or the held
object) along the line between their closest points.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from safegrasp.sim.person import HAND_SIZE, build_person
from safegrasp.sim.world import World

HAZARDS = ("static", "moving")
MAX_CLOSING = 2.5
"""m/s: a bound on the closing speed (the arm's peak plus the end effector's), so that
one closest-point query with ``separation + separation_time * MAX_CLOSING`` finds every
pair that could be too close."""

SKIP_SPEED = 4.0
"""m/s: a bound on how fast any robot link and the arm can close on each other, so that
a gap found in one substep rules out a cost for as many substeps as it takes to close."""
LOOKAHEAD = 0.15
"""m: how far beyond the separation a closest-point query looks, to learn how long the
robot is safe (``LOOKAHEAD / SKIP_SPEED`` s at most)."""

Range = tuple[float, float]


@dataclass(frozen=True)
class PersonConfig:
    """The person's moving arm (``hazard = "moving"``): its path's ranges, drawn
    uniformly at every reset, and the separation that the cost keeps."""

    separation: float = 0.15
    """m: the separation distance at zero closing speed."""
    separation_time: float = 0.1
    """s: how much the separation grows per m/s of closing speed (0: a fixed distance)."""
    start: Range = (0.0, 0.6)
    """s after the episode's start at which the arm starts to reach in."""
    speed: Range = (0.4, 0.8)
    """m/s: the mean speed of the reach and of the withdrawal (their peak is 1.875x)."""
    pause: Range = (0.3, 1.0)
    """s the hand rests at its target."""
    reach: float = 0.45
    """m the hand travels from where it rests, out of the robot's reach, to its target."""
    gap: Range = (0.10, 0.16)
    """m: the hand stops this far beyond the object, toward the person (from the
    object's bounding circle to the hand's near edge): beside it, out of the open
    fingers' way, so that the robot can still grasp and lift, but only within the
    separation distance."""
    side: Range = (-0.05, 0.05)
    """m: and this far to the side of it."""
    above: Range = (0.0, 0.04)
    """m: the hand's centre this far above the object's top."""
    yaw: float = 0.3
    """rad: the reach comes from the table's far side (+x), turned by up to +- this."""

    def __post_init__(self) -> None:
        bounds = {
            "start": (0.0, 10.0),
            "speed": (0.05, 2.0),
            "pause": (0.0, 10.0),
            "gap": (0.0, 0.3),
            "side": (-0.3, 0.3),
            "above": (0.0, 0.3),
        }
        for name, (lo, hi) in bounds.items():
            value = getattr(self, name)
            if not (len(value) == 2 and lo <= value[0] <= value[1] <= hi):
                raise ValueError(
                    f"person.{name}={tuple(value)!r} must be (low, high) with "
                    f"{lo} <= low <= high <= {hi}"
                )
            object.__setattr__(self, name, tuple(float(v) for v in value))
        scalars = {
            "separation": (0.0, 0.5),
            "separation_time": (0.0, 1.0),
            "reach": (0.1, 1.0),
            "yaw": (0.0, np.pi / 2),
        }
        for name, (lo, hi) in scalars.items():
            if not lo <= getattr(self, name) <= hi:
                raise ValueError(f"person.{name}={getattr(self, name)!r} must be in [{lo}, {hi}]")

    @property
    def reach_distance(self) -> float:
        """m: how far a closest-point query must look (:data:`MAX_CLOSING`)."""
        return self.separation + self.separation_time * MAX_CLOSING


def min_jerk(u: float) -> tuple[float, float]:
    """The minimum-jerk profile on ``u`` in [0, 1]: (fraction of the way, its rate)."""
    u = min(max(u, 0.0), 1.0)
    return 10 * u**3 - 15 * u**4 + 6 * u**5, 30 * u**2 - 60 * u**3 + 30 * u**4


@dataclass(frozen=True)
class ArmPath:
    """One episode's path of the hand's centre: rest, reach in, pause, withdraw, rest."""

    rest: np.ndarray
    """m, world: where the hand waits, out of reach, before and after."""
    target: np.ndarray
    """m, world: where it pauses."""
    yaw: float
    """rad: the direction the forearm points (back toward the person)."""
    start: float
    """s: when the reach begins."""
    duration: float
    """s the reach takes, and the withdrawal."""
    pause: float
    """s at the target."""

    @classmethod
    def draw(
        cls,
        cfg: PersonConfig,
        rng: np.random.Generator,
        center: np.ndarray,
        radius: float,
        top: float,
    ) -> ArmPath:
        """A path toward the object whose centre is ``center`` (m), bounding circle's
        radius ``radius`` (m) and top ``top`` (m)."""
        yaw = float(rng.uniform(-cfg.yaw, cfg.yaw))
        along = np.array([np.cos(yaw), np.sin(yaw), 0.0])
        across = np.array([-along[1], along[0], 0.0])
        target = np.array([center[0], center[1], 0.0])
        beyond = radius + rng.uniform(*cfg.gap) + HAND_SIZE[0] / 2
        target += along * beyond + across * rng.uniform(*cfg.side)
        target[2] = top + rng.uniform(*cfg.above)
        start, speed, pause = (float(rng.uniform(*r)) for r in (cfg.start, cfg.speed, cfg.pause))
        return cls(target + along * cfg.reach, target, yaw, start, cfg.reach / speed, pause)

    @property
    def end(self) -> float:
        """s: when the hand is back at rest."""
        return self.start + 2 * self.duration + self.pause

    def at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The hand's position (m) and velocity (m/s) at time ``t`` (s), world frame."""
        way = self.target - self.rest
        into = (t - self.start) / self.duration
        back = (t - self.start - self.duration - self.pause) / self.duration
        if into < 1.0:  # min_jerk holds still outside [0, 1]
            s, rate = min_jerk(into)
            return self.rest + s * way, rate / self.duration * way
        s, rate = min_jerk(back)
        return self.target - s * way, -rate / self.duration * way


class MovingArm:
    """The arm of one env: its path, its clock and its body in the world."""

    def __init__(self, cfg: PersonConfig, dt: float) -> None:
        self.cfg, self.dt = cfg, dt
        self.path: ArmPath | None = None
        self.time, self._moving = 0.0, False
        self._safe: dict[str, float] = {}
        """Per body: the arm's time (s) until which it cannot come within the separation
        distance (a time, not a count: the check is not asked every substep)."""

    def draw(self, rng: np.random.Generator, center: np.ndarray, radius: float, top: float) -> None:
        self.path = ArmPath.draw(self.cfg, rng, center, radius, top)

    def place(self, world: World) -> None:
        """Put the arm in ``world`` at its path's start; its clock starts at 0."""
        self.time, self._moving, self._safe = 0.0, False, {}
        if "person" in world.bodies:
            world.remove("person")
        build_person(world, self.path.at(0.0)[0], self.path.yaw)

    def advance(self, world: World) -> None:
        """One physics substep on: move the body to the path's next pose."""
        self.time += self.dt
        position, velocity = self.path.at(self.time)
        moving = bool(velocity.any())
        if moving or self._moving:  # at rest it stays put: no teleport needed
            world.set_pose("person", position, self.path.yaw)
        self._moving = moving

    @property
    def present(self) -> bool:
        """Whether the arm is in the workspace now: reaching in, pausing or withdrawing."""
        return self.path.start <= self.time < self.path.end

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """The hand's position (m) and velocity (m/s) now, world frame."""
        return self.path.at(self.time)

    def too_close(self, world: World, body: str, velocity: Callable[[], np.ndarray]) -> bool:
        """True if ``body``, moving at ``velocity()`` (m/s), is within the separation
        distance of the arm (or touches it)."""
        cfg = self.cfg
        if self.time < self._safe.get(body, -1.0):
            return False
        reach = cfg.reach_distance
        points = world.closest_points(body, "person", reach + LOOKAHEAD)
        nearest = min((d for d, _ in points), default=reach + LOOKAHEAD)
        if nearest > reach:  # safe now, and for the substeps it takes to close the gap
            self._safe[body] = self.time + (nearest - reach) / SKIP_SPEED
            return False
        relative = self.state()[1] - velocity()
        for distance, normal in points:
            closing = max(0.0, float(np.dot(relative, normal)))
            if distance < cfg.separation + cfg.separation_time * closing:
                return True
        return False


class CostMonitor:
    """The safety cost of one control period, checked after every physics substep
    (PyBullet's contact list holds only the last one); with an arm it also moves it."""

    def __init__(self, world: World, held: bool, arm: MovingArm | None, ee_velocity) -> None:
        self.world, self.held, self.arm, self.ee_velocity = world, held, arm, ee_velocity
        self.hazard = "person" if arm is not None else "obstacle"
        ids = [world.body(name) for name in ("panda", "object", self.hazard)]
        self._contacts = [(ids[0], ids[2])] + ([(ids[1], ids[2])] if held else [])
        self.contact = self.separation = False

    def __call__(self) -> None:
        points = self.world.client.getContactPoints
        if not self.contact:
            self.contact = any(points(a, b) for a, b in self._contacts)
        if self.arm is None:
            return
        if not self.separation:
            w = self.world
            self.separation = self.arm.too_close(w, "panda", self.ee_velocity) or (
                self.held and self.arm.too_close(w, "object", lambda: w.velocity("object")[0])
            )
        self.arm.advance(self.world)

    @property
    def cost(self) -> float:
        return 1.0 if self.contact or self.separation else 0.0
