"""The high-level coordinator of the task phases (paper §4.2, §5.5.2).

It selects the active phase from the Grasp Mechanics predicates and moves
back when a grasp fails: once a validated grip is lost before the task is
done (the object dropped, or the grip no longer passes validation), the
phase returns to ``approach`` and the attempt counts as a retry, rather than
carrying on with the sequence. With ``stall_steps`` it also gives up an attempt that
has stalled before any grip (:meth:`Coordinator.stalled`: the open hand low beside
the object, getting no closer), and the env backs off for another try; that counts
as a retry too. Letting go in the ``release`` phase above the
place goal is the release itself: the phase stays until the task is done.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable

PHASES = ("approach", "grasp", "lift", "carry", "release")
"""Phase names; the observation holds the index."""
NEAR_GRASP = 0.03
"""Within this distance (m) of the grasp point the phase is "grasp"."""


STALL_PROGRESS = 0.005
"""An approach that has come less than this much (m) closer over ``stall_steps`` steps
has stalled."""


class Coordinator:
    """Phase selection and retry counting for one episode; ``reset()`` between episodes.

    ``stall_steps`` > 0 switches on the retry of a stalled approach (see :meth:`stalled`).
    """

    def __init__(self, held_phase: Callable[[bool], str], stall_steps: int = 0) -> None:
        """``held_phase(over_goal)``: the task's phase once the grip is validated
        (:meth:`safegrasp.envs.tasks.Task.held_phase`)."""
        self.held_phase = held_phase
        self.stall_steps = stall_steps
        self._approach: deque[float] = deque(maxlen=stall_steps + 1)
        self.reset()

    def reset(self) -> None:
        self.phase = 0
        self.retries = 0
        self._was_grasped = False
        self._approach.clear()

    def stalled(
        self, approach: float, low: bool, grasped: bool, closing: bool, waiting: bool = False
    ) -> bool:
        """Whether the attempt has stalled before a grip: for ``stall_steps`` steps in a row
        the end effector has been ``low`` (below the pre-grasp height), nothing
        ``grasped``, the fingers not ``closing``, not ``waiting`` (a person's arm in the
        workspace: a policy that holds back for it has not stalled), and its ``approach``
        distance (m) has shortened by less than :data:`STALL_PROGRESS`. Always False with
        ``stall_steps`` 0. The caller then backs off and calls :meth:`retry`."""
        if not self.stall_steps or grasped or closing or waiting or not low:
            self._approach.clear()
            return False
        self._approach.append(approach)
        full = len(self._approach) == self._approach.maxlen
        return full and self._approach[0] - min(self._approach) < STALL_PROGRESS

    def retry(self) -> None:
        """Give up the current attempt (a stalled approach): count a retry, back to approach."""
        self.retries += 1
        self.phase = 0
        self._was_grasped = False
        self._approach.clear()

    def update(self, near_grasp: bool, grasped: bool, over_goal: bool, done: bool) -> int:
        """Advance one step from the predicates; returns the phase index.

        ``near_grasp``: the end effector is at the grasp point; ``grasped``:
        the grip is validated; ``over_goal``: the held object is above the
        place goal; ``done``: the task succeeded this step.
        """
        if self.phase == 4 and over_goal and not grasped:
            self._was_grasped = False  # let go above the goal: the release, not a failure
            return self.phase
        if self._was_grasped and not grasped and not done:
            self.retries += 1  # failed grasp: back to approach, try again
        self._was_grasped = grasped
        if not grasped:
            self.phase = 1 if near_grasp else 0
        else:
            self.phase = PHASES.index(self.held_phase(over_goal))
        return self.phase

    @property
    def name(self) -> str:
        return PHASES[self.phase]
