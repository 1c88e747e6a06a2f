"""The observation vector: every entry named, with its unit and real bounds.

Mode ``"paper"`` is the paper's 8-dim state (§3); mode ``"full"`` appends the Grasp
Mechanics features, and reads the object's height as its lowest point above the table
(``object_bottom_z``) instead of its centre's (see :data:`FULL_OBJECT_Z`). With the
moving hazard (``EnvConfig.hazard = "moving"``) either mode ends with the person's arm
(``PERSON_ENTRIES``); the full mode's obstacle entries then read 0 and the distance
cap, as there is no plate. Values are clipped into the bounds, so a body that leaves
the workspace (an object knocked off the table) cannot push an observation out of the
space.
"""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np


@dataclass(frozen=True)
class Entry:
    """One named entry of the observation vector."""

    name: str
    unit: str
    low: float
    high: float
    doc: str


_POS_LOW = (0.0, -0.6, -0.1)
_POS_HIGH = (1.0, 0.6, 0.6)

PAPER_ENTRIES: tuple[Entry, ...] = (
    *(
        Entry(f"ee_{a}", "m", lo, hi, f"end-effector {a}, world frame")
        for a, lo, hi in zip("xyz", _POS_LOW, _POS_HIGH, strict=True)
    ),
    *(
        Entry(f"object_{a}", "m", lo, hi, f"object centre {a}, world frame")
        for a, lo, hi in zip("xyz", _POS_LOW, _POS_HIGH, strict=True)
    ),
    Entry("gripper_opening", "m", 0.0, 0.08, "distance between the finger pads"),
    Entry("grasp_flag", "-", 0.0, 1.0, "1 if the grip is validated (both fingers, no slip)"),
)

FULL_EXTRA: tuple[Entry, ...] = (
    Entry("force_left", "N", 0.0, 100.0, "normal force of the object on the left finger"),
    Entry("force_right", "N", 0.0, 100.0, "normal force of the object on the right finger"),
    Entry("object_size_x", "m", 0.0, 0.3, "object body extent along its own x axis"),
    Entry("object_size_y", "m", 0.0, 0.3, "object body extent along its own y axis"),
    Entry("object_size_z", "m", 0.0, 0.3, "object body height"),
    Entry(
        "grasp_yaw_error",
        "rad",
        -np.pi / 2,
        np.pi / 2,
        "turn left from the fingers' closing line to the grasp orientation's",
    ),
    *(
        Entry(f"grasp_offset_{a}", "m", -1.0, 1.0, f"grasp point minus end effector, {a}")
        for a in "xyz"
    ),
    *(
        Entry(f"obstacle_offset_{a}", "m", -1.0, 1.0, f"obstacle centre minus end effector, {a}")
        for a in "xyz"
    ),
    Entry("obstacle_distance", "m", 0.0, 0.5, "closest distance from the arm to the obstacle"),
    *(
        Entry(f"goal_offset_{a}", "m", -1.0, 1.0, f"task goal minus object centre, {a}")
        for a in "xyz"
    ),
    Entry("phase", "-", 0.0, 4.0, "0 approach, 1 grasp, 2 lift, 3 carry, 4 release"),
)
FULL_OBJECT_Z = Entry(
    "object_bottom_z", "m", -0.1, 0.6, "object's lowest point above the table (upright)"
)
"""The full mode's entry 5. The centre's height is half the object's height while it
stands, so a policy that saw only the cube (its centre always 2 cm up until the lift)
reads a taller object as one already lifted: trained on the cube, the tea box and the
teacup climbed away in the approach (docs/results.md, "What transfers"). The lowest
point reads 0 for any object standing on the table and then the lift itself; the
height is in ``object_size_z``."""
FULL_ENTRIES = PAPER_ENTRIES[:5] + (FULL_OBJECT_Z,) + PAPER_ENTRIES[6:] + FULL_EXTRA

PERSON_ENTRIES: tuple[Entry, ...] = (
    *(
        Entry(f"person_offset_{a}", "m", -1.5, 1.5, f"the person's hand minus end effector, {a}")
        for a in "xyz"
    ),
    *(
        Entry(
            f"person_velocity_{a}",
            "m/s",
            -3.0,
            3.0,
            f"the hand's velocity relative to the end effector's, {a}",
        )
        for a in "xyz"
    ),
    Entry("person_distance", "m", 0.0, 0.5, "closest distance from the robot to the person's arm"),
)

OBSTACLE_DISTANCE_CAP = 0.5
"""Closest-point queries look this far (m); farther reads as the cap."""


def entries(mode: str, hazard: str = "static") -> tuple[Entry, ...]:
    """The entries of observation mode ``mode`` with hazard ``hazard``."""
    person = PERSON_ENTRIES if hazard == "moving" else ()
    return (PAPER_ENTRIES if mode == "paper" else FULL_ENTRIES) + person


def space(mode: str, hazard: str = "static") -> gym.spaces.Box:
    """The observation space of mode ``mode`` with each entry's real bounds."""
    es = entries(mode, hazard)
    low = np.array([e.low for e in es], dtype=np.float32)
    high = np.array([e.high for e in es], dtype=np.float32)
    return gym.spaces.Box(low, high, dtype=np.float32)


def index(mode: str, hazard: str = "static") -> dict[str, int]:
    """Map from entry name to its position in the vector of mode ``mode``."""
    return {e.name: i for i, e in enumerate(entries(mode, hazard))}


def markdown_table(mode: str = "full", hazard: str = "static") -> str:
    """The observation layout as a Markdown table (index, name, unit, bounds, meaning)."""
    rows = ["| index | name | unit | bounds | meaning |", "| --- | --- | --- | --- | --- |"]
    for i, e in enumerate(entries(mode, hazard)):
        rows.append(f"| {i} | `{e.name}` | {e.unit} | [{e.low:.3g}, {e.high:.3g}] | {e.doc} |")
    return "\n".join(rows)
