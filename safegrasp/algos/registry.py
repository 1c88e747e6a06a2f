"""The learners by name, and what the runner asks of one (:class:`Learner`).

A new algorithm is a module with a class that does what :class:`Learner` says, and
one line in :data:`LEARNERS`; ``safegrasp train --algo NAME`` then trains it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

import numpy as np
import torch

from safegrasp.algos.config import PPOConfig
from safegrasp.algos.cpo import CPO
from safegrasp.algos.networks import ActorCritic
from safegrasp.algos.ppo import DemoBatch, PPOLagrangian


class Learner(Protocol):
    """What the runner drives: ``ac`` acts and values the rollouts (``ac.step``,
    ``ac.values``), :meth:`update` learns from one epoch, the state dicts checkpoint it."""

    ac: ActorCritic
    algo: str

    @property
    def penalty(self) -> float:
        """The cost's weight in the policy's objective now (0 for PPO)."""

    def adv_groups(self, obs: np.ndarray) -> np.ndarray | None:
        """The groups within which the buffer standardises the advantages (None: all)."""

    def update(
        self,
        batch: dict[str, torch.Tensor],
        episode_costs: list[float],
        policy: bool = True,
        demos: DemoBatch | None = None,
    ) -> dict[str, float]:
        """One epoch's update from the buffer's ``batch`` and the epoch's finished
        episodes' costs; returns what to log."""

    def state_dict(self) -> dict: ...

    def load_state_dict(self, state: dict) -> None: ...


LEARNERS: dict[str, type] = {
    "ppo": PPOLagrangian,
    "cppo": PPOLagrangian,
    "pid": PPOLagrangian,
    "cpo": CPO,
}
"""ppo: the penalty frozen at 0; cppo: PPO-Lagrangian (the paper's cPPO); pid:
PID-Lagrangian (Stooke et al. 2020); cpo: Constrained Policy Optimization (Achiam et
al. 2017)."""


def make_learner(
    algo: str,
    obs_dim: int,
    act_dim: int,
    config: PPOConfig | None = None,
    experts: int = 1,
    expert_column: int = -1,
    expert_table: Sequence[int] = (),
    concurrent: bool = True,
) -> Learner:
    """The learner of ``algo`` for observations of ``obs_dim`` and actions of ``act_dim``."""
    if algo not in LEARNERS:
        raise ValueError(f"unknown algorithm {algo!r}; choose one of {list(LEARNERS)}")
    args = (obs_dim, act_dim, algo, config, experts, expert_column, expert_table, concurrent)
    return LEARNERS[algo](*args)
