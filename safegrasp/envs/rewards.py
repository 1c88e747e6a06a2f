"""The paper's multi-step dense reward (§5.1) as named, weighted terms.

Each term is computed unscaled-by-name and returned in a dict so that the
environment can put the breakdown in ``info["reward_terms"]`` and the logs;
the reward is their sum. See :class:`safegrasp.envs.config.RewardConfig`
for why finishing beats every way of stalling.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from safegrasp.envs.config import RewardConfig


def approach_distance(
    ee: np.ndarray, grasp: np.ndarray, pregrasp_height: float, align_tolerance: float
) -> float:
    """Distance (m) still to go to the grasp point, approaching from above.

    While the end effector is more than ``align_tolerance`` off the grasp
    point horizontally, the way runs through the pre-grasp point
    ``pregrasp_height`` above it: ``|ee - pregrasp| + pregrasp_height``. Once
    aligned it is the straight distance ``|ee - grasp|``. The two agree at the
    pre-grasp point, and a low end effector beside the object is far from
    done: the fingers come down on the object instead of pushing it aside.
    """
    ee, grasp = np.asarray(ee, dtype=float), np.asarray(grasp, dtype=float)
    if np.hypot(*(ee[:2] - grasp[:2])) <= align_tolerance:
        return float(np.linalg.norm(ee - grasp))
    pre = grasp + np.array([0.0, 0.0, pregrasp_height])
    return float(np.linalg.norm(ee - pre)) + pregrasp_height


@dataclass
class ContactMemory:
    """What the contact terms need to remember within one episode."""

    paid_first_contact: bool = False
    paid_stable: bool = False
    one_finger_steps: int = 0
    was_validated: bool = False


def reward_terms(
    cfg: RewardConfig,
    memory: ContactMemory,
    distance: float,
    fingers_touching: int,
    validated: bool,
    success: bool,
) -> dict[str, float]:
    """The reward terms of one step; updates ``memory`` in place.

    ``distance``: the task's remaining distance (m); ``fingers_touching``:
    how many fingers (0, 1, 2) touch the object; ``validated``: the grip
    passed validation this step; ``success``: the task is done this step.
    """
    terms = {"distance": -min(cfg.distance_weight * distance, cfg.distance_cap)}
    contact = 0.0
    if fingers_touching == 2 and not memory.paid_first_contact:
        memory.paid_first_contact = True
        contact += cfg.first_contact
    if validated and not memory.paid_stable:
        memory.paid_stable = True
        contact += cfg.stable_contact
    memory.one_finger_steps = memory.one_finger_steps + 1 if fingers_touching == 1 else 0
    if memory.one_finger_steps >= cfg.slip_steps:
        contact += cfg.slip
    if memory.was_validated and not validated:
        contact += cfg.contact_lost
    memory.was_validated = validated
    terms["contact"] = contact
    terms["success"] = cfg.success if success else 0.0
    return terms
