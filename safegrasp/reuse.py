"""Skill reuse: start a hierarchical run's phase networks from another run's.

A phase that two tasks share (approach and grasp: Lift and Place) is the same
skill, with the same observation layout, so a Place run can begin with the
networks a Lift run learned for it (``TrainConfig.init_from``): a hierarchical
run's phase networks, or a flat run's one network for each of those phases.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import torch

from safegrasp.checkpoint import load_checkpoint
from safegrasp.config import CHECKPOINT, TrainConfig
from safegrasp.envs.phases import PHASES
from safegrasp.envs.tasks import get_task

if TYPE_CHECKING:
    from safegrasp.algos import PPOLagrangian, RunningNormalizer


def shared_phases(source: TrainConfig, cfg: TrainConfig) -> list[str]:
    """The phases of ``source``'s task that ``cfg``'s task has too."""
    mine = get_task(cfg.env.task).phases
    return [p for p in get_task(source.env.task).phases if p in mine]


def freeze_reused(
    cfg: TrainConfig, learner: PPOLagrangian, norm: RunningNormalizer | None
) -> list[str]:
    """Freeze the policies of the phases run ``cfg.init_from`` gave this run, and the
    scaling of their inputs (:attr:`TrainConfig.freeze_reused`); returns the phases."""
    state = load_checkpoint(Path(cfg.init_from) / CHECKPOINT)
    shared = shared_phases(TrainConfig.from_dict(state["config"]), cfg)
    learner.freeze_experts([PHASES.index(p) for p in shared])
    if norm is not None:
        norm.fix_rows(cfg.experts[1], [PHASES.index(p) for p in shared], state["obs_norm"])
    return shared


def raw_column(nets: dict, obs_norm: dict, columns: list[int], eps: float = 1e-8) -> dict:
    """A flat run's networks (``state_dict``) rewritten to take ``columns`` raw: the
    hierarchical run's normaliser passes the phase entry through unscaled, the flat
    run's scaled it, so that scaling moves into each network's first layer (exact
    while the scaled value is inside the normaliser's clip)."""
    nets = dict(nets)
    mean = obs_norm["mean"].to(torch.float32)
    std = torch.sqrt(obs_norm["var"].to(torch.float32) + eps)
    for prefix in ("pi.mu", "v", "vc"):
        w, b = nets[f"{prefix}.weight0"].clone(), nets[f"{prefix}.bias0"].clone()
        for c in columns:
            b -= w[..., c] * mean[c] / std[c]
            w[..., c] /= std[c]
        nets[f"{prefix}.weight0"], nets[f"{prefix}.bias0"] = w, b
    return nets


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
    shared = shared_phases(theirs, cfg)
    nets = state["learner"]["ac"]
    if theirs.policy == "flat" and norm is not None:
        nets = raw_column(nets, state["obs_norm"], norm.passthrough, norm.eps)
    learner.ac.load_experts(nets, [PHASES.index(p) for p in shared])
    if norm is not None:
        norm.load_state_dict(state["obs_norm"])
    return shared
