"""The training runner: vector-env rollouts, the learner's update, logs, checkpoints, resume.

Each epoch starts by resetting every environment with seeds drawn from
``(seed, epoch, env index)``, as the reference resets at the end of each
epoch; an epoch therefore depends only on the policy and RNG state that the
checkpoint holds, and a resumed run equals the uninterrupted one. With the
default 2 envs x 500 steps and the 500-step episode cap, no episode is cut
by the epoch's end.
"""

from __future__ import annotations

import os
import time
from functools import partial
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from gymnasium.vector import AutoresetMode

import safegrasp
from safegrasp.algos import Learner, RolloutBuffer, RunningNormalizer, make_learner
from safegrasp.algos.config import MULTIPLIER_FIELDS
from safegrasp.checkpoint import (
    load_checkpoint,
    remove_stale_temporaries,
    save_checkpoint,
    write_json,
)
from safegrasp.config import CHECKPOINT, FINAL, POLICIES, TrainConfig, leaves, load_config
from safegrasp.demos import clone_demos, demo_batch
from safegrasp.envs.make import make_env
from safegrasp.logger import EpochLogger
from safegrasp.reuse import freeze_reused, reuse_phases
from safegrasp.rollout import SegmentWorker, collect_epoch, collect_in_workers, episode_stats


def _make_vector(cfg: TrainConfig) -> gym.vector.VectorEnv:
    """The run's training envs: in this process (``sync``) or one worker process each
    (``async``; ``workers``: each a :class:`SegmentWorker`)."""
    vector, n = cfg.runtime.vector, cfg.runtime.num_envs
    if vector == "workers":
        fns = [partial(_segment_worker, cfg, i) for i in range(n)]
    else:
        fns = [lambda: make_env(cfg, training=True) for _ in range(n)]
    vec_cls = gym.vector.SyncVectorEnv if vector == "sync" else gym.vector.AsyncVectorEnv
    # copy=False: no copy of the observations per step (collect_epoch makes its own)
    return vec_cls(fns, copy=False, autoreset_mode=AutoresetMode.SAME_STEP)


def _segment_worker(cfg: TrainConfig, index: int) -> SegmentWorker:
    return SegmentWorker(make_env(cfg, training=True), index)


def check_same_run(cfg: TrainConfig, saved: dict, path: Path, finished: bool = False) -> None:
    """Raise unless ``saved`` (a run's stored config) is ``cfg`` up to what a resume may
    change (output options, sync for async or back, and the epochs unless the run is
    ``finished`` and reused) and what the run never read (the ranges of randomisation
    that is off, another learner's multiplier); ``init_from`` paths count as the same
    where they resolve to the same directory."""
    mine, theirs = cfg.to_dict(), TrainConfig.from_dict(saved).to_dict()  # defaults filled in
    for d in (mine, theirs):  # one source run, however its path is spelled (a link, ./)
        d["init_from"] = str(Path(d["init_from"]).resolve()) if d["init_from"] else ""
        runtime = d["runtime"]
        if runtime["vector"] != "workers":  # sync and async make the same run; workers another
            runtime["vector"] = "lockstep"
        del runtime["tensorboard"], runtime["torch_threads"], d["run_dir"]  # output options
        if not finished:
            del d["epochs"]
        if not d["env"]["randomize"]["shapes"]:  # off: its ranges draw nothing
            d["env"]["randomize"] = {}
        for algo, names in MULTIPLIER_FIELDS.items():  # a multiplier neither run has
            if algo not in (mine["algo"], theirs["algo"]):
                for name in names:
                    del d["ppo"][name]
    mine, theirs = leaves(mine), leaves(theirs)
    diff = sorted(k for k in set(mine) | set(theirs) if mine.get(k) != theirs.get(k))
    if diff:
        raise ValueError(
            f"{path} belongs to another config (differs in {diff}); use another run directory"
        )


def train(cfg: TrainConfig, resume: bool = False, progress: bool = True) -> Path:
    """Train ``cfg`` into ``cfg.path``; with ``resume``, continue from its checkpoint."""
    run_dir = cfg.path
    ckpt_path = run_dir / CHECKPOINT
    start_epoch, state = 0, None
    if resume:
        state = load_checkpoint(ckpt_path)
        check_same_run(cfg, state["config"], run_dir)
        start_epoch = int(state["epoch"])
        remove_stale_temporaries(run_dir)  # a killed run's half-written files
    elif ckpt_path.exists():
        raise ValueError(f"{run_dir} already holds a run; pass --resume to continue it")
    run_dir.mkdir(parents=True, exist_ok=True)
    write_json(run_dir / "config.json", cfg.to_dict())

    torch.manual_seed(cfg.seed)
    # async: the workers step while this process runs the policy, so torch gets the cores
    # they leave; sync and workers: the envs and the update take turns, so all of them.
    # The update's concurrent loops (the policy, each critic) run side by side and share them.
    rt = cfg.runtime
    left = (os.cpu_count() or 1) - (rt.num_envs if rt.vector == "async" else 0)
    torch.set_num_threads(rt.torch_threads or max(1, left // 2))
    envs = _make_vector(cfg)
    obs_dim = int(np.prod(envs.single_observation_space.shape))
    act_dim = int(np.prod(envs.single_action_space.shape))
    learner = make_learner(cfg.algo, obs_dim, act_dim, cfg.ppo, *cfg.experts)
    norm = cfg.normalizer(obs_dim)
    totals = {"steps": 0, "cost": 0.0, "faults": 0}
    reused = []
    if state is None and cfg.init_from:
        reused = reuse_phases(cfg, learner, norm, obs_dim, act_dim)
    elif state is not None:
        learner.load_state_dict(state["learner"])
        if norm is not None:
            norm.load_state_dict(state["obs_norm"])
        torch.set_rng_state(state["torch_rng"])
        totals = dict(state["totals"])
    if cfg.freeze_reused:  # on a resumed run too: the checkpoint holds no frozen flags
        freeze_reused(cfg, learner, norm)
    demos = None  # the cloned rows (raw observations, actions) while demo_weight uses them
    if state is None and cfg.demos.episodes:
        cloned, rows = clone_demos(cfg, learner, norm, reused)
        demos = rows
        totals["steps"] += cloned["steps"]
        totals["cost"] += cloned["cost"]
        write_json(run_dir / "demos.json", cloned)
    elif state is not None and state.get("demos") is not None:
        demos = (state["demos"]["obs"].numpy(), state["demos"]["act"].numpy())
    logger = EpochLogger(run_dir, start_epoch, tensorboard=rt.tensorboard)
    T, N = cfg.steps_per_epoch // rt.num_envs, rt.num_envs
    buf = RolloutBuffer(T, N, obs_dim, act_dim)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(
            total=cfg.epochs,
            initial=start_epoch,
            desc=f"{cfg.algo} {cfg.env.trained_on}",
            unit="epoch",
        )
    try:
        for epoch in range(start_epoch, cfg.epochs):
            t0 = time.perf_counter()
            collect = collect_in_workers if rt.vector == "workers" else collect_epoch
            episodes = collect(cfg, envs, learner.ac, buf, epoch, totals, norm)
            t_roll = time.perf_counter() - t0
            costs = episodes["cost"]
            info = learner.update(
                buf.finish(
                    cfg.ppo.gamma,
                    cfg.ppo.lam,
                    cfg.ppo.cost_gamma,
                    cfg.ppo.cost_lam,
                    learner.adv_groups(buf.obs),
                ),
                costs,
                policy=epoch >= (cfg.demos.critic_warmup if cfg.demos.episodes else 0),
                demos=demo_batch(demos, norm, cfg.demos.weight) if demos is not None else None,
            )
            metrics = {
                **episode_stats(episodes),
                **info,
                "TotalEnvInteracts": totals["steps"],
                "CumulativeCost": totals["cost"],
                "CostRate": totals["cost"] / totals["steps"],
                "SimFaults": totals["faults"],
                "StepsPerSec": cfg.steps_per_epoch / t_roll,
                "Time": time.perf_counter() - t0,
            }
            logger.log(epoch, metrics)
            if str(epoch + 1) in os.environ.get("SG_SNAPSHOTS", "").split(","):
                snap = run_dir / "snapshots" / f"epoch-{epoch + 1:03d}"
                snap.mkdir(parents=True, exist_ok=True)
                save_policy(snap / FINAL, cfg, learner, obs_dim, act_dim, norm)
            save_checkpoint(
                ckpt_path,
                {
                    "epoch": epoch + 1,
                    "config": cfg.to_dict(),
                    "learner": learner.state_dict(),
                    "torch_rng": torch.get_rng_state(),
                    "totals": totals,
                    "version": safegrasp.__version__,
                    "env_id": cfg.env_id,
                    "obs_dim": obs_dim,
                    "act_dim": act_dim,
                    "obs_norm": norm.state_dict() if norm is not None else None,
                    "demos": None
                    if demos is None
                    else {"obs": torch.as_tensor(demos[0]), "act": torch.as_tensor(demos[1])},
                },
            )
            if bar is not None:
                bar.update(1)
                bar.set_postfix(
                    ret=f"{metrics['AverageEpRet']:.1f}",
                    cost=f"{metrics['AverageEpCost']:.1f}",
                    success=f"{metrics['SuccessRate']:.0%}",
                    penalty=f"{metrics['Penalty']:.2f}",
                )
        save_policy(run_dir / FINAL, cfg, learner, obs_dim, act_dim, norm)
    except KeyboardInterrupt:
        print(
            f"\nInterrupted. The last finished epoch is checkpointed; resume with:\n"
            f"  safegrasp train --resume {run_dir}"
        )
        raise
    finally:
        if bar is not None:
            bar.close()
        logger.close()
        envs.close()
    return run_dir


def save_policy(
    path: Path,
    cfg: TrainConfig,
    learner: Learner,
    obs_dim: int,
    act_dim: int,
    norm: RunningNormalizer | None = None,
) -> None:
    """The final policy: what evaluation needs to act, and the config that trained it."""
    save_checkpoint(
        path,
        {
            "config": cfg.to_dict(),
            "actor": learner.ac.pi.state_dict(),
            "obs_dim": obs_dim,
            "act_dim": act_dim,
            "env_id": cfg.env_id,
            "version": safegrasp.__version__,
            "penalty": learner.penalty,
            "obs_norm": norm.state_dict() if norm is not None else None,
        },
    )


__all__ = [
    "CHECKPOINT",
    "FINAL",
    "POLICIES",
    "TrainConfig",
    "check_same_run",
    "load_config",
    "train",
]
