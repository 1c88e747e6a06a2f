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


def start_kind(config: EnvConfig, rng: np.random.Generator) -> str:
    """The kind of start ("holding", "near", "shelf" or "layout") for the next episode."""
    hold, near, shelf = config.start_holding, config.start_near, config.start_shelf
    if hold + near + shelf <= 0:
        return "layout"
    u = rng.uniform()
    if u < hold:
        return "holding"
    if u < hold + near:
        return "near"
    return "shelf" if u < hold + near + shelf else "layout"


def shelf_spot(config: EnvConfig, rng: np.random.Generator) -> tuple[np.ndarray, float]:
    """A shelf start's object position (x, y) and how high to hold it (m)."""
    xy = np.array(config.layout.cabinet_center) + rng.uniform(-1, 1, 2) * np.array(SHELF_START)
    return xy, float(rng.uniform(*SHELF_LIFT))


def ee_start(
    kind: str, config: EnvConfig, grasp_target: np.ndarray, rng: np.random.Generator
) -> np.ndarray:
    """Where the end effector starts for a start of ``kind``."""
    if kind == "near":
        low, high = np.array(NEAR_START).T
        return grasp_target + rng.uniform(low, high)
    if kind in ("holding", "shelf"):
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
