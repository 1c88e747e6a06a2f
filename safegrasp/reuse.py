"""Skill reuse: start a hierarchical run's phase networks from another run's.

A phase that two tasks share (approach and grasp: Lift and Place) is the same
skill, with the same observation layout, so a Place run can begin with the
networks a Lift run learned for it (``TrainConfig.init_from``).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from safegrasp.checkpoint import load_checkpoint
from safegrasp.config import CHECKPOINT, TrainConfig
from safegrasp.envs import task_of
from safegrasp.envs.phases import PHASES, TASK_PHASES

if TYPE_CHECKING:
    from safegrasp.algos import PPOLagrangian, RunningNormalizer


def reuse_phases(
    cfg: TrainConfig,
    learner: PPOLagrangian,
    norm: RunningNormalizer | None,
    obs_dim: int,
    act_dim: int,
) -> list[str]:
    """Start ``learner``'s phase networks, and ``norm``, from run ``cfg.init_from``
    (:attr:`TrainConfig.init_from`); returns the names of the phases copied."""
    source = Path(cfg.init_from)
    state = load_checkpoint(source / CHECKPOINT)
    theirs = TrainConfig.from_dict(state["config"])
    if theirs.policy != "hierarchical":
        raise ValueError(
            f"init_from={str(source)!r} is a {theirs.policy} run; it must be hierarchical"
        )
    if (int(state["obs_dim"]), int(state["act_dim"])) != (obs_dim, act_dim):
        raise ValueError(
            f"init_from={str(source)!r} has observation/action sizes "
            f"{state['obs_dim']}/{state['act_dim']}, this run {obs_dim}/{act_dim}"
        )
    if theirs.normalize_obs != cfg.normalize_obs:
        raise ValueError(
            f"init_from={str(source)!r} has normalize_obs={theirs.normalize_obs}, this run "
            f"{cfg.normalize_obs}: the networks would see differently scaled inputs"
        )
    shared = [p for p in TASK_PHASES[task_of(theirs.env)] if p in TASK_PHASES[task_of(cfg.env)]]
    learner.ac.load_experts(state["learner"]["ac"], [PHASES.index(p) for p in shared])
    if norm is not None:
        norm.load_state_dict(state["obs_norm"])
    return shared
