"""Where a training episode starts: the start-state curricula.

The paper's episodes all start with the end effector at ``layout.ee_start``. A
curriculum (:class:`Curriculum`, ``TrainConfig.curriculum``) lets some training
episodes start further along the task, so its later stages get data before the
learner finds its own way there. The env takes it through Gymnasium's reset options:
``reset(options={"start": KIND})`` asks for one kind of start, and
``reset(options={"start": {KIND: probability, ...}})`` draws one (one uniform draw of
the episode's generator, in the order below; :class:`StartCurriculum` passes the
curriculum's at every reset). Without the option every episode starts at the layout's
start, as the paper's and every evaluation's do. The kinds:

- "holding": the object is picked up where it stands and held ``HOLD_LIFT`` above
  the table (the carry of Place, the lift of Lift);
- "near": the open gripper just above the grasp point, offset within ``NEAR_START``;
- "route" (Place only): the object stands on the table beside the
  cabinet, in one of ``ROUTE_SPOTS`` (past the obstacle's ends), and is picked up and
  held ``ROUTE_LIFT`` above the table: the carry's last part, a reverse curriculum
  (the carry learns the way in from close by before it has to find it from afar);
- "air" (Place only): the object is picked up where it stands, as for
  "holding", and carried to a point drawn in ``AIR_BOX`` (up first, then across, over
  the obstacle): exploring starts for the carry, which otherwise sees only the states
  its own policy reaches (and learns nothing where a committed policy never goes);
- "layout": the rest.

A held start runs the env's own steps (close until the grip validates, lift, hold
until it validates again); the env then zeroes the episode's counters, and the
one-off contact bonuses count as paid.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from typing import TYPE_CHECKING

import gymnasium as gym
import numpy as np

from safegrasp.envs.config import EnvConfig
from safegrasp.envs.tasks import get_task

if TYPE_CHECKING:
    from safegrasp.envs.core import SafeGraspEnv

NEAR_START = ((-0.03, 0.03), (-0.03, 0.03), (0.04, 0.12))
"""Ranges (m) of a near start's offset from the grasp point (x, y, height above it):
open fingers clear of the object's top."""
HOLD_LIFT = 0.03
"""How far (m) a held start lifts the object off the surface it stands on."""
HOLD_STEPS = 12
"""Steps a held start may close for before it lifts anyway."""

ROUTE_SPOTS = (((0.26, 0.28), (0.05, 0.20)), ((0.60, 0.62), (0.05, 0.22)))
"""Where (x range, y range, m) a route start's object stands, with the place layout:
left of the obstacle and in front of the cabinet, or right of both (clear of their
walls by the open fingers' reach, and within the arm's reach; beside the cabinet
itself, 26-36 cm, a fifth of the pick-ups failed and one flung the object). About one
pick-up in twenty still fails and the episode starts with the object on the table."""
ROUTE_LIFT = (0.06, 0.16)
"""Range (m) of how far a route start holds the object above the table (the cabinet's
wall stands 10 cm high: some starts must lift first)."""


AIR_BOX = ((0.28, 0.62), (-0.05, 0.42), (0.20, 0.40))
"""Where (x, y, z ranges of the object's centre, m) an air start holds the object, with
the place layout: above the obstacle (15 cm) and the cabinet's walls, from the pick to
the cabinet and past them, up to the workspace's top. Points beyond the arm's reach end
where the reach limit stops the hand."""
AIR_STEPS = 40
"""Steps an air start may take to carry the object to its point."""
HELD_STARTS = ("holding", "route", "air")
"""The kinds of start that begin with the object picked up (:func:`pick_up`)."""
START_KINDS = ("layout", "near", *HELD_STARTS)
"""Every kind of start, for ``reset(options={"start": ...})``."""


@dataclass(frozen=True)
class Curriculum:
    """A training run's start curriculum: the probability of each kind of start at a
    reset (one draw; they sum to at most 1, the rest start at the layout's start).
    ``TrainConfig.curriculum`` (``[curriculum]`` in a config file); evaluation never
    uses one."""

    holding: float = 0.0
    """A start with the object already held: picked up where it stands by the env's own
    steps and lifted ``HOLD_LIFT`` (the episode's counters and cost then start from
    zero; the one-off contact bonuses count as paid). For the lift of Lift and the
    carry and release of Place."""
    near: float = 0.0
    """A start with the open gripper just above the object, so the last centimetres of
    the approach and the grasp get data before the learner finds its way over the
    obstacle."""
    route: float = 0.0
    """Place only: the object held beside the cabinet, past the obstacle's ends, 6-16
    cm above the table (the carry's last part; a reverse curriculum for the carry)."""
    air: float = 0.0
    """Place only: the object held anywhere in the air above the obstacle, between the
    pick and the cabinet and past both (:data:`AIR_BOX`), carried there by the env's
    own steps. Exploring starts for the carry: its whole field, the overshoots too,
    gets data, not only the states its own policy visits."""

    def __post_init__(self) -> None:
        check_probabilities(asdict(self), "curriculum.")

    @property
    def active(self) -> bool:
        return sum(asdict(self).values()) > 0

    def check_task(self, task: str) -> None:
        """Raise unless ``task`` has every kind of start this curriculum draws."""
        check_kinds({k for k, p in asdict(self).items() if p}, task, "curriculum.")


def check_probabilities(table: dict, prefix: str = "") -> None:
    """Raise unless ``table`` maps kinds of start to probabilities summing to at most 1."""
    kinds = [f.name for f in fields(Curriculum)]
    unknown = sorted(set(table) - set(kinds))
    if unknown:
        raise ValueError(f"unknown kind(s) of start {unknown}; allowed: {list(kinds)}")
    for kind, p in table.items():
        if not (isinstance(p, int | float) and 0.0 <= p <= 1.0):
            raise ValueError(f"{prefix}{kind}={p!r} must be a probability in [0, 1]")
    if sum(table.values()) > 1.0 + 1e-9:
        terms = " + ".join(f"{prefix}{k}={p}" for k, p in table.items() if p)
        raise ValueError(f"{terms} exceeds 1: the starts are one draw")


def check_kinds(kinds: set[str], task: str, prefix: str = "") -> None:
    """Raise unless ``task`` has every kind of start in ``kinds`` (every task has the
    layout's, near and holding; ``Task.start_kinds`` names the others it allows)."""
    for kind in sorted(set(kinds) - {"layout", "near", "holding"}):
        if kind not in get_task(task).start_kinds:
            raise ValueError(
                f"{prefix}{kind} start needs a task with that start, such as place (got {task!r})"
            )


class StartCurriculum(gym.Wrapper):
    """Resets drawn from ``curriculum`` (``reset(options={"start": {...}})``), unless the
    caller asks for a start of its own: what a training run's envs are wrapped in."""

    def __init__(self, env: gym.Env, curriculum: Curriculum) -> None:
        super().__init__(env)
        curriculum.check_task(env.unwrapped.config.task)
        self.curriculum = curriculum
        self._draw = asdict(curriculum)  # the reset option, built once

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        options = {"start": self._draw, **(options or {})}
        return self.env.reset(seed=seed, options=options)


def requested_start(options: dict | None, config: EnvConfig, rng: np.random.Generator) -> str:
    """The kind of start ``reset``'s ``options["start"]`` asks for, or draws from its
    table of probabilities; "layout" without it."""
    unknown = sorted(set(options or {}) - {"start"})
    if unknown:
        raise ValueError(f"unknown reset option(s) {unknown}; allowed: ['start']")
    start = (options or {}).get("start", "layout")
    if isinstance(start, dict):
        check_probabilities(start)
        check_kinds({k for k, p in start.items() if p}, config.task)
        return start_kind(start, rng)
    if start not in START_KINDS:
        raise ValueError(f"start={start!r}; choose one of {list(START_KINDS)}")
    check_kinds({start}, config.task)
    return start


def start_kind(probabilities: dict, rng: np.random.Generator) -> str:
    """The kind of start ("holding", "near", "route", "air" or "layout") for the next
    episode: one uniform draw of ``rng`` over ``probabilities`` in the order holding,
    near, route, air (none when they are all 0)."""
    kinds = {k: probabilities.get(k, 0.0) for k in ("holding", "near", "route", "air")}
    if sum(kinds.values()) <= 0:
        return "layout"
    u, edge = rng.uniform(), 0.0
    for kind, p in kinds.items():
        edge += p
        if u < edge:
            return kind
    return "layout"


def route_spot(rng: np.random.Generator) -> tuple[np.ndarray, float]:
    """A route start's object position (x, y) and how high to hold it (m)."""
    (x, y) = ROUTE_SPOTS[int(rng.integers(len(ROUTE_SPOTS)))]
    return np.array([rng.uniform(*x), rng.uniform(*y)]), float(rng.uniform(*ROUTE_LIFT))


def air_spot(rng: np.random.Generator) -> np.ndarray:
    """An air start's point for the object's centre (x, y, z)."""
    return np.array([rng.uniform(*r) for r in AIR_BOX])


def object_spot(
    kind: str, config: EnvConfig, rng: np.random.Generator, layout_xy: np.ndarray
) -> tuple[np.ndarray, float, float]:
    """Where a start of ``kind`` stands the object (x, y), the height of what it stands
    on, and how far a held start lifts it (m); ``layout_xy`` is the layout's draw."""
    if kind == "route":
        xy, lift = route_spot(rng)
        return xy, 0.0, lift
    return layout_xy, 0.0, HOLD_LIFT


def ee_start(
    kind: str, config: EnvConfig, grasp_target: np.ndarray, rng: np.random.Generator
) -> np.ndarray:
    """Where the end effector starts for a start of ``kind``."""
    if kind == "near":
        low, high = np.array(NEAR_START).T
        return grasp_target + rng.uniform(low, high)
    if kind in HELD_STARTS:
        return np.asarray(grasp_target, dtype=float)
    return np.array(config.scene.ee_start)


def move_object(env: SafeGraspEnv, to: np.ndarray, steps: int) -> None:
    """Move the hand so the held object's centre goes toward ``to``: at most ``steps``
    steps of at most a full action each, closed, stopping within 1 cm."""
    for _ in range(steps):
        off = np.asarray(to, dtype=float) - env.geom.center
        if np.linalg.norm(off) < 0.01:
            break
        env.step(np.array([*np.clip(off / env.config.action_scale, -1.0, 1.0), 1.0]))


def pick_up(env: SafeGraspEnv, lift: float = HOLD_LIFT, air: np.ndarray | None = None) -> None:
    """From the grasp point: close until the grip validates (at most ``HOLD_STEPS``),
    lift ``lift`` m, hold until the grip validates again (the lift's jerk can flag a
    slip); with ``air``, carry the object there (straight up to its height, then across,
    ``AIR_STEPS`` at most) and hold again. Only the env's public ``step`` moves it; the
    env then zeroes its own counters (``SafeGraspEnv.reset``)."""

    def hold() -> None:
        for _ in range(HOLD_STEPS):
            if env.grasped:
                return
            env.step(np.array([0.0, 0.0, 0.0, 1.0]))

    hold()
    top = env.panda.ee_position()[2] + lift
    for _ in range(2 + int(np.ceil(lift / env.config.action_scale))):
        # from rest one step covers about half its command
        step = min(1.0, (top - env.panda.ee_position()[2]) / env.config.action_scale)
        if step <= 0.1:
            break
        env.step(np.array([0.0, 0.0, step, 1.0]))
    hold()
    if air is not None and env.grasped:
        x, y = env.geom.center[:2]
        move_object(env, np.array([x, y, air[2]]), AIR_STEPS // 2)
        move_object(env, air, AIR_STEPS // 2)
        hold()
