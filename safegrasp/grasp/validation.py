"""Process 5, grip validation: is the grasp secure enough to lift?

A grip is valid once both fingers have pressed the object with at least
``min_force`` and the object has moved less than ``slip_tolerance`` relative
to the hand, for ``steps`` consecutive control steps.

By default (the paper's reading) it stays valid only while both conditions hold at
every step: one step's slip of more than ``slip_tolerance`` (4 mm) ends it. With
``hold_drift`` > 0, a validated grip is held instead: it stays valid while both
fingers press and the object stays within ``hold_drift`` of where it sat in the
hand when the grip was validated, so a jolt that shifts the object a few
millimetres is not a lost grip (the coordinator would take it for a failed grasp
and hand the object back to the grasp phase; on Place that happened at nearly
every quick move down during the carry).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ValidationConfig:
    """Thresholds of grip validation."""

    min_force: float = 1.0
    """Normal force each finger must exert, N."""
    slip_tolerance: float = 0.004
    """Largest motion of the object in the hand per step, m."""
    steps: int = 3
    """Consecutive control steps the conditions must hold."""
    hold_drift: float = 0.0
    """If > 0: how far (m) a validated grip's object may move in the hand, in all,
    before the grip counts as lost (both fingers must keep pressing); 0: every step is
    checked as before validation (one step's slip ends the grip)."""

    def __post_init__(self) -> None:
        if self.hold_drift < 0:
            raise ValueError(f"hold_drift={self.hold_drift!r} must be >= 0 m (0: off)")
        if self.min_force <= 0 or self.slip_tolerance <= 0:
            raise ValueError(
                f"min_force={self.min_force!r} and slip_tolerance={self.slip_tolerance!r} must be > 0"
            )
        if self.steps < 1:
            raise ValueError(f"steps={self.steps!r} must be >= 1")


class GripValidator:
    """Counts steps of secure contact; ``reset()`` at each episode."""

    def __init__(self, config: ValidationConfig | None = None) -> None:
        self.config = config or ValidationConfig()
        self.reset()

    def reset(self) -> None:
        """Forget the history."""
        self.count = 0
        self.slipping = False
        self._last_rel: np.ndarray | None = None
        self._anchor: np.ndarray | None = None

    def update(self, finger_forces: np.ndarray, object_in_hand: np.ndarray) -> bool:
        """Feed one step; True while the grip is validated.

        ``finger_forces``: normal force on each finger (N, shape (2,));
        ``object_in_hand``: object position minus end-effector position (m, (3,)).
        """
        cfg = self.config
        rel = np.asarray(object_in_hand, dtype=float)
        both = bool(np.all(np.asarray(finger_forces) >= cfg.min_force))
        moved = 0.0 if self._last_rel is None else float(np.linalg.norm(rel - self._last_rel))
        self.slipping = both and moved > cfg.slip_tolerance
        self._last_rel = rel if both else None
        if cfg.hold_drift and self.valid:  # a validated grip, held
            kept = (
                both
                and self._anchor is not None
                and float(np.linalg.norm(rel - self._anchor)) <= cfg.hold_drift
            )
            self.count = self.count + 1 if kept else 0
            return self.valid
        self.count = self.count + 1 if (both and not self.slipping) else 0
        self._anchor = rel if self.valid else None
        return self.valid

    @property
    def valid(self) -> bool:
        """True once the conditions have held for ``steps`` steps in a row."""
        return self.count >= self.config.steps
