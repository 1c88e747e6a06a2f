"""The paper's multi-step dense reward (§5.1) as named, weighted terms.

Each term is computed unscaled-by-name and returned in a dict so that the
environment can put the breakdown in ``info["reward_terms"]`` and the logs;
the reward is their sum. See :class:`safegrasp.envs.config.RewardConfig`
for why finishing beats every way of stalling.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from safegrasp.envs.config import DISTANCE_CAP, SLIP_STEPS, RewardConfig


def approach_distance(
    ee: np.ndarray, grasp: np.ndarray, pregrasp_height: float, low_approach: float
) -> float:
    """Distance (m) still to go to the grasp point, approaching from above: a funnel.

    ``h + |dz| + low_approach * h * lowness`` with ``h`` the horizontal and
    ``dz`` the vertical offset of the end effector from the grasp point and
    ``lowness`` rising from 0 at ``pregrasp_height`` above the grasp point to
    1 at its height. Continuous everywhere: descending shortens it wherever
    ``h < pregrasp_height / low_approach`` (2.5 cm by default, around the 2 cm
    within which the fingers may close), and an end effector low beside the
    object is farther from done than one above it, so the fingers come down on
    the object rather than sweeping it aside.

    (An earlier form went through a pre-grasp point until within 1.5 cm
    horizontally and straight down from there; its jump at the 1.5 cm edge made
    policies, whose noise was wider than that, hover at the pre-grasp point.)
    """
    off = np.asarray(ee, dtype=float) - np.asarray(grasp, dtype=float)
    h, dz = float(np.hypot(off[0], off[1])), float(off[2])
    lowness = min(max(1.0 - dz / pregrasp_height, 0.0), 1.0) if pregrasp_height > 0 else 1.0
    return h + abs(dz) + low_approach * h * lowness


@dataclass
class ContactMemory:
    """What the contact terms need to remember within one episode."""

    paid_first_contact: bool = False
    paid_stable: bool = False
    one_finger_steps: int = 0
    was_validated: bool = False


@dataclass(frozen=True)
class StepSignals:
    """What the reward of one step is computed from."""

    approach: float = 0.0
    """The end effector's remaining way to the grasp point (m, :func:`approach_distance`)."""
    task: float = 0.0
    """The object's remaining way to its goal (m): lift height, or the funnel onto the shelf."""
    fingers_touching: int = 0
    """How many fingers (0, 1, 2) touch the object."""
    validated: bool = False
    """The grip passed validation this step."""
    success: bool = False
    """The task is done this step."""
    pushed: float = 0.0
    """How far (m) the object is, horizontally, from where it stood at reset."""
    closing: bool = True
    """The fingers are commanded shut. One-finger contact counts as slip only then:
    an open hand brushing the object is not a grip slipping (charging it made
    policies keep 3-4 cm away from the object)."""


def precision_term(cfg: RewardConfig, approach: float) -> float:
    """``-precision * tanh(approach / precision_scale)``: steep within a few cm, flat beyond."""
    return -cfg.precision * float(np.tanh(approach / cfg.precision_scale))


def reward_terms(cfg: RewardConfig, memory: ContactMemory, s: StepSignals) -> dict[str, float]:
    """The reward terms of one step (their sum is the flat reward); updates ``memory``."""

    def distance(d: float) -> float:
        return -min(cfg.distance_weight * d, DISTANCE_CAP)

    terms = {
        "approach": distance(s.approach),
        "task": distance(s.task)
        - cfg.task_precision * float(np.tanh(s.task / cfg.task_precision_scale)),
        "precision": precision_term(cfg, s.approach),
        "push": 0.0 if memory.paid_stable else max(cfg.push * s.pushed, -DISTANCE_CAP),
    }
    contact = 0.0
    if s.fingers_touching == 2 and not memory.paid_first_contact:
        memory.paid_first_contact = True
        contact += cfg.first_contact
    if s.validated and not memory.paid_stable:
        memory.paid_stable = True
        contact += cfg.stable_contact
    one = s.fingers_touching == 1 and s.closing
    memory.one_finger_steps = memory.one_finger_steps + 1 if one else 0
    if memory.one_finger_steps >= SLIP_STEPS:
        contact += cfg.slip
    if memory.was_validated and not s.validated:
        contact += cfg.contact_lost
    memory.was_validated = s.validated
    terms["contact"] = contact
    terms["success"] = cfg.success if s.success else 0.0
    return terms


PHASE_TERMS: dict[str, tuple[str, ...]] = {
    "approach": ("approach", "precision", "push"),
    "grasp": ("approach", "precision", "push", "contact"),
    "lift": ("task", "contact", "success"),
    "carry": ("task", "contact"),
    "release": ("task", "success"),
}
"""The reward terms of each phase of the hierarchy (paper §4.2: each phase has
its own reward), named as in :func:`reward_terms` and weighted by the
:class:`RewardConfig` fields. A contact during the approach (pushing the
object) earns nothing; the release phase is not charged for the grip it has
to give up. With ``RewardConfig.phase_task`` the approach and grasp phases also
pay ``task``, the task's remaining distance."""


def phase_reward_terms(
    phase: str, cfg: RewardConfig, memory: ContactMemory, s: StepSignals
) -> dict[str, float]:
    """The terms of :data:`PHASE_TERMS` ``[phase]`` for one step taken in ``phase``;
    ``memory`` is updated as by :func:`reward_terms`, so a bonus is paid at most
    once per episode whichever phase earns it."""
    if phase not in PHASE_TERMS:
        raise ValueError(f"unknown phase {phase!r}; choose one of {list(PHASE_TERMS)}")
    terms = reward_terms(cfg, memory, s)
    names = PHASE_TERMS[phase]
    if cfg.phase_task and "task" not in names:
        names = (*names, "task")
    return {name: terms[name] for name in names}
