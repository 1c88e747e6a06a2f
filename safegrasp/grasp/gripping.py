"""Process 4, adaptive gripping: when to close, and how hard to squeeze.

Proximity: a close command takes effect only once the grasp point lies
between the open fingers (within ``proximity_xy`` horizontally and
``proximity_z`` vertically of the end-effector point); until then the
fingers stay open, so an early "close" cannot leave them shut above the
object. Once closing has begun it continues until the command turns to
"open". This is the paper's "adjusts grip based on proximity" (§5.3). With
``auto_close`` the fingers also close by themselves, in the grasp phase, once the
grasp point lies between them: the grasp's decision to close is then the
gripper's, not the policy's. With ``auto_release`` they open by themselves, in the
release phase, once the held object is that low over its goal: the release is then
the gripper's too.

Closing on empty space uses the full bound so the fingers close fully and
fast. Once both fingers touch, the force follows what the object needs to
be held against gravity and the arm's accelerations,
``safety * m * g / (2 * mu)``, bounded to ``[min_force, max_force]``; each
step in which the fingers report slip raises it by ``slip_step``. A light,
slippery soap bar is then held at a few newtons instead of being squeezed
out, and a heavier box gets what it needs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from safegrasp.sim.world import GRAVITY

HOLD_STILL = 10
"""Control periods of a full close from open (0.4 s at the 40 ms control period): how
long the recipe's hand, in training and deployed, waits over the grasp point for both
fingers to touch (``GripConfig.hold_still``)."""

LIFT_SPEED = 0.35
"""A deployed policy's held lift, as a fraction of its full step (``GripConfig.lift_speed``;
docs/results.md, "A gentle lift")."""


@dataclass(frozen=True)
class GripConfig:
    """Bounds and gains of the adaptive grip."""

    min_force: float = 5.0
    """Lowest holding force per finger, N."""
    max_force: float = 40.0
    """Highest force per finger, N (the Panda's 20-40 N class)."""
    safety: float = 6.0
    """Multiple of the static holding force to cover lift accelerations. 4 was enough
    while the arm followed its target at half speed; at the full 0.72 m/s (position
    gain 0.25) the teacup and the soap slid in the fingers as the lift began, the
    grip failed validation and the scripted grasp succeeded on 75% and 92% of them."""
    slip_step: float = 5.0
    """Force added per step of detected slip, N."""
    contact_threshold: float = 0.5
    """Normal force (N) above which a finger counts as touching."""
    proximity_xy: float = 0.02
    """Horizontal distance (m) from the grasp point within which a close command acts."""
    proximity_z: float = 0.025
    """Vertical distance (m) from the grasp point within which a close command acts."""
    auto_close: bool = False
    """Close in the grasp phase once in proximity, whatever the command (ours; off: the
    policy's command decides). A learned grasp network whose gripper mean settled below
    0 waits at the grasp point with the fingers open, its noise too small to close
    them (docs/results.md, "Fresh seeds and how they fail")."""
    auto_release: float = 0.0
    """Open in the release phase once the held object's centre is at most this high (m)
    above its resting height on the goal, whatever the command (ours; 0: off, the
    policy's command decides). A learned release network that carried the object over
    the shelf can hold it there until the episode ends (docs/results.md, "Place's recipe
    on fresh seeds")."""
    close_height: bool = False
    """The fingers close only once their tips reach 5 mm down the object's side
    (:func:`safegrasp.grasp.targeting.close_above`), tighter than ``proximity_z`` over a
    thin object: closing 2.5 cm over a 2 cm remote pinches the air above it. Off in
    training, on where a trained policy acts (``safegrasp.evaluate.deployed``): trained
    in, Lift's recipe lost the paper's objects on some seeds (docs/results.md, "Where
    the fingers close")."""
    hold_still: int = 0
    """Control periods (at most) the hand holds still once the fingers start to close,
    until both touch the object (0: off): whatever the policy commands, it only stays
    over the grasp point (which shifts as the first finger meets the object) and goes
    no lower than it; then it moves with the grip until the fingers open again. A
    policy's own moves while the fingers close push a tall, narrow object over. Lift's
    recipe trains with :data:`HOLD_STILL`, and every deployed policy acts with it."""
    lift_speed: float = 1.0
    """The fastest a held object rises, as a fraction of ``EnvConfig.action_scale`` per
    control period (1: the policy's full step). A quick lift drags a tall body out of a
    grip that covers only its top centimetre under a neck: from that grip the scripted
    grasp lets go of the 15 cm bottle after 5-8 steps at the full step, and holds it at a
    quarter. Training lifts at the full step; a deployed policy at :data:`LIFT_SPEED`."""
    release_steps: int = 2
    """Consecutive "open" commands that release a closing grip (a debounce; 1: at once).
    Two: one noisy "open" sample does not drop a grip that a learning policy holds."""

    def __post_init__(self) -> None:
        if not (0.0 < self.min_force <= self.max_force):
            raise ValueError(
                f"min_force={self.min_force!r}, max_force={self.max_force!r}: need 0 < min <= max"
            )
        if self.hold_still < 0:
            raise ValueError(f"hold_still={self.hold_still!r} must be an integer >= 0")
        if not 0.0 < self.lift_speed <= 1.0:
            raise ValueError(f"lift_speed={self.lift_speed!r} must be in (0, 1]")
        if self.release_steps < 1:
            raise ValueError(f"release_steps={self.release_steps!r} must be an integer >= 1")
        fields = ("safety", "slip_step", "contact_threshold", "proximity_xy", "proximity_z")
        for field in (*fields, "auto_release"):
            if getattr(self, field) < 0:
                raise ValueError(f"{field}={getattr(self, field)!r} must be >= 0")


class AdaptiveGripper:
    """Stateful grip-force law; ``reset()`` at each episode."""

    def __init__(self, config: GripConfig | None = None) -> None:
        self.config = config or GripConfig()
        self.reset()

    def reset(self) -> None:
        """Forget the slip-driven increase and any closing in progress."""
        self.extra = 0.0
        self.closing = False
        self.open_count = 0

    def should_close(
        self,
        command: bool,
        offset: np.ndarray,
        grasping: bool = False,
        above_goal: float | None = None,
        max_above: float | None = None,
    ) -> bool:
        """Whether the fingers close this step, given the policy's command, the
        offset (m, world) from the end effector to the grasp point, whether the
        task is in its grasp phase (with ``auto_close``: a close command then) and, in
        the release phase only, how high (m) the object is above its resting height on
        the goal (with ``auto_release``: an open command once that is low enough), and
        how high (m) the end effector may be above the grasp point for the fingers to
        cover the object (:func:`safegrasp.grasp.targeting.close_above`; None:
        ``proximity_z``, the tighter of the two applies)."""
        cfg = self.config
        off = np.asarray(offset)
        above = cfg.proximity_z if max_above is None else min(cfg.proximity_z, max_above)
        near = bool(
            np.hypot(off[0], off[1]) <= cfg.proximity_xy and -above <= off[2] <= cfg.proximity_z
        )
        releasing = (
            above_goal is not None and 0 < cfg.auto_release and above_goal <= cfg.auto_release
        )
        command = (command and not releasing) or (grasping and cfg.auto_close and near)
        if not command:
            self.open_count += 1
            if self.open_count >= self.config.release_steps:
                self.closing = False
            return self.closing
        self.open_count = 0
        self.closing = self.closing or near
        return self.closing

    def force(
        self, finger_forces: np.ndarray, mass: float, friction: float, slipping: bool
    ) -> float:
        """Finger force to command (N) given each finger's contact force (N)."""
        cfg = self.config
        touching = bool(np.all(np.asarray(finger_forces) > cfg.contact_threshold))
        if not touching:
            self.extra = 0.0
            return cfg.max_force
        if slipping:
            self.extra += cfg.slip_step
        need = cfg.safety * mass * GRAVITY / (2.0 * max(friction, 1e-3))
        return float(np.clip(need + self.extra, cfg.min_force, cfg.max_force))
