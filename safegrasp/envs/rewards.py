"""The paper's multi-step dense reward (§5.1) as named, weighted terms.

Each term is computed unscaled-by-name and returned in a dict so that the
environment can put the breakdown in ``info["reward_terms"]`` and the logs;
the reward is their sum. See :class:`safegrasp.envs.config.RewardConfig`
for why finishing beats every way of stalling.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DISTANCE_CAP = 5.0
"""The distance terms are ``-min(distance_weight * dis, DISTANCE_CAP)`` (the paper's 5)."""
PREGRASP_HEIGHT = 0.05
"""Height (m) above the grasp point from which coming down is free (see
:func:`safegrasp.envs.rewards.approach_distance`)."""
SLIP_STEPS = 3
"""Steps of one-finger contact before it counts as persistent slip."""


@dataclass(frozen=True)
class RewardConfig:
    """Weights of the paper's multi-step dense reward (§5.1), all named.

    Why finishing beats stalling: every per-step term is <= 0 (the distance
    term, the slip and push penalties) and every positive term is paid at most once per
    episode (first two-finger contact, first validated grip, success), and
    success ends the episode. Any policy that stalls collects the same one-off
    bonuses at best, minus a non-positive amount each step, and never the
    success bonus; so finishing the task as soon as possible is the optimum.
    """

    distance_weight: float = 1.0
    """Per metre of remaining distance; the paper's 0.1 with distance in cm."""
    low_approach: float = 2.0
    """Extra distance per metre of horizontal offset at the grasp point's height
    (fading to 0 at ``PREGRASP_HEIGHT``): the approach from above."""
    precision: float = 0.5
    """Weight of the near-goal term ``-precision * tanh(dis_approach / precision_scale)``
    (ours): the linear distance alone changes by a hundredth per centimetre, too little
    against the action noise to pull a policy the last few centimetres onto the grasp."""
    precision_scale: float = 0.02
    """Distance (m) over which the near-goal term rises to 76% of its weight."""
    task_precision: float = 0.0
    """Weight of a near-goal term for the object, added to the ``task`` term:
    ``-task_precision * tanh(dis_task / task_precision_scale)`` (ours, like
    ``precision`` for the end effector; for Place's carry, whose linear distance
    alone is a hundredth per centimetre). 0: the paper's linear distance only."""
    task_precision_scale: float = 0.05
    """Distance (m) over which the object's near-goal term rises to 76% of its weight."""
    place_height: float = 0.06
    """Place: height (m) above the goal from which the object comes down onto the
    shelf; its distance to the goal is the same funnel (over the cabinet's wall)."""
    low_place: float = 2.0
    """Place: the funnel's ``low_approach`` for the object's way to the goal, so that
    the approach can go without its funnel (``low_approach 0``) while the object
    still comes down onto the shelf from above rather than through the wall."""
    first_contact: float = 2.0
    """Paid once, the first time both fingers touch the object (paper: +2)."""
    stable_contact: float = 3.0
    """Paid once, the first time the grip is validated (paper: +3)."""
    slip: float = -2.0
    """Per step of persistent one-finger contact while the fingers close (paper: -2)."""
    contact_lost: float = -1.0
    """When an established (validated) grip is lost (paper: -1)."""
    success: float = 5.0
    """Paid once when the task is done: lifted above the threshold (paper: +5) or placed."""
    push: float = -0.5
    """Per step and per metre the object has been pushed (horizontally) from where it
    stood, until the first validated grip (ours, not the paper's: without it the
    policies came down beside the object and shoved it away, where the moving grasp
    point kept the distance term from ever saying so)."""

    phase_task: bool = False
    """Hierarchical training: the approach and grasp phases also pay the ``task``
    distance, so that waiting costs in every phase. Without it their terms are all 0
    at the grasp point, and some learned grasp networks waited there with the
    fingers open for the rest of the episode (Place's recipe sets it)."""

    def __post_init__(self) -> None:
        if min(self.distance_weight, self.low_approach, self.low_place) < 0:
            raise ValueError(
                f"distance_weight={self.distance_weight!r}, low_approach="
                f"{self.low_approach!r} and low_place={self.low_place!r} must be >= 0"
            )
        if self.slip > 0 or self.contact_lost > 0 or self.push > 0:
            raise ValueError(
                f"slip={self.slip!r}, contact_lost={self.contact_lost!r} and push="
                f"{self.push!r} must be <= 0 "
                "(a positive per-step term would pay for stalling)"
            )
        if self.precision < 0 or self.precision_scale <= 0:
            raise ValueError(
                f"precision={self.precision!r} must be >= 0 and precision_scale="
                f"{self.precision_scale!r} > 0"
            )
        if self.task_precision < 0 or self.task_precision_scale <= 0:
            raise ValueError(
                f"task_precision={self.task_precision!r} must be >= 0 and "
                f"task_precision_scale={self.task_precision_scale!r} > 0"
            )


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

    Why no pre-grasp point: a distance through one until within 1.5 cm horizontally,
    then straight down, jumps at the 1.5 cm edge, and policies, whose noise was wider
    than that, hovered at the pre-grasp point.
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
