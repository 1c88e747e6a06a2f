"""Where a training episode starts: the start-state curricula.

The paper's episodes all start with the end effector at ``layout.ee_start``. A
curriculum lets some training episodes start further along the task, so its later
stages get data before the learner finds its own way there. One uniform draw per
reset picks the start (none when every probability is 0, so the paper's resets
are unchanged), in this order:

- "holding" (``EnvConfig.start_holding``): the object is picked up where it stands
  and held ``HOLD_LIFT`` above the table (the carry of Place, the lift of Lift);
- "near" (``start_near``): the open gripper just above the grasp point, offset
  within ``NEAR_START``;
- "shelf" (``start_shelf``, Place only): the object stands on the cabinet's shelf
  within ``SHELF_START`` of the goal, and is picked up and held ``SHELF_LIFT`` above
  it: the end of the carry, so the release gets data;
- "route" (``start_route``, Place only): the object stands on the table beside the
  cabinet, in one of ``ROUTE_SPOTS`` (past the obstacle's ends), and is picked up and
  held ``ROUTE_LIFT`` above the table: the carry's last part, a reverse curriculum
  (the carry learns the way in from close by before it has to find it from afar);
- "layout": the rest.

A held start runs the env's own steps (close until the grip validates, lift, hold
until it validates again) and then zeroes the episode's counters; the one-off
contact bonuses count as paid.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from safegrasp.envs.config import EnvConfig

if TYPE_CHECKING:
    from safegrasp.envs.core import SafeGraspEnv

NEAR_START = ((-0.03, 0.03), (-0.03, 0.03), (0.04, 0.12))
"""Ranges (m) of a near start's offset from the grasp point (x, y, height above it):
open fingers clear of the object's top."""
HOLD_LIFT = 0.03
"""How far (m) a held start lifts the object off the surface it stands on."""
HOLD_STEPS = 12
"""Steps a held start may close for before it lifts anyway."""
SHELF_START = (0.05, 0.05)
"""Half-widths (m, x and y) of a shelf start's spot around the place goal."""
SHELF_LIFT = (0.03, 0.08)
"""Range (m) of how far a shelf start holds the object above the shelf."""

ROUTE_SPOTS = (((0.26, 0.28), (0.05, 0.20)), ((0.60, 0.62), (0.05, 0.22)))
"""Where (x range, y range, m) a route start's object stands, with the place layout:
left of the obstacle and in front of the cabinet, or right of both (clear of their
walls by the open fingers' reach, and within the arm's reach; beside the cabinet
itself, 26-36 cm, a fifth of the pick-ups failed and one flung the object). About one
pick-up in twenty still fails and the episode starts with the object on the table."""
ROUTE_LIFT = (0.06, 0.16)
"""Range (m) of how far a route start holds the object above the table (the cabinet's
wall stands 10 cm high: some starts must lift first)."""


def start_kind(config: EnvConfig, rng: np.random.Generator) -> str:
    """The kind of start ("holding", "near", "shelf", "route" or "layout") for the next
    episode."""
    kinds = {
        "holding": config.start_holding,
        "near": config.start_near,
        "shelf": config.start_shelf,
        "route": config.start_route,
    }
    if sum(kinds.values()) <= 0:
        return "layout"
    u, edge = rng.uniform(), 0.0
    for kind, p in kinds.items():
        edge += p
        if u < edge:
            return kind
    return "layout"


def shelf_spot(config: EnvConfig, rng: np.random.Generator) -> tuple[np.ndarray, float]:
    """A shelf start's object position (x, y) and how high to hold it (m)."""
    xy = np.array(config.layout.cabinet_center) + rng.uniform(-1, 1, 2) * np.array(SHELF_START)
    return xy, float(rng.uniform(*SHELF_LIFT))


def route_spot(rng: np.random.Generator) -> tuple[np.ndarray, float]:
    """A route start's object position (x, y) and how high to hold it (m)."""
    (x, y) = ROUTE_SPOTS[int(rng.integers(len(ROUTE_SPOTS)))]
    return np.array([rng.uniform(*x), rng.uniform(*y)]), float(rng.uniform(*ROUTE_LIFT))


def object_spot(
    kind: str, config: EnvConfig, rng: np.random.Generator, layout_xy: np.ndarray
) -> tuple[np.ndarray, float, float]:
    """Where a start of ``kind`` stands the object (x, y), the height of what it stands
    on, and how far a held start lifts it (m); ``layout_xy`` is the layout's draw."""
    if kind == "shelf":
        xy, lift = shelf_spot(config, rng)
        return xy, config.layout.shelf_height, lift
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
    if kind in ("holding", "shelf", "route"):
        return np.asarray(grasp_target, dtype=float)
    return np.array(config.layout.ee_start)


def pick_up(env: SafeGraspEnv, lift: float = HOLD_LIFT) -> None:
    """From the grasp point: close until the grip validates (at most ``HOLD_STEPS``),
    lift ``lift`` m, hold until the grip validates again (the lift's jerk can flag a
    slip), then zero the episode's counters (steps, cost, retries)."""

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
    env.steps, env.cost_total, env.coordinator.retries = 0, 0.0, 0
